#pragma once
/// \file
/// Cholesky factorization A = LLᵀ of a symmetric positive definite matrix, and the triangular
/// solves with its factor. Plain loops over any Eigen matrix, block or map: with a fixed-size
/// argument the compiler unrolls them (the gain steps of the Riccati recursion and of iLQR, a few
/// inputs), and nothing allocates. Eigen's `LLT` solves the same problem through its blocked
/// level-3 machinery, which costs far more to compile and, at these sizes, more to run.
///
/// Definiteness policy of every solver in ctrl: a matrix is numerically positive definite when
/// the factorization completes with every pivot (the square of a diagonal entry of L) above
/// n·ε·max|a_ij|. Below that floor a pivot is rounding noise, so a numerically singular matrix
/// is not taken for a definite one. The one exception is the interior point of `RiccatiMpc`,
/// whose barrier Hessians have diagonals spanning many orders of magnitude by construction: it
/// measures each pivot against its own diagonal entry (`PivotFloor::Diagonal`).

#include <cmath>
#include <limits>
#include <utility>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// What a Cholesky pivot is compared with.
enum class PivotFloor {
  /// n·ε times the largest entry of A (the file comment's test).
  Scale,
  /// n·ε times the pivot's own diagonal entry of A: invariant under a diagonal scaling of A, for
  /// matrices whose diagonal spans many orders of magnitude by construction (the barrier
  /// Hessians of an interior-point method).
  Diagonal,
};

/// Overwrites the lower triangle of `a` with the Cholesky factor L of A = LLᵀ, reading only the
/// lower triangle of A (the strictly upper triangle is left as it was). False, with `a` partly
/// overwritten, when A is not numerically positive definite (a pivot at or below the floor
/// `floor` says) or has a non-finite entry. An empty matrix factors.
template <class M>
bool cholesky_in_place(M&& a, PivotFloor floor = PivotFloor::Scale) {
  using Scalar = typename std::decay_t<M>::Scalar;
  using std::abs;
  using std::sqrt;
  const Index n = a.rows();
  Scalar scale = Scalar(0);
  if (floor == PivotFloor::Scale)
    for (Index j = 0; j < n; ++j)
      for (Index i = j; i < n; ++i)
        scale = abs(a(i, j)) > scale ? abs(a(i, j)) : scale;
  const Scalar relative = Scalar(n) * std::numeric_limits<Scalar>::epsilon();
  for (Index k = 0; k < n; ++k) {
    Scalar pivot = a(k, k);
    const Scalar least = relative * (floor == PivotFloor::Scale ? scale : abs(a(k, k)));
    for (Index j = 0; j < k; ++j)
      pivot -= a(k, j) * a(k, j);
    if (!(pivot > least) || !(pivot < std::numeric_limits<Scalar>::infinity())) return false;
    const Scalar d = sqrt(pivot);
    a(k, k) = d;
    for (Index i = k + 1; i < n; ++i) {
      Scalar s = a(i, k);
      for (Index j = 0; j < k; ++j)
        s -= a(i, j) * a(k, j);
      a(i, k) = s / d;
    }
  }
  return true;
}

/// Overwrites B with L⁻¹B, L the lower triangle of `factor` (its strictly upper triangle is not
/// read). Precondition: the diagonal of L is nonzero.
template <class Factor, class Rhs>
void lower_solve_in_place(const Factor& factor, Rhs&& B) {
  using Scalar = typename std::decay_t<Rhs>::Scalar;
  const Index n = factor.rows();
  // Column-oriented: each solved entry updates the rest of its column by an axpy down a stored
  // column of L, independent updates where the dot-product form waits on a chain of dependent
  // multiply-adds per entry.
  for (Index c = 0; c < B.cols(); ++c)
    for (Index k = 0; k < n; ++k) {
      const Scalar x = B(k, c) / factor(k, k);
      B(k, c) = x;
      for (Index i = k + 1; i < n; ++i)
        B(i, c) -= factor(i, k) * x;
    }
}

/// Overwrites B with L⁻ᵀB, L the lower triangle of `factor`.
template <class Factor, class Rhs>
void lower_transpose_solve_in_place(const Factor& factor, Rhs&& B) {
  using Scalar = typename std::decay_t<Rhs>::Scalar;
  const Index n = factor.rows();
  // Column-oriented as well: the updates of one step are independent of each other, where the
  // dot-product form waits on one chain of dependent multiply-adds per entry.
  for (Index c = 0; c < B.cols(); ++c)
    for (Index k = n - 1; k >= 0; --k) {
      const Scalar x = B(k, c) / factor(k, k);
      B(k, c) = x;
      for (Index i = 0; i < k; ++i)
        B(i, c) -= factor(k, i) * x;
    }
}

/// Overwrites B with (LLᵀ)⁻¹B = A⁻¹B, L the lower triangle of `factor` as left by
/// `cholesky_in_place`. Works with fixed and dynamic sizes, blocks and maps; allocates nothing.
template <class Factor, class Rhs>
void cholesky_solve_in_place(const Factor& factor, Rhs&& B) {
  lower_solve_in_place(factor, B);
  lower_transpose_solve_in_place(factor, B);
}

}  // namespace ctrl
