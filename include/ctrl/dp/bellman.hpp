#pragma once
/// \file
/// The Bellman operator of a finite problem (section 3.3.1),
///   (T V)(x) = min_u [ g(x, u) + γ Σ_k p_k(x, u) V(x'_k) ]  for non-terminal x,  h(x) otherwise,
/// its greedy policy and its residual. Ties between actions go to the lowest action index.
/// Nothing here allocates.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "ctrl/core/types.hpp"
#include "ctrl/dp/mdp.hpp"

namespace ctrl {

/// Minimum over actions of Q(x, u) for values V, written to `value`; returns the minimizing
/// action (the lowest index among ties). A terminal x gives h(x) and action 0.
/// Precondition: a valid problem, 0 ≤ x < S, V of length S.
template <typename Scalar, typename DerivedV>
Index bellman_min(const FiniteMdp<Scalar>& mdp, Index x, const Eigen::DenseBase<DerivedV>& V,
                  Scalar& value) {
  if (mdp.is_terminal(x)) {
    value = mdp.terminal_cost(x);
    return 0;
  }
  Index best = 0;
  Scalar best_q = mdp.q_value(x, 0, V);
  for (Index u = 1; u < mdp.num_actions(); ++u) {
    const Scalar q = mdp.q_value(x, u, V);
    if (q < best_q) {
      best_q = q;
      best = u;
    }
  }
  value = best_q;
  return best;
}

/// One Bellman backup, the sweep of value iteration: `out` = T V and `greedy` = the minimizing
/// actions. Returns max_x |out(x) − V(x)|. Allocates nothing; `out` and `greedy` must already
/// have length S and `out` must not alias V. Precondition: a valid problem.
template <typename Scalar, typename DerivedV, typename DerivedOut>
Scalar bellman_backup(const FiniteMdp<Scalar>& mdp, const Eigen::MatrixBase<DerivedV>& V,
                      Eigen::MatrixBase<DerivedOut>& out, IndexVector& greedy) {
  Scalar change(0);
  for (Index x = 0; x < mdp.num_states(); ++x) {
    Scalar v;
    greedy(x) = bellman_min(mdp, x, V, v);
    out(x) = v;
    change = std::max(change, std::abs(v - V(x)));
  }
  return change;
}

/// Greedy policy of values V: in every state the action minimizing Q(x, u), written to
/// `greedy` (length S). Allocates nothing. Precondition: a valid problem.
template <typename Scalar, typename DerivedV>
void greedy_actions(const FiniteMdp<Scalar>& mdp, const Eigen::MatrixBase<DerivedV>& V,
                    IndexVector& greedy) {
  for (Index x = 0; x < mdp.num_states(); ++x) {
    Scalar v;
    greedy(x) = bellman_min(mdp, x, V, v);
  }
}

/// Bellman residual ‖T V − V‖∞, zero exactly at the solution of the Bellman equation.
/// A NaN anywhere makes the residual NaN. Allocates nothing. Precondition: a valid problem.
template <typename Scalar, typename DerivedV>
Scalar bellman_residual(const FiniteMdp<Scalar>& mdp, const Eigen::MatrixBase<DerivedV>& V) {
  Scalar residual(0);
  for (Index x = 0; x < mdp.num_states(); ++x) {
    Scalar v;
    bellman_min(mdp, x, V, v);
    const Scalar r = std::abs(v - V(x));
    if (std::isnan(r)) return r;
    residual = std::max(residual, r);
  }
  return residual;
}

}  // namespace ctrl
