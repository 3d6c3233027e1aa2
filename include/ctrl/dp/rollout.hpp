#pragma once
/// \file
/// Discrete-step simulation of a finite problem under a policy u = policy(t, x): the
/// counterpart for finite problems of the ODE `simulate`, used to run the closed-loop and
/// open-loop plans of Figure 3.1.

#include <Eigen/Core>
#include <algorithm>
#include <utility>
#include <vector>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/dp/mdp.hpp"

namespace ctrl {

/// A simulated path: states x_0..x_T and actions u_0..u_{T−1}.
struct Rollout {
  std::vector<Index> states;   ///< x_0..x_T
  std::vector<Index> actions;  ///< u_0..u_{T−1}
  /// True when the path ended in a terminal state.
  bool reached_terminal = false;
  /// Number of steps T taken.
  Index steps() const { return static_cast<Index>(actions.size()); }
};

/// Runs `policy` from state x0 for at most `max_steps` steps, stopping early at a terminal
/// state. At each step the successor is drawn from the transition probabilities with
/// `uniform()`, a callable returning numbers in [0, 1): the slot taken is the first one of
/// positive probability whose cumulative probability exceeds the draw. For a deterministic problem
/// the draw does not matter (pass, e.g., `[] { return 0.0; }`).
///
/// Statuses: `InvalidInput` when `mdp.validate()` fails, x0 is out of range, max_steps < 0, or
/// the policy returns an action outside [0, A) (the path up to that point is returned).
template <typename Scalar, typename Policy, typename Uniform>
Result<Rollout> rollout(const FiniteMdp<Scalar>& mdp, const Policy& policy, Index x0,
                        Index max_steps, Uniform&& uniform) {
  const Outcome valid = mdp.validate();
  if (!valid) return {valid.status(), valid.message()};
  if (x0 < 0 || x0 >= mdp.num_states())
    return {Status::InvalidInput, "x0 must be a state in [0, num_states())"};
  if (max_steps < 0) return {Status::InvalidInput, "max_steps must not be negative"};
  Rollout path;
  const auto reserved = static_cast<std::size_t>(std::min<Index>(max_steps, 4096));
  path.states.reserve(reserved + 1);
  path.actions.reserve(reserved);
  Index x = x0;
  path.states.push_back(x);
  for (Index t = 0; t < max_steps && !mdp.is_terminal(x); ++t) {
    const Index u = policy(t, x);
    if (u < 0 || u >= mdp.num_actions())
      return {Status::InvalidInput, "the policy returned an action out of range", std::move(path)};
    const Scalar draw = static_cast<Scalar>(uniform());
    Index k = -1;
    Index last_positive = 0;
    Scalar cumulative(0);
    for (Index j = 0; j < mdp.num_successors(); ++j) {
      const Scalar p = mdp.probability(x, u, j);
      if (!(p > Scalar(0))) continue;
      last_positive = j;
      cumulative += p;
      if (k < 0 && draw < cumulative) k = j;
    }
    if (k < 0) k = last_positive;  // a draw at or above the rounded total
    x = mdp.successor(x, u, k);
    path.actions.push_back(u);
    path.states.push_back(x);
  }
  path.reached_terminal = mdp.is_terminal(x);
  return Result<Rollout>(std::move(path));
}

}  // namespace ctrl
