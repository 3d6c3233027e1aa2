#pragma once
/// \file
/// Forward and back substitution with a small Cholesky factor, for the gain steps of iLQR and
/// of the box QP. Eigen's `LLT::solve` with a matrix right-hand side goes through its blocked
/// level-3 triangular solver, whose set-up dominates for the 1–4 inputs of a control problem;
/// these loops are fully unrolled for fixed sizes and allocate nothing.

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Overwrites B with (L Lᵀ)⁻¹ B, where L is the lower triangle of `factor` (as stored by
/// `Eigen::LLT::matrixLLT()`). Precondition: the diagonal of L is nonzero and finite (a
/// successful factorization of a positive definite matrix); the strictly upper triangle of
/// `factor` is not read. Works with fixed and dynamic sizes; allocates nothing.
template <class Factor, class Rhs>
void cholesky_solve_in_place(const Eigen::MatrixBase<Factor>& factor, Eigen::MatrixBase<Rhs>& B) {
  using Scalar = typename Rhs::Scalar;
  const Index n = factor.rows();
  for (Index c = 0; c < B.cols(); ++c) {
    for (Index i = 0; i < n; ++i) {  // L y = b
      Scalar s = B(i, c);
      for (Index j = 0; j < i; ++j)
        s -= factor(i, j) * B(j, c);
      B(i, c) = s / factor(i, i);
    }
    for (Index i = n - 1; i >= 0; --i) {  // Lᵀ x = y
      Scalar s = B(i, c);
      for (Index j = i + 1; j < n; ++j)
        s -= factor(j, i) * B(j, c);
      B(i, c) = s / factor(i, i);
    }
  }
}

}  // namespace ctrl
