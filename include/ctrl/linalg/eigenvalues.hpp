#pragma once
/// \file
/// Eigenvalues of a real square matrix: Householder reduction to upper Hessenberg form, then the
/// Francis double-shift QR iteration on it (the orthes/hqr algorithms of EISPACK; Golub and
/// Van Loan, "Matrix Computations", 4th ed., §7.4–7.5), without eigenvectors. The PBH tests and
/// the reported closed-loop poles of LQR use it. The kernel works on run-time sized views, so
/// it is compiled once per scalar type, and it allocates nothing.

#include <cmath>
#include <complex>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/workspace.hpp"

namespace ctrl {

namespace detail {

/// Overwrites a with the upper Hessenberg matrix QᵀAQ (zeros below the subdiagonal) by n − 2
/// Householder similarity transformations.
template <typename Scalar>
void hessenberg_in_place(MatrixMap<Scalar> a) {
  using std::abs;
  using std::sqrt;
  const Index n = a.rows();
  for (Index k = 0; k + 2 < n; ++k) {
    Scalar scale = Scalar(0);
    for (Index i = k + 1; i < n; ++i)
      scale += abs(a(i, k));
    if (scale == Scalar(0)) continue;
    // v = x/scale − α e₁ kept in a(k+1:n, k) while the reflection is applied.
    Scalar norm2 = Scalar(0);
    for (Index i = k + 1; i < n; ++i) {
      a(i, k) /= scale;
      norm2 += a(i, k) * a(i, k);
    }
    const Scalar x0 = a(k + 1, k);
    const Scalar alpha = x0 > Scalar(0) ? -sqrt(norm2) : sqrt(norm2);
    const Scalar beta = Scalar(1) / (norm2 - alpha * x0);  // 2 / vᵀv
    a(k + 1, k) = x0 - alpha;
    for (Index j = k + 1; j < n; ++j) {  // from the left: A ← (I − β v vᵀ) A
      Scalar s = Scalar(0);
      for (Index i = k + 1; i < n; ++i)
        s += a(i, k) * a(i, j);
      s *= beta;
      for (Index i = k + 1; i < n; ++i)
        a(i, j) -= s * a(i, k);
    }
    for (Index i = 0; i < n; ++i) {  // from the right: A ← A (I − β v vᵀ)
      Scalar s = Scalar(0);
      for (Index j = k + 1; j < n; ++j)
        s += a(i, j) * a(j, k);
      s *= beta;
      for (Index j = k + 1; j < n; ++j)
        a(i, j) -= s * a(j, k);
    }
    a(k + 1, k) = alpha * scale;
    for (Index i = k + 2; i < n; ++i)
      a(i, k) = Scalar(0);
  }
}

/// One Francis double-shift QR step on the active block h(l:nn, l:nn) with the shifts given by
/// the trailing 2 × 2 block (x = h(nn, nn), y = h(nn−1, nn−1), w = h(nn, nn−1) h(nn−1, nn)),
/// starting where two consecutive small subdiagonal entries make the block nearly split.
template <typename Scalar>
void francis_step(MatrixMap<Scalar>& h, Index l, Index nn, Scalar x, Scalar y, Scalar w) {
  using std::abs;
  using std::sqrt;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  Scalar p = 0, q = 0, r = 0, z = 0;
  Index m = nn - 2;
  for (; m >= l; --m) {
    z = h(m, m);
    r = x - z;
    const Scalar s0 = y - z;
    p = (r * s0 - w) / h(m + 1, m) + h(m, m + 1);
    q = h(m + 1, m + 1) - z - r - s0;
    r = h(m + 2, m + 1);
    const Scalar s = abs(p) + abs(q) + abs(r);
    p /= s;
    q /= s;
    r /= s;
    if (m == l) break;
    const Scalar u = abs(h(m, m - 1)) * (abs(q) + abs(r));
    const Scalar v = abs(p) * (abs(h(m - 1, m - 1)) + abs(z) + abs(h(m + 1, m + 1)));
    if (u <= eps * v) break;
  }
  for (Index i = m + 2; i <= nn; ++i) {
    h(i, i - 2) = Scalar(0);
    if (i != m + 2) h(i, i - 3) = Scalar(0);
  }
  for (Index k = m; k <= nn - 1; ++k) {
    const bool last = k == nn - 1;
    if (k != m) {
      p = h(k, k - 1);
      q = h(k + 1, k - 1);
      r = last ? Scalar(0) : h(k + 2, k - 1);
      x = abs(p) + abs(q) + abs(r);
      if (x != Scalar(0)) {
        p /= x;
        q /= x;
        r /= x;
      }
    }
    const Scalar norm = sqrt(p * p + q * q + r * r);
    const Scalar s = p >= Scalar(0) ? norm : -norm;
    if (s == Scalar(0)) continue;
    if (k == m) {
      if (l != m) h(k, k - 1) = -h(k, k - 1);
    } else {
      h(k, k - 1) = -s * x;
    }
    p += s;
    x = p / s;
    y = q / s;
    z = r / s;
    q /= p;
    r /= p;
    for (Index j = k; j <= nn; ++j) {  // row transformation
      p = h(k, j) + q * h(k + 1, j);
      if (!last) {
        p += r * h(k + 2, j);
        h(k + 2, j) -= p * z;
      }
      h(k + 1, j) -= p * y;
      h(k, j) -= p * x;
    }
    const Index last_row = nn < k + 3 ? nn : k + 3;
    for (Index i = l; i <= last_row; ++i) {  // column transformation
      p = x * h(i, k) + y * h(i, k + 1);
      if (!last) {
        p += z * h(i, k + 2);
        h(i, k + 2) -= p * r;
      }
      h(i, k + 1) -= p * q;
      h(i, k) -= p;
    }
  }
}

/// QR sweeps allowed per eigenvalue (or pair) before `hessenberg_eigenvalues` gives up: the
/// EISPACK hqr limit, far above the two or three sweeps a root usually takes.
inline constexpr int qr_max_sweeps_per_root = 60;
/// Every this many sweeps without deflation, an exceptional shift breaks a possible cycle.
inline constexpr int qr_exceptional_shift_period = 10;
/// The exceptional shift of EISPACK hqr: x = y = ¾ s, w = −(7/16) s², s the size of the last
/// two subdiagonal entries.
template <typename Scalar>
constexpr Scalar qr_exceptional_shift_scale = Scalar(0.75);
/// See `qr_exceptional_shift_scale`.
template <typename Scalar>
constexpr Scalar qr_exceptional_shift_product = Scalar(-0.4375);

/// Eigenvalues (re, im) of the upper Hessenberg matrix h by the Francis double-shift QR
/// iteration, with an exceptional shift after every `qr_exceptional_shift_period` iterations
/// without deflation; complex conjugate pairs are stored next to each other, the one with
/// positive imaginary part first.
/// h is destroyed. False when an eigenvalue needs more than `qr_max_sweeps_per_root` iterations.
template <typename Scalar>
bool hessenberg_eigenvalues(MatrixMap<Scalar> h, VectorMap<Scalar> re, VectorMap<Scalar> im) {
  using std::abs;
  using std::sqrt;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Index n = h.rows();
  Scalar norm = Scalar(0);
  for (Index i = 0; i < n; ++i)
    for (Index j = i > 0 ? i - 1 : 0; j < n; ++j)
      norm += abs(h(i, j));
  Index nn = n - 1;
  Scalar shift = Scalar(0);  // sum of the exceptional shifts applied so far
  while (nn >= 0) {
    int iterations = 0;
    Index l = 0;
    do {
      // Look for a negligible subdiagonal entry h(l, l−1).
      for (l = nn; l >= 1; --l) {
        Scalar s = abs(h(l - 1, l - 1)) + abs(h(l, l));
        if (s == Scalar(0)) s = norm;
        if (abs(h(l, l - 1)) <= eps * s) {
          h(l, l - 1) = Scalar(0);
          break;
        }
      }
      Scalar x = h(nn, nn);
      if (l == nn) {  // one root
        re(nn) = x + shift;
        im(nn) = Scalar(0);
        --nn;
        break;
      }
      Scalar y = h(nn - 1, nn - 1);
      Scalar w = h(nn, nn - 1) * h(nn - 1, nn);
      if (l == nn - 1) {  // two roots, of the trailing 2 × 2 block
        const Scalar p = Scalar(0.5) * (y - x);
        const Scalar q = p * p + w;
        Scalar z = sqrt(abs(q));
        x += shift;
        if (q >= Scalar(0)) {
          z = p + (p >= Scalar(0) ? z : -z);
          re(nn - 1) = re(nn) = x + z;
          if (z != Scalar(0)) re(nn) = x - w / z;
          im(nn - 1) = im(nn) = Scalar(0);
        } else {
          re(nn - 1) = re(nn) = x + p;
          im(nn - 1) = z;
          im(nn) = -z;
        }
        nn -= 2;
        break;
      }
      if (++iterations > qr_max_sweeps_per_root) return false;
      if (iterations % qr_exceptional_shift_period == 1 && iterations > 1) {  // exceptional shift
        shift += x;
        for (Index i = 0; i <= nn; ++i)
          h(i, i) -= x;
        const Scalar s = abs(h(nn, nn - 1)) + abs(h(nn - 1, nn - 2));
        x = y = qr_exceptional_shift_scale<Scalar> * s;
        w = qr_exceptional_shift_product<Scalar> * s * s;
      }
      francis_step(h, l, nn, x, y, w);
    } while (true);
  }
  return true;
}

/// The eigenvalues of the finite square matrix a into `values` (n entries): Hessenberg reduction
/// and QR iteration on a copy taken from the workspace (n² + 2n scalars). False when the
/// iteration does not converge.
template <typename Scalar>
bool eigenvalues_view(ConstMatrixMap<Scalar> a, std::complex<Scalar>* values,
                      Workspace<Scalar> ws) {
  const Index n = a.rows();
  MatrixMap<Scalar> h = ws.matrix(n, n);
  VectorMap<Scalar> re = ws.vector(n), im = ws.vector(n);
  h = a;
  hessenberg_in_place(h);
  if (!hessenberg_eigenvalues(h, re, im)) return false;
  for (Index i = 0; i < n; ++i)
    values[i] = std::complex<Scalar>(re(i), im(i));
  return true;
}

}  // namespace detail

/// The n eigenvalues of a real square matrix, complex conjugate pairs next to each other. Fails
/// with `InvalidInput` when m is not square or not finite, and with `NumericalFailure` when the
/// QR iteration does not converge. Allocates nothing with fixed sizes.
template <typename Derived>
auto eigenvalues(const Eigen::MatrixBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime == Dynamic || Derived::ColsAtCompileTime == Dynamic
                        ? Dynamic
                        : Derived::RowsAtCompileTime;
  using Values = Vector<std::complex<Scalar>, N>;
  const Index n = m.rows();
  if (m.cols() != n) return Result<Values>(Status::InvalidInput, "M must be square");
  Values values = Values::Zero(n);
  if (!all_finite(m))
    return Result<Values>(Status::InvalidInput, "M has a non-finite entry", values);
  const SquareMatrix<Scalar, N> copy = m;
  WorkspaceBuffer<Scalar, workspace_capacity(N, 1, 2)> buffer(n * n + 2 * n);
  if (!detail::eigenvalues_view<Scalar>(const_view(copy), values.data(), buffer.workspace()))
    return Result<Values>(Status::NumericalFailure, "the QR iteration did not converge", values);
  return Result<Values>(values);
}

}  // namespace ctrl
