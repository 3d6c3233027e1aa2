#pragma once
/// \file
/// The matrix products and the norm of the doubling iterations (Riccati, Lyapunov, stability
/// certificate) and the products of the active-set QP's iterations, chosen for the small sizes
/// of control problems.

#include <Eigen/Core>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl {

/// 1-norm (largest absolute column sum) of a matrix; 0 for an empty one.
template <typename Derived>
typename Derived::RealScalar norm1(const Eigen::MatrixBase<Derived>& m) {
  using Real = typename Derived::RealScalar;
  return m.size() == 0 ? Real(0) : m.cwiseAbs().colwise().sum().maxCoeff();
}

/// Largest fixed row count for which `multiply` uses Eigen's coefficient-based (lazy) product.
inline constexpr int lazy_product_max_rows = 16;

/// dst = a·b, or dst += a·b with Accumulate, without aliasing. Fixed sizes up to
/// `lazy_product_max_rows` use Eigen's
/// coefficient-based (lazy) product: at these sizes the blocked GEMM Eigen otherwise picks spends
/// most of its time packing, and the lazy product makes the doubling step about twice as fast.
/// Dynamic sizes keep the blocked product.
template <bool Accumulate = false, class Dst, class Lhs, class Rhs>
void multiply(Dst& dst, const Lhs& a, const Rhs& b) {
  constexpr int rows = Dst::RowsAtCompileTime;
  if constexpr (rows != Dynamic && rows <= lazy_product_max_rows) {
    if constexpr (Accumulate)
      dst.noalias() += a.lazyProduct(b);
    else
      dst.noalias() = a.lazyProduct(b);
  } else if constexpr (Accumulate) {
    dst.noalias() += a * b;
  } else {
    dst.noalias() = a * b;
  }
}

namespace detail {

/// Eigen's SIMD packet of Scalar for this target (one Scalar where there is none), from the
/// packet layer that Eigen's own kernels are written in (`Eigen::internal`, unchanged since 3.3).
template <typename Scalar>
using Packet = typename Eigen::internal::packet_traits<Scalar>::type;
template <typename Scalar>
inline constexpr Index packet_width = Eigen::internal::unpacket_traits<Packet<Scalar>>::size;

/// How many of `rows` entries the packet loops take: whole packets, none without SIMD.
template <typename Scalar>
constexpr Index packed_rows(Index rows) {
  constexpr Index width = packet_width<Scalar>;
  return width > 1 ? rows / width * width : 0;
}

}  // namespace detail

/// y += α x over `rows` entries, in Eigen's SIMD packets. With `combine_columns` and
/// `dot_columns`, the products
/// of the active-set QP's iterations, a few dozen entries long at an MPC's sizes: Eigen's
/// general matrix-vector and outer-product kernels spend more on dispatch and blocking there
/// than on the multiply-adds, and GCC vectorizes a plain loop of run-time length only at -O3.
/// y must not overlap x.
template <typename Scalar>
inline void add_scaled(Index rows, Scalar alpha, const Scalar* x, Scalar* y) {
  namespace simd = Eigen::internal;
  using P = detail::Packet<Scalar>;
  constexpr Index width = detail::packet_width<Scalar>;
  const Index packed = detail::packed_rows<Scalar>(rows);
  if constexpr (width > 1) {
    const P a = simd::pset1<P>(alpha);
    for (Index i = 0; i < packed; i += width)
      simd::pstoreu(y + i, simd::pmadd(a, simd::ploadu<P>(x + i), simd::ploadu<P>(y + i)));
  }
  for (Index i = packed; i < rows; ++i)
    y[i] += alpha * x[i];
}

