#pragma once
/// \file
/// Norms of run-time sized views by plain loops, compiled once per scalar type: an Eigen
/// reduction (`m.cwiseAbs().maxCoeff()`) compiles once per expression type, which for the
/// fixed-size members of a controller is once per member.

#include <cmath>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl {

/// Largest absolute entry of m; 0 when m is empty.
template <typename Scalar>
Scalar max_abs(ConstMatrixMap<Scalar> m) {
  using std::abs;
  Scalar best = Scalar(0);
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i)
      best = abs(m(i, j)) > best ? abs(m(i, j)) : best;
  return best;
}

/// Largest absolute row sum of m (its ∞-norm); 0 when m is empty.
template <typename Scalar>
Scalar norm_inf(ConstMatrixMap<Scalar> m) {
  using std::abs;
  Scalar best = Scalar(0);
  for (Index i = 0; i < m.rows(); ++i) {
    Scalar sum = Scalar(0);
    for (Index j = 0; j < m.cols(); ++j)
      sum += abs(m(i, j));
    best = sum > best ? sum : best;
  }
  return best;
}

/// Euclidean norm of row i of m without overflow or underflow in the squares (a row of 1e200 has
/// norm 1e200, not +∞): the entries are scaled by the largest before they are squared. 0 for a
/// zero row.
template <typename Scalar>
Scalar row_norm(ConstMatrixMap<Scalar> m, Index i) {
  using std::abs;
  Scalar scale = Scalar(0);
  for (Index j = 0; j < m.cols(); ++j)
    scale = abs(m(i, j)) > scale ? abs(m(i, j)) : scale;
  if (!(scale > Scalar(0)) || !std::isfinite(scale)) return scale;
  // A multiplication per entry, unless the reciprocal of a denormal scale overflows.
  const Scalar inverse = Scalar(1) / scale;
  const bool multiply = std::isfinite(inverse);
  Scalar sum = Scalar(0);
  for (Index j = 0; j < m.cols(); ++j) {
    const Scalar scaled = multiply ? m(i, j) * inverse : m(i, j) / scale;
    sum += scaled * scaled;
  }
  return scale * std::sqrt(sum);
}

}  // namespace ctrl
