#pragma once
/// \file
/// Eigenvalues of a symmetric matrix: Householder reduction to tridiagonal form, then the
/// implicit QL iteration with Wilkinson-type shifts (the tred/tql algorithms of EISPACK; G. H.
/// Golub and C. F. Van Loan, "Matrix Computations", 4th ed., §8.3). The definiteness checks use
/// it when the cheap Cholesky certificate is inconclusive. The kernel works on run-time sized
/// views, so it is compiled once per scalar type whatever the sizes of the callers.

#include <cmath>
#include <limits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl {

namespace detail {

/// Reduces the symmetric matrix a (both triangles set) to the tridiagonal T = QᵀAQ by n − 2
/// Householder reflections: d receives the diagonal of T, e(i) the entry between rows i and
/// i + 1 (e(n−1) = 0). a is overwritten; d doubles as workspace.
template <typename Scalar>
void tridiagonalize(MatrixMap<Scalar> a, VectorMap<Scalar> d, VectorMap<Scalar> e) {
  using std::abs;
  using std::sqrt;
  const Index n = a.rows();
  for (Index k = 0; k + 2 < n; ++k) {
    // Reflection H = I − β v vᵀ with H a(k+1:n, k) = α e₁; v is kept in a(k+1:n, k).
    Scalar scale = Scalar(0);
    for (Index i = k + 1; i < n; ++i)
      scale = abs(a(i, k)) > scale ? abs(a(i, k)) : scale;
    d(k) = a(k, k);
    if (scale == Scalar(0)) {
      e(k) = Scalar(0);
      continue;
    }
    Scalar norm2 = Scalar(0);
    for (Index i = k + 1; i < n; ++i) {
      a(i, k) /= scale;
      norm2 += a(i, k) * a(i, k);
    }
    const Scalar x0 = a(k + 1, k);
    const Scalar alpha = x0 > Scalar(0) ? -sqrt(norm2) : sqrt(norm2);
    const Scalar beta = Scalar(1) / (norm2 - alpha * x0);
    a(k + 1, k) = x0 - alpha;
    // p = β A₂₂ v into d(k+1:n), then w = p − (β/2)(pᵀv) v, and A₂₂ ← A₂₂ − v wᵀ − w vᵀ.
    Scalar pv = Scalar(0);
    for (Index i = k + 1; i < n; ++i) {
      Scalar s = Scalar(0);
      for (Index j = k + 1; j < n; ++j)
        s += a(i, j) * a(j, k);
      d(i) = beta * s;
      pv += d(i) * a(i, k);
    }
    const Scalar half = Scalar(0.5) * beta * pv;
    for (Index i = k + 1; i < n; ++i)
      d(i) -= half * a(i, k);
    for (Index j = k + 1; j < n; ++j)
      for (Index i = k + 1; i < n; ++i)
        a(i, j) -= a(i, k) * d(j) + d(i) * a(j, k);
    e(k) = alpha * scale;
  }
  if (n >= 2) {
    d(n - 2) = a(n - 2, n - 2);
    e(n - 2) = a(n - 1, n - 2);
  }
  if (n >= 1) {
    d(n - 1) = a(n - 1, n - 1);
    e(n - 1) = Scalar(0);
  }
}

/// QL sweeps allowed per eigenvalue before `tridiagonal_eigenvalues` gives up: the EISPACK tql
/// limit; the iteration converges cubically, so finite data never reach it.
inline constexpr int ql_max_sweeps_per_root = 60;

/// Eigenvalues of the symmetric tridiagonal matrix (d, e) by the implicit QL iteration, into d
/// (unordered); e is destroyed. False when an eigenvalue needs more than
/// `ql_max_sweeps_per_root` iterations (which finite data do not).
template <typename Scalar>
bool tridiagonal_eigenvalues(VectorMap<Scalar> d, VectorMap<Scalar> e) {
  using std::abs;
  using std::hypot;
  const Index n = d.size();
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  for (Index l = 0; l < n; ++l) {
    int iterations = 0;
    Index m = l;
    do {
      for (m = l; m + 1 < n; ++m)
        if (abs(e(m)) <= eps * (abs(d(m)) + abs(d(m + 1)))) break;
      if (m == l) break;
      if (++iterations > ql_max_sweeps_per_root) return false;
      Scalar g = (d(l + 1) - d(l)) / (Scalar(2) * e(l));
      Scalar r = hypot(g, Scalar(1));
      g = d(m) - d(l) + e(l) / (g + (g >= Scalar(0) ? r : -r));
      Scalar s = Scalar(1), c = Scalar(1), p = Scalar(0);
      bool deflated = false;
      for (Index i = m - 1; i >= l; --i) {
        const Scalar f = s * e(i), b = c * e(i);
        r = hypot(f, g);
        e(i + 1) = r;
        if (r == Scalar(0)) {  // underflow: the matrix splits here
          d(i + 1) -= p;
          e(m) = Scalar(0);
          deflated = true;
          break;
        }
        s = f / r;
        c = g / r;
        g = d(i + 1) - p;
        r = (d(i) - g) * s + Scalar(2) * c * b;
        p = s * r;
        d(i + 1) = g + p;
        g = c * r - b;
      }
      if (deflated) continue;
      d(l) -= p;
      e(l) = g;
      e(m) = Scalar(0);
    } while (m != l);
  }
  return true;
}

/// Eigenvalues of the exactly symmetric, finite matrix a, ascending, into d; a is scaled and
/// destroyed, e is workspace of a's order. False when the iteration fails.
template <typename Scalar>
bool symmetric_eigenvalues_in_place(MatrixMap<Scalar> a, VectorMap<Scalar> d, VectorMap<Scalar> e) {
  const Index n = a.rows();
  Scalar scale = Scalar(0);
  for (Index i = 0; i < a.size(); ++i)
    scale = std::abs(a.data()[i]) > scale ? std::abs(a.data()[i]) : scale;
  if (!(scale < std::numeric_limits<Scalar>::infinity())) return false;
  if (scale == Scalar(0)) {
    for (Index i = 0; i < n; ++i)
      d(i) = Scalar(0);
    return true;
  }
  for (Index i = 0; i < a.size(); ++i)
    a.data()[i] /= scale;
  tridiagonalize(a, d, e);
  if (!tridiagonal_eigenvalues(d, e)) return false;
  for (Index i = 1; i < n; ++i)  // insertion sort, ascending
    for (Index j = i; j > 0 && d(j - 1) > d(j); --j)
      std::swap(d(j - 1), d(j));
  for (Index i = 0; i < n; ++i)
    d(i) *= scale;
  return true;
}

}  // namespace detail

/// Eigenvalues of the symmetric part ½(m + mᵀ) of a square matrix, in ascending order.
/// Fails with `InvalidInput` when m is not square or has a non-finite entry, and with
/// `NumericalFailure` when the QL iteration does not converge. Allocates nothing with fixed
/// sizes.
template <typename Derived>
auto symmetric_eigenvalues(const Eigen::MatrixBase<Derived>& m) {
  using Real = typename Derived::RealScalar;
  constexpr int N = Derived::RowsAtCompileTime;
  using Values = Vector<Real, N>;
  const Index n = m.rows();
  if (m.cols() != n) return Result<Values>(Status::InvalidInput, "M must be square");
  SquareMatrix<Real, N> work(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i)
      work(i, j) = (m(i, j) + m(j, i)) / Real(2);
  Values values(n), workspace(n);
  if (!work.allFinite())
    return Result<Values>(Status::InvalidInput, "M has a non-finite entry", Values::Zero(n));
  if (!detail::symmetric_eigenvalues_in_place<Real>(dynamic_view(work), dynamic_vector_view(values),
                                                    dynamic_vector_view(workspace)))
    return Result<Values>(Status::NumericalFailure, "the QL iteration did not converge", values);
  return Result<Values>(values);
}

}  // namespace ctrl
