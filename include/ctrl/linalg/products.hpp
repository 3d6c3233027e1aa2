#pragma once
/// \file
/// The matrix products and the norm of the doubling iterations (Riccati, Lyapunov, stability
/// certificate), chosen for the small fixed sizes of control problems.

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