/// y = Σ_j x_j a_j over the k columns a_0 … a_{k−1} of the column-major array a (column j at
/// a + j·ld, `rows` entries each), four columns per pass over y, in SIMD packets as
/// `add_scaled`. y must not overlap a or x.
template <typename Scalar>
inline void combine_columns(const Scalar* a, Index ld, Index rows, Index k, const Scalar* x,
                            Scalar* y) {
  namespace simd = Eigen::internal;
  using P = detail::Packet<Scalar>;
  constexpr Index width = detail::packet_width<Scalar>;
  const Index packed = detail::packed_rows<Scalar>(rows);
  for (Index i = 0; i < rows; ++i)
    y[i] = Scalar(0);
  Index j = 0;
  for (; j + 4 <= k; j += 4) {
    const Scalar *a0 = a + j * ld, *a1 = a0 + ld, *a2 = a1 + ld, *a3 = a2 + ld;
    if constexpr (width > 1) {
      const P x0 = simd::pset1<P>(x[j]), x1 = simd::pset1<P>(x[j + 1]);
      const P x2 = simd::pset1<P>(x[j + 2]), x3 = simd::pset1<P>(x[j + 3]);
      for (Index i = 0; i < packed; i += width) {
        const P low = simd::pmadd(x1, simd::ploadu<P>(a1 + i),
                                  simd::pmadd(x0, simd::ploadu<P>(a0 + i), simd::ploadu<P>(y + i)));
        const P high =
            simd::pmadd(x3, simd::ploadu<P>(a3 + i), simd::pmul(x2, simd::ploadu<P>(a2 + i)));
        simd::pstoreu(y + i, simd::padd(low, high));
      }
    }
    for (Index i = packed; i < rows; ++i)
      y[i] += (x[j] * a0[i] + x[j + 1] * a1[i]) + (x[j + 2] * a2[i] + x[j + 3] * a3[i]);
  }
  for (; j < k; ++j)
    add_scaled(rows, x[j], a + j * ld, y);
}

/// aᵀx over `rows` entries, in SIMD packets as `add_scaled`.
template <typename Scalar>
inline Scalar dot(Index rows, const Scalar* a, const Scalar* x) {
  namespace simd = Eigen::internal;
  using P = detail::Packet<Scalar>;
  constexpr Index width = detail::packet_width<Scalar>;
  const Index packed = detail::packed_rows<Scalar>(rows);
  Scalar sum = Scalar(0);
  if constexpr (width > 1) {
    P acc = simd::pset1<P>(Scalar(0));
    for (Index i = 0; i < packed; i += width)
      acc = simd::pmadd(simd::ploadu<P>(a + i), simd::ploadu<P>(x + i), acc);
    sum = simd::predux(acc);
  }
  for (Index i = packed; i < rows; ++i)
    sum += a[i] * x[i];
  return sum;
}

