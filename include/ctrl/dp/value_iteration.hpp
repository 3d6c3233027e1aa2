#pragma once
/// \file
/// Infinite-horizon value iteration (section 3.3.1): repeated Bellman backups V ← T V from
/// V₀ = h until successive iterates differ by at most a tolerance, then the greedy policy of
/// the last iterate.

#include <Eigen/Core>
#include <cmath>
#include <utility>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/mdp.hpp"
#include "ctrl/dp/solution.hpp"

namespace ctrl {

/// Value iteration on a finite problem. Allocates its two value buffers and the policy once;
/// each sweep (`bellman_backup`) allocates nothing.
///
/// Statuses: `InvalidInput` when `mdp.validate()` fails or the options are out of range
/// (tolerance ≤ 0 or not finite, max_iterations < 1); `MaxIterations` when the cap is reached
/// first (the value holds the last iterate and its greedy policy) — with γ = 1 this is what
/// happens when some state cannot reach a terminal state; `NumericalFailure` when an iterate
/// stops being finite.
template <typename Scalar>
Result<DpSolution<Scalar>> value_iteration(const FiniteMdp<Scalar>& mdp,
                                           const DpOptions<Scalar>& options = {}) {
  const Outcome valid = mdp.validate();
  if (!valid) return {valid.status(), valid.message()};
  if (!(options.tolerance > Scalar(0)) || !std::isfinite(options.tolerance) ||
      options.max_iterations < 1)
    return {Status::InvalidInput, "tolerance must be positive and finite, max_iterations >= 1"};

  DpSolution<Scalar> solution;
  solution.value = mdp.terminal_costs();
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> next(mdp.num_states());
  solution.policy = StationaryPolicy(mdp.num_states());
  for (Index k = 1; k <= options.max_iterations; ++k) {
    const Scalar change = bellman_backup(mdp, solution.value, next, solution.policy.actions());
    solution.value.swap(next);
    solution.iterations = k;
    if (!std::isfinite(change) || !solution.value.allFinite())
      return {Status::NumericalFailure, "value iteration diverged to a non-finite value",
              std::move(solution)};
    if (change <= options.tolerance) {
      greedy_actions(mdp, solution.value, solution.policy.actions());
      return Result<DpSolution<Scalar>>(std::move(solution));
    }
  }
  greedy_actions(mdp, solution.value, solution.policy.actions());
  return {Status::MaxIterations, "value iteration reached max_iterations before the tolerance",
          std::move(solution)};
}

}  // namespace ctrl
