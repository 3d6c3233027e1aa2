#pragma once
/// \file
/// LU factorization with partial pivoting, PA = LU, and the solves with A and Aᵀ, for any Eigen
/// matrix or map; nothing allocates. Small fixed sizes (up to `lu_loop_solve_max_order`) solve by
/// plain loops, which the compiler unrolls; larger and run-time sizes use Eigen's blocked
/// triangular solves, which vectorize across the right-hand sides.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Largest fixed order whose LU solves run as plain loops; larger and run-time orders use
/// Eigen's blocked triangular solves.
inline constexpr int lu_loop_solve_max_order = 8;

/// Overwrites `a` with the factors of PA = LU (L unit lower triangular below the diagonal, U on
/// and above it) and `pivots` with the row exchanges: at step k, row k was swapped with row
/// pivots(k) ≥ k. False when a pivot is zero or not finite (A singular, or non-finite data).
template <class M, class Pivots>
bool lu_in_place(M&& a, Pivots&& pivots) {
  using Scalar = typename std::decay_t<M>::Scalar;
  const Index n = a.rows();
  for (Index k = 0; k < n; ++k) {
    const Index rest = n - k - 1;
    Index p = 0;
    const Scalar largest = a.col(k).tail(n - k).cwiseAbs().maxCoeff(&p);
    p += k;
    pivots(k) = p;
    if (!(largest > Scalar(0)) || !(largest < std::numeric_limits<Scalar>::infinity()))
      return false;
    if (p != k) a.row(k).swap(a.row(p));
    // A rank-one update of vectors (an outer product); a 1 × 1 matrix has none, and its row(k)
    // would be a column vector.
    if constexpr (std::decay_t<M>::RowsAtCompileTime != 1) {
      a.col(k).tail(rest) /= a(k, k);
      a.bottomRightCorner(rest, rest).noalias() -= a.col(k).tail(rest) * a.row(k).tail(rest);
    }
  }
  return true;
}

/// Overwrites B with A⁻¹B from the factors of `lu_in_place`.
template <class M, class Pivots, class Rhs>
void lu_solve_in_place(const M& lu, const Pivots& pivots, Rhs&& B) {
  using Scalar = typename std::decay_t<Rhs>::Scalar;
  const Index n = lu.rows();
  for (Index k = 0; k < n; ++k)
    if (pivots(k) != k) B.row(k).swap(B.row(pivots(k)));
  if constexpr (M::RowsAtCompileTime == Dynamic || M::RowsAtCompileTime > lu_loop_solve_max_order) {
    lu.template triangularView<Eigen::UnitLower>().solveInPlace(B);
    lu.template triangularView<Eigen::Upper>().solveInPlace(B);
  } else {
    for (Index c = 0; c < B.cols(); ++c) {
      for (Index i = 0; i < n; ++i) {  // L y = P b
        Scalar s = B(i, c);
        for (Index j = 0; j < i; ++j)
          s -= lu(i, j) * B(j, c);
        B(i, c) = s;
      }
      for (Index i = n - 1; i >= 0; --i) {  // U x = y
        Scalar s = B(i, c);
        for (Index j = i + 1; j < n; ++j)
          s -= lu(i, j) * B(j, c);
        B(i, c) = s / lu(i, i);
      }
    }
  }
}

/// Overwrites B with A⁻ᵀB from the factors of `lu_in_place`: Aᵀ = UᵀLᵀP, so UᵀY = B, LᵀZ = Y and
/// X = PᵀZ.
template <class M, class Pivots, class Rhs>
void lu_transpose_solve_in_place(const M& lu, const Pivots& pivots, Rhs&& B) {
  using Scalar = typename std::decay_t<Rhs>::Scalar;
  const Index n = lu.rows();
  if constexpr (M::RowsAtCompileTime == Dynamic || M::RowsAtCompileTime > lu_loop_solve_max_order) {
    lu.template triangularView<Eigen::Upper>().transpose().solveInPlace(B);
    lu.template triangularView<Eigen::UnitLower>().transpose().solveInPlace(B);
  } else {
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
    }
  }
  for (Index k = n - 1; k >= 0; --k)
    if (pivots(k) != k) B.row(k).swap(B.row(pivots(k)));
}

}  // namespace ctrl