/// y_j = a_jᵀ x for the k columns a_0 … a_{k−1} of the column-major array a (as in
/// `combine_columns`), four columns per pass over x, in SIMD packets. y must not overlap a or x.
template <typename Scalar>
inline void dot_columns(const Scalar* a, Index ld, Index rows, Index k, const Scalar* x,
                        Scalar* y) {
  namespace simd = Eigen::internal;
  using P = detail::Packet<Scalar>;
  constexpr Index width = detail::packet_width<Scalar>;
  const Index packed = detail::packed_rows<Scalar>(rows);
  Index j = 0;
  for (; j + 4 <= k; j += 4) {
    const Scalar *a0 = a + j * ld, *a1 = a0 + ld, *a2 = a1 + ld, *a3 = a2 + ld;
    Scalar s0 = Scalar(0), s1 = Scalar(0), s2 = Scalar(0), s3 = Scalar(0);
    if constexpr (width > 1) {
      // Two accumulators per column: eight independent chains of multiply-adds.
      P p0 = simd::pset1<P>(Scalar(0)), p1 = p0, p2 = p0, p3 = p0;
      P q0 = p0, q1 = p0, q2 = p0, q3 = p0;
      Index i = 0;
      for (; i + 2 * width <= packed; i += 2 * width) {
        const P xi = simd::ploadu<P>(x + i), xn = simd::ploadu<P>(x + i + width);
        p0 = simd::pmadd(simd::ploadu<P>(a0 + i), xi, p0);
        p1 = simd::pmadd(simd::ploadu<P>(a1 + i), xi, p1);
        p2 = simd::pmadd(simd::ploadu<P>(a2 + i), xi, p2);
        p3 = simd::pmadd(simd::ploadu<P>(a3 + i), xi, p3);
        q0 = simd::pmadd(simd::ploadu<P>(a0 + i + width), xn, q0);
        q1 = simd::pmadd(simd::ploadu<P>(a1 + i + width), xn, q1);
        q2 = simd::pmadd(simd::ploadu<P>(a2 + i + width), xn, q2);
        q3 = simd::pmadd(simd::ploadu<P>(a3 + i + width), xn, q3);
      }
      if (i < packed) {
        const P xi = simd::ploadu<P>(x + i);
        p0 = simd::pmadd(simd::ploadu<P>(a0 + i), xi, p0);
        p1 = simd::pmadd(simd::ploadu<P>(a1 + i), xi, p1);
        p2 = simd::pmadd(simd::ploadu<P>(a2 + i), xi, p2);
        p3 = simd::pmadd(simd::ploadu<P>(a3 + i), xi, p3);
      }
      s0 = simd::predux(simd::padd(p0, q0)), s1 = simd::predux(simd::padd(p1, q1));
      s2 = simd::predux(simd::padd(p2, q2)), s3 = simd::predux(simd::padd(p3, q3));
    }
    for (Index i = packed; i < rows; ++i) {
      s0 += a0[i] * x[i], s1 += a1[i] * x[i];
      s2 += a2[i] * x[i], s3 += a3[i] * x[i];
    }
    y[j] = s0, y[j + 1] = s1, y[j + 2] = s2, y[j + 3] = s3;
  }
  for (; j < k; ++j)
    y[j] = dot(rows, a + j * ld, x);
}

/// C = α·op(A)·op(B) + β·C on strided views, op(X) = Xᵀ when its flag is set, by plain loops
/// that run down contiguous columns (axpy updates for A, dot products of columns for Aᵀ). One
/// compilation per scalar type serves every product of the setup routines (condensing), where
/// each dynamic-size Eigen product expression instantiates its own blocked GEMM; not meant for
/// hot loops. C must not overlap A or B.
template <typename Scalar>
void view_product(ConstStridedMap<Scalar> A, bool transpose_a, ConstStridedMap<Scalar> B,
                  bool transpose_b, StridedMap<Scalar> C, Scalar alpha = Scalar(1),
                  Scalar beta = Scalar(0)) {
  const Index rows = C.rows(), cols = C.cols(), inner = transpose_a ? A.rows() : A.cols();
  const auto b = [&](Index k, Index j) { return transpose_b ? B(j, k) : B(k, j); };
  for (Index j = 0; j < cols; ++j) {
    Scalar* c = C.data() + j * C.outerStride();
    for (Index i = 0; i < rows; ++i)
      c[i] = beta == Scalar(0) ? Scalar(0) : beta * c[i];
    if (transpose_a) {  // C(i, j) += α Σ_k A(k, i) B(k, j): columns of A against column j of B
      for (Index i = 0; i < rows; ++i) {
        const Scalar* a = A.data() + i * A.outerStride();
        Scalar sum = Scalar(0);
        for (Index k = 0; k < inner; ++k)
          sum += a[k] * b(k, j);
        c[i] += alpha * sum;
      }
    } else {  // C(:, j) += α Σ_k A(:, k) B(k, j)
      for (Index k = 0; k < inner; ++k) {
        const Scalar* a = A.data() + k * A.outerStride();
        const Scalar factor = alpha * b(k, j);
        for (Index i = 0; i < rows; ++i)
          c[i] += factor * a[i];
      }
    }
  }
}

}  // namespace ctrl
