#pragma once
/// \file
/// Numerical rank test of a tall real or complex matrix by Householder QR with column pivoting
/// (Golub and Van Loan, "Matrix Computations", 4th ed., §5.4.2): with the largest remaining
/// column moved to the front at each step, |R_00| ≥ |R_11| ≥ … ≥ |R_{n−1,n−1}|, and the matrix
/// has full column rank when the last of them is not negligible against the first. The PBH
/// stabilizability and detectability tests use it on [A − λI; B] and [A − λI; C]. The kernel
/// works on run-time sized views (one compilation per scalar type) and allocates nothing.

#include <cmath>
#include <complex>
#include <type_traits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl {

namespace detail {

/// |z|² for real or complex z.
template <typename T>
auto squared_modulus(const T& z) {
  using std::norm;
  if constexpr (std::is_arithmetic_v<T>)
    return z * z;
  else
    return norm(z);
}

/// The complex conjugate of z; z itself for real z (std::conj would return a complex number).
template <typename T>
T conjugate(const T& z) {
  if constexpr (std::is_arithmetic_v<T>)
    return z;
  else
    return std::conj(z);
}

/// Reduces column j of a to the next Householder step: a(k:m, j) ← (I − 2vvᴴ/vᴴv) a(k:m, j) with
/// v stored in a(k:m, k) (v_k in `head`).
template <typename T, typename Real>
void reflect_column(MatrixMap<T>& a, Index k, Index j, const T& head, Real vv) {
  const Index m = a.rows();
  T s = conjugate(head) * a(k, j);
  for (Index i = k + 1; i < m; ++i)
    s += conjugate(a(i, k)) * a(i, j);
  s *= Real(2) / vv;
  a(k, j) -= s * head;
  for (Index i = k + 1; i < m; ++i)
    a(i, j) -= s * a(i, k);
}

}  // namespace detail

/// True when the m × n matrix a (m ≥ n ≥ 1) has full column rank: the last diagonal entry of its
/// column-pivoted QR exceeds rel_tol times the first (a zero matrix has rank 0). a is
/// overwritten; `norms` is workspace of length n. Works for real and complex entries.
template <typename T, typename Real>
bool has_full_column_rank(MatrixMap<T> a, VectorMap<Real> norms, Real rel_tol) {
  using std::sqrt;
  const Index m = a.rows(), n = a.cols();
  if (n == 0) return true;
  if (m < n) return false;
  Real first = Real(0);
  for (Index k = 0; k < n; ++k) {
    // Squared norms of the remaining columns, recomputed at every step (downdating them would
    // lose digits to cancellation; recomputing costs as much as the reflection itself).
    for (Index j = k; j < n; ++j) {
      Real s = Real(0);
      for (Index i = k; i < m; ++i)
        s += detail::squared_modulus(a(i, j));
      norms(j) = s;
    }
    Index p = k;
    for (Index j = k + 1; j < n; ++j)
      if (norms(j) > norms(p)) p = j;
    if (p != k) {
      a.col(k).swap(a.col(p));
      std::swap(norms(k), norms(p));
    }
    const Real column = sqrt(norms(k));  // |R_kk|
    if (k == 0) first = column;
    if (!(first > Real(0)) || !(column > rel_tol * first)) return false;
    // v = x − α e₁ with α = −e^{i arg x₀} ‖x‖, so that no cancellation occurs in v₀.
    const T x0 = a(k, k);
    const Real modulus = sqrt(detail::squared_modulus(x0));
    const T phase = modulus > Real(0) ? x0 / modulus : T(1);
    const T head = x0 + phase * column;
    const Real vv = detail::squared_modulus(head) + norms(k) - detail::squared_modulus(x0);
    for (Index j = k + 1; j < n; ++j)
      detail::reflect_column(a, k, j, head, vv);
  }
  return true;
}

}  // namespace ctrl
