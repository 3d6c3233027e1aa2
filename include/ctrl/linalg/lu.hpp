#pragma once
/// \file
/// LU factorization with partial pivoting, PA = LU, and the solves with A and Aᵀ. Plain loops over
/// any Eigen matrix or map (unrolled for fixed sizes, shared through a `MatrixMap` otherwise);
/// nothing allocates.

#include <cmath>
#include <limits>
#include <utility>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Overwrites `a` with the factors of PA = LU (L unit lower triangular below the diagonal, U on
/// and above it) and `pivots` with the row exchanges: at step k, row k was swapped with row
/// pivots(k) ≥ k. False when a pivot is zero or not finite (A singular, or non-finite data).
template <class M, class Pivots>
bool lu_in_place(M&& a, Pivots&& pivots) {
  using Scalar = typename std::decay_t<M>::Scalar;
  using std::abs;
  const Index n = a.rows();
  for (Index k = 0; k < n; ++k) {
    Index p = k;
    Scalar largest = abs(a(k, k));
    for (Index i = k + 1; i < n; ++i)
      if (abs(a(i, k)) > largest) largest = abs(a(i, k)), p = i;
    pivots(k) = p;
    if (!(largest > Scalar(0)) || !(largest < std::numeric_limits<Scalar>::infinity()))
      return false;
    if (p != k)
      for (Index j = 0; j < n; ++j)
        std::swap(a(k, j), a(p, j));
    for (Index i = k + 1; i < n; ++i)
      a(i, k) /= a(k, k);
    for (Index j = k + 1; j < n; ++j) {
      const Scalar akj = a(k, j);
      for (Index i = k + 1; i < n; ++i)
        a(i, j) -= a(i, k) * akj;
    }
  }
  return true;
}

/// Overwrites B with A⁻¹B from the factors of `lu_in_place`. Column-oriented substitutions (one
/// multiple of a column of L or U subtracted at a time), which read the factors contiguously.
template <class M, class Pivots, class Rhs>
void lu_solve_in_place(const M& lu, const Pivots& pivots, Rhs&& B) {
  const Index n = lu.rows();
  for (Index c = 0; c < B.cols(); ++c) {
    for (Index k = 0; k < n; ++k)
      if (pivots(k) != k) std::swap(B(k, c), B(pivots(k), c));
    for (Index k = 0; k < n; ++k)  // L y = P b
      for (Index i = k + 1; i < n; ++i)
        B(i, c) -= lu(i, k) * B(k, c);
    for (Index k = n - 1; k >= 0; --k) {  // U x = y
      B(k, c) /= lu(k, k);
      for (Index i = 0; i < k; ++i)
        B(i, c) -= lu(i, k) * B(k, c);
    }
  }
}

/// Overwrites B with A⁻ᵀB from the factors of `lu_in_place`: Aᵀ = UᵀLᵀP, so Uᵀy = b, Lᵀz = y and
/// x = Pᵀz.
template <class M, class Pivots, class Rhs>
void lu_transpose_solve_in_place(const M& lu, const Pivots& pivots, Rhs&& B) {
  using Scalar = typename std::decay_t<Rhs>::Scalar;
  const Index n = lu.rows();
  for (Index c = 0; c < B.cols(); ++c) {
    for (Index i = 0; i < n; ++i) {  // Uᵀ y = b
      Scalar s = B(i, c);
      for (Index j = 0; j < i; ++j)
        s -= lu(j, i) * B(j, c);
      B(i, c) = s / lu(i, i);
    }
    for (Index i = n - 1; i >= 0; --i) {  // Lᵀ z = y
      Scalar s = B(i, c);
      for (Index j = i + 1; j < n; ++j)
        s -= lu(j, i) * B(j, c);
      B(i, c) = s;
    }
    for (Index k = n - 1; k >= 0; --k)
      if (pivots(k) != k) std::swap(B(k, c), B(pivots(k), c));
  }
}

}  // namespace ctrl
