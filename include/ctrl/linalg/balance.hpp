#pragma once
/// \file
/// Balancing of a square matrix by a diagonal similarity of powers of 2 (Osborne's iteration, as
/// LAPACK's xGEBAL without its permutations): the spectrum is unchanged exactly, and the
/// entries become comparable where a few of them span the exponent range.

#include <Eigen/Core>
#include <cmath>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Most sweeps `balance_in_place` takes; each sweep moves every index's scale by a power of 2
/// toward the balance of its row and column, and a handful suffice in practice.
inline constexpr int balance_max_sweeps = 32;

/// Replaces M by D⁻¹MD, D diagonal with powers of 2, such that each index's off-diagonal row
/// and column 1-norms end within a factor of about 4 of each other. The diagonal is kept
/// exactly; a row's tiny entries may underflow, a perturbation far below the rounding of the
/// balanced matrix. M = [[0, −5.8e303], [3.1e-294, 0]] becomes [[0, −1.35e5], [1.35e5, 0]],
/// whose squares no longer overflow. O(n²) per sweep, at most `balance_max_sweeps` sweeps.
template <class Derived>
void balance_in_place(Eigen::MatrixBase<Derived>& M) {
  using Scalar = typename Derived::Scalar;
  const Index n = M.rows();
  for (int sweep = 0; sweep < balance_max_sweeps; ++sweep) {
    bool changed = false;
    for (Index i = 0; i < n; ++i) {
      Scalar column = Scalar(0), row = Scalar(0);
      for (Index j = 0; j < n; ++j)
        if (j != i) column += std::abs(M(j, i)), row += std::abs(M(i, j));
      if (!(column > Scalar(0)) || !(row > Scalar(0)) || !std::isfinite(column + row)) continue;
      int column_exponent = 0, row_exponent = 0;
      std::frexp(column, &column_exponent);
      std::frexp(row, &row_exponent);
      const int shift = (row_exponent - column_exponent) / 2;  // column · 2^s, row · 2^−s
      if (shift == 0) continue;
      const Scalar up = std::ldexp(Scalar(1), shift), down = std::ldexp(Scalar(1), -shift);
      if (!(column * up + row * down < Scalar(0.95) * (column + row))) continue;
      const Scalar diagonal = M(i, i);
      M.col(i) *= up;
      M.row(i) *= down;
      M(i, i) = diagonal;
      changed = true;
    }
    if (!changed) return;
  }
}

}  // namespace ctrl
