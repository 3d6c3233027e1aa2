#pragma once
/// \file
/// Policies of finite problems, callable as `u = policy(t, x)` (eq. 3.1) like every controller
/// of ctrl. For a finite problem the time t is the stage index (0, 1, 2, ...), the state x is
/// a state index and the returned u is an action index, all of type `ctrl::Index`. Evaluating
/// a policy never allocates.

#include <Eigen/Core>
#include <utility>

#include "ctrl/core/types.hpp"
#include "ctrl/dp/mdp.hpp"

namespace ctrl {

/// Stationary closed-loop policy u = π(x): one action per state, the same at every stage
/// (the greedy policy of value and policy iteration).
class StationaryPolicy {
 public:
  /// An empty policy (no states).
  StationaryPolicy() = default;
  /// A policy taking action 0 in each of `num_states` states.
  explicit StationaryPolicy(Index num_states) : actions_(IndexVector::Zero(num_states)) {}
  /// A policy from its table of actions, one per state.
  explicit StationaryPolicy(IndexVector actions) : actions_(std::move(actions)) {}

  /// The action in state x at any stage t. Precondition: 0 ≤ x < num_states().
  Index operator()(Index /*t*/, Index x) const { return actions_(x); }

  /// Number of states the policy covers.
  Index num_states() const noexcept { return actions_.size(); }
  /// The table of actions, one per state.
  const IndexVector& actions() const noexcept { return actions_; }
  /// The table of actions, one per state, for writing.
  IndexVector& actions() noexcept { return actions_; }

 private:
  IndexVector actions_;
};

/// Time-varying closed-loop policy u = π_t(x) over a horizon of H stages (the policy of
/// backward induction). Stage t ≥ H uses the last stage's table, t < 0 the first.
class TimeVaryingPolicy {
 public:
  /// An empty policy (no stages, no states).
  TimeVaryingPolicy() = default;
  /// A policy over `horizon` stages and `num_states` states, taking action 0 everywhere.
  TimeVaryingPolicy(Index horizon, Index num_states)
      : actions_(Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>::Zero(num_states, horizon)) {}

  /// The action in state x at stage t. Precondition: 0 ≤ x < num_states(), horizon() ≥ 1.
  Index operator()(Index t, Index x) const {
    const Index stage = t < 0 ? 0 : (t >= horizon() ? horizon() - 1 : t);
    return actions_(x, stage);
  }

  /// Number of stages H.
  Index horizon() const noexcept { return actions_.cols(); }
  /// Number of states.
  Index num_states() const noexcept { return actions_.rows(); }
  /// S × H table: column t holds the actions of stage t.
  const Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>& actions() const noexcept {
    return actions_;
  }
  /// S × H table of actions, for writing.
  Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>& actions() noexcept { return actions_; }

 private:
  Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic> actions_;
};

/// Open-loop action sequence u_t, ignoring the state: the plan of Figure 3.1 that replays the
/// actions of a nominal path. Stage t ≥ size() repeats the last action, t < 0 the first.
class OpenLoopSequence {
 public:
  /// An empty sequence.
  OpenLoopSequence() = default;
  /// The sequence u_0, u_1, … of `actions`.
  explicit OpenLoopSequence(IndexVector actions) : actions_(std::move(actions)) {}

  /// The planned action at stage t, whatever the state. Precondition: size() ≥ 1.
  Index operator()(Index t, Index /*x*/) const {
    const Index stage = t < 0 ? 0 : (t >= size() ? size() - 1 : t);
    return actions_(stage);
  }

  /// Number of planned actions.
  Index size() const noexcept { return actions_.size(); }
  /// The planned actions.
  const IndexVector& actions() const noexcept { return actions_; }

 private:
  IndexVector actions_;
};

}  // namespace ctrl
