#pragma once
/// \file
/// Finite-horizon backward induction, the Bellman recursion of section 3.3.1 over H stages:
///   V_H = h,   V_t(x) = min_u [ g(x, u) + γ Σ_k p_k(x, u) V_{t+1}(x'_k) ],   t = H−1, ..., 0,
/// with V_t(x) = h(x) at terminal states. It is the discrete counterpart of the Riccati
/// recursion (3.19), and gives a time-varying policy u = π_t(x).

#include <Eigen/Core>
#include <utility>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/mdp.hpp"
#include "ctrl/dp/policy.hpp"

namespace ctrl {

/// Cost-to-go and policy of a finite-horizon problem.
template <typename Scalar = double>
struct FiniteHorizonSolution {
  /// S × (H+1): column t is V_t, the optimal expected cost from stage t; column H is h.
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cost_to_go;
  /// The minimizing actions of every stage, u = policy(t, x) for 0 ≤ t < H.
  TimeVaryingPolicy policy;
};

/// Backward induction over `horizon` stages. Each stage is one Bellman backup (allocation
/// free); the result is allocated once, up front.
///
/// Statuses: `InvalidInput` when `mdp.validate()` fails or horizon < 1; `NumericalFailure` when
/// a cost-to-go overflows (finite costs near the largest double can add up to ±∞ or meet as
/// ∞ − ∞); the failing stage then holds its non-finite backup and the stages before it zeros.
template <typename Scalar>
Result<FiniteHorizonSolution<Scalar>> backward_induction(const FiniteMdp<Scalar>& mdp,
                                                         Index horizon) {
  const Outcome valid = mdp.validate();
  if (!valid) return {valid.status(), valid.message()};
  if (horizon < 1) return {Status::InvalidInput, "the horizon must be at least one stage"};
  FiniteHorizonSolution<Scalar> solution;
  solution.cost_to_go.setZero(mdp.num_states(), horizon + 1);
  solution.cost_to_go.col(horizon) = mdp.terminal_costs();
  solution.policy = TimeVaryingPolicy(horizon, mdp.num_states());
  IndexVector stage_actions(mdp.num_states());
  for (Index t = horizon - 1; t >= 0; --t) {
    auto out = solution.cost_to_go.col(t);
    bellman_backup(mdp, solution.cost_to_go.col(t + 1), out, stage_actions);
    solution.policy.actions().col(t) = stage_actions;
    if (!all_finite(out))
      return {Status::NumericalFailure, "the cost-to-go overflowed", std::move(solution)};
  }
  return Result<FiniteHorizonSolution<Scalar>>(std::move(solution));
}

}  // namespace ctrl
