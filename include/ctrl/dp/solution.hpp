#pragma once
/// \file
/// Options and result of the infinite-horizon solvers (value iteration, policy iteration).

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/dp/policy.hpp"

namespace ctrl {

/// Stopping rule of value and policy iteration.
template <typename Scalar = double>
struct DpOptions {
  /// Value iteration stops when max_x |V_{k+1}(x) − V_k(x)| ≤ tolerance (must be > 0). Since
  /// T is a γ-contraction in the max norm, the Bellman residual of the returned values is then
  /// at most γ · tolerance. Policy iteration uses it as the margin by which an action must beat
  /// the current one to replace it. The default is 1e-10, raised to 100 ε for a scalar whose
  /// ε makes 1e-10 unreachable (1.2e-5 for float).
  Scalar tolerance = std::max(Scalar(1e-10), Scalar(100) * std::numeric_limits<Scalar>::epsilon());
  /// At most this many backups (value iteration) or evaluations (policy iteration); ≥ 1.
  Index max_iterations = 100000;
};

/// Value function, greedy stationary policy and iteration count of an infinite-horizon solve.
template <typename Scalar = double>
struct DpSolution {
  /// V(x) for every state: the optimal expected discounted cost-to-go.
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> value;
  /// The greedy policy of `value`, u = policy(t, x).
  StationaryPolicy policy;
  /// Bellman backups (value iteration) or policy evaluations (policy iteration) performed.
  Index iterations = 0;
};

}  // namespace ctrl
