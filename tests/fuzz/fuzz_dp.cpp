// Backward induction, value iteration and policy iteration on fuzzed finite MDPs of up to 6
// states, 3 actions and 3 successor slots (probabilities, costs and discounts may be NaN, ±∞,
// huge or out of range). A success must hold finite values that satisfy the Bellman equation:
// exactly stage by stage for backward induction, to the stopping tolerance for the iterations.
#include <algorithm>
#include <cmath>

#include "ctrl/dp/backward_induction.hpp"
#include "ctrl/dp/mdp.hpp"
#include "ctrl/dp/policy_iteration.hpp"
#include "ctrl/dp/value_iteration.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

constexpr const char* kTarget = "fuzz_dp";
using Mdp = ctrl::FiniteMdp<double>;
using Values = Eigen::VectorXd;

/// max_x |V(x) − (T V)(x)| with (T V)(x) = min_u Q(x, u) (h(x) at terminal states), next to
/// the scale of the terms it compares.
std::pair<double, double> bellman_gap(const Mdp& mdp, const Values& next, const Values& V) {
  double gap = 0, scale = 1;
  for (Eigen::Index x = 0; x < mdp.num_states(); ++x) {
    double best = mdp.terminal_cost(x);
    if (!mdp.is_terminal(x)) {
      best = std::numeric_limits<double>::infinity();
      for (Eigen::Index u = 0; u < mdp.num_actions(); ++u)
        best = std::min(best, mdp.q_value(x, u, next));
    }
    gap = std::max(gap, std::abs(V(x) - best));
    scale = std::max({scale, std::abs(best), std::abs(V(x))});
    for (Eigen::Index u = 0; u < mdp.num_actions(); ++u)
      scale = std::max(scale, std::abs(mdp.cost(x, u)));
  }
  return {gap, scale};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  const Eigen::Index S = in.integer(1, 6), A = in.integer(1, 3), K = in.integer(1, 3);
  Mdp mdp(S, A, K);
  for (Eigen::Index x = 0; x < S; ++x) {
    for (Eigen::Index u = 0; u < A; ++u) {
      if (in.flag()) {
        (void)mdp.set_deterministic(x, u, in.integer(0, static_cast<int>(S)));
      } else {
        for (Eigen::Index k = 0; k < K; ++k) {
          const Eigen::Index next = in.integer(0, static_cast<int>(S));
          const double probability = in.scalar();
          (void)mdp.set_successor(x, u, k, next, probability);
        }
      }
      (void)mdp.set_cost(x, u, in.scalar());
    }
    (void)mdp.set_terminal_cost(x, in.scalar());
    (void)mdp.set_terminal(x, in.byte() < 32);
  }
  (void)mdp.set_discount(in.flag() ? 1.0 : in.scalar());
  const Eigen::Index horizon = in.integer(0, 20);

  const auto finite_horizon = ctrl::backward_induction(mdp, horizon);
  ctrl_fuzz::Stats::get().outcome("backward_induction", ctrl::to_string(finite_horizon.status()));
  if (finite_horizon.ok()) {
    const auto& V = finite_horizon.value().cost_to_go;
    if (!V.allFinite())
      ctrl_fuzz::wrong_success(kTarget, "backward induction: Ok with non-finite values");
    for (Eigen::Index t = 0; t < horizon; ++t) {
      const auto [gap, scale] = bellman_gap(mdp, V.col(t + 1), V.col(t));
      if (gap > 1e-12 * scale) ctrl_fuzz::wrong_success(kTarget, "backward induction: Bellman gap");
      ctrl_fuzz::Stats::get().measure("backward induction: Bellman gap / scale", gap / scale);
    }
  }

  ctrl::DpOptions<double> options;
  options.max_iterations = 2000;
  const auto vi = ctrl::value_iteration(mdp, options);
  ctrl_fuzz::Stats::get().outcome("value_iteration", ctrl::to_string(vi.status()));
  if (vi.ok()) {
    const Values& V = vi.value().value;
    if (!V.allFinite())
      ctrl_fuzz::wrong_success(kTarget, "value iteration: Ok with non-finite values");
    const auto [gap, scale] = bellman_gap(mdp, V, V);
    if (gap > options.tolerance + 1e-10 * scale)
      ctrl_fuzz::wrong_success(kTarget, "value iteration: Bellman residual above the tolerance");
  }
  const auto pi = ctrl::policy_iteration(mdp, options);
  ctrl_fuzz::Stats::get().outcome("policy_iteration", ctrl::to_string(pi.status()));
  if (pi.ok()) {
    const Values& V = pi.value().value;
    if (!V.allFinite())
      ctrl_fuzz::wrong_success(kTarget, "policy iteration: Ok with non-finite values");
    const auto [gap, scale] = bellman_gap(mdp, V, V);
    if (gap > 1e-6 * scale)
      ctrl_fuzz::wrong_success(kTarget,
                               "policy iteration: values do not satisfy the Bellman equation");
    ctrl_fuzz::Stats::get().measure("policy iteration: Bellman gap / scale", gap / scale);
  }
  return 0;
}
