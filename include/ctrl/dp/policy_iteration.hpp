#pragma once
/// \file
/// Infinite-horizon policy iteration (section 3.3.1): exact evaluation of the current policy by
/// solving the linear system V = g_π + γ P_π V, then greedy improvement, until no action
/// changes. The evaluation is a dense LU factorization of an S × S matrix (O(S³) per
/// iteration), meant for problems of up to about a thousand states; value iteration scales
/// further.

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/mdp.hpp"
#include "ctrl/dp/policy.hpp"
#include "ctrl/dp/solution.hpp"

namespace ctrl {

/// Policy iteration from `initial` (by default the greedy policy of the terminal costs h).
/// The greedy action (lowest index among ties) replaces the current one only when it lowers
/// Q(x, ·) by more than `options.tolerance` times max(1, |V(x)|), so ties cannot make it cycle. The
/// returned value is the exact value of the returned policy. With γ = 1 every policy met must be
/// proper (reach a terminal state with probability one from every state); give a proper `initial`
/// policy then.
///
/// Statuses: `InvalidInput` when `mdp.validate()` fails, the options are out of range, or
/// `initial` has the wrong length or an action outside [0, A); `NumericalFailure` when a policy
/// evaluation is singular or not finite (with γ = 1: a policy that never reaches a terminal
/// state; the value holds the last good evaluation, or the terminal costs h when no policy was
/// evaluated, so it is always finite); `MaxIterations` when
/// `options.max_iterations` evaluations did not settle the policy.
template <typename Scalar>
Result<DpSolution<Scalar>> policy_iteration(const FiniteMdp<Scalar>& mdp,
                                            const DpOptions<Scalar>& options = {},
                                            const StationaryPolicy& initial = {}) {
  using ScalarVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using ScalarMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Outcome valid = mdp.validate();
  if (!valid) return {valid.status(), valid.message()};
  if (!(options.tolerance > Scalar(0)) || !std::isfinite(options.tolerance) ||
      options.max_iterations < 1)
    return {Status::InvalidInput, "tolerance must be positive and finite, max_iterations >= 1"};
  const Index n = mdp.num_states();
  const Index m = mdp.num_actions();

  DpSolution<Scalar> solution;
  solution.value = mdp.terminal_costs();
  solution.policy = StationaryPolicy(n);
  IndexVector& pi = solution.policy.actions();
  if (initial.num_states() == 0) {
    greedy_actions(mdp, solution.value, pi);
  } else {
    if (initial.num_states() != n)
      return {Status::InvalidInput, "the initial policy must have one action per state"};
    if ((initial.actions().array() < 0).any() || (initial.actions().array() >= m).any())
      return {Status::InvalidInput, "the initial policy has an action out of range"};
    pi = initial.actions();
  }

  ScalarMatrix system(n, n);
  ScalarVector rhs(n);
  ScalarVector v(n);
  Eigen::PartialPivLU<ScalarMatrix> lu(n);
  const Scalar gamma = mdp.discount();
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  for (Index it = 1; it <= options.max_iterations; ++it) {
    // Evaluation: (I − γ P_π) V = g_π on non-terminal rows, V(x) = h(x) on terminal rows.
    system.setIdentity();
    for (Index x = 0; x < n; ++x) {
      if (mdp.is_terminal(x)) {
        rhs(x) = mdp.terminal_cost(x);
        continue;
      }
      rhs(x) = mdp.cost(x, pi(x));
      for (Index k = 0; k < mdp.num_successors(); ++k)
        system(x, mdp.successor(x, pi(x), k)) -= gamma * mdp.probability(x, pi(x), k);
    }
    lu.compute(system);
    v.noalias() = lu.solve(rhs);
    const bool singular = !v.allFinite() || !(lu.rcond() > Scalar(n) * eps);
    if (singular) {
      return {Status::NumericalFailure,
              "policy evaluation is singular: the policy does not reach a terminal state",
              std::move(solution)};
    }
    solution.value = v;
    solution.iterations = it;

    // Improvement: switch only on a clear gain.
    bool changed = false;
    for (Index x = 0; x < n; ++x) {
      if (mdp.is_terminal(x)) continue;
      Scalar best_q;
      const Index best = bellman_min(mdp, x, v, best_q);
      const Scalar margin = options.tolerance * std::max(Scalar(1), std::abs(v(x)));
      if (best != pi(x) && best_q < mdp.q_value(x, pi(x), v) - margin) {
        pi(x) = best;
        changed = true;
      }
    }
    if (!changed) return Result<DpSolution<Scalar>>(std::move(solution));
  }
  return {Status::MaxIterations,
          "policy iteration reached max_iterations with the policy still changing",
          std::move(solution)};
}

}  // namespace ctrl
