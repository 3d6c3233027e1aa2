#pragma once
/// \file
/// Norms of run-time sized views by plain loops, compiled once per scalar type: an Eigen
/// reduction (`m.cwiseAbs().maxCoeff()`) compiles once per expression type, which for the
/// fixed-size members of a controller is once per member.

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

}  // namespace ctrl
