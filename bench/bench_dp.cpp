// Value iteration against policy iteration on square windy gridworlds (stochastic wind with
// probability 0.3 over the middle third of the columns, γ = 0.95), and the cost of one sweep.

#include <benchmark/benchmark.h>

#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/gridworld.hpp"
#include "ctrl/dp/policy_iteration.hpp"
#include "ctrl/dp/value_iteration.hpp"

namespace {

ctrl::FiniteMdp<double> windy_square(ctrl::Index n) {
  ctrl::Gridworld grid(n, n);
  for (ctrl::Index y = 0; y < n - 2; ++y)
    grid.set_obstacle({n / 2, y});
  for (ctrl::Index x = n / 3; x < 2 * n / 3; ++x)
    for (ctrl::Index y = 0; y < n; ++y)
      grid.set_wind({x, y}, 0, -1, 0.3);
  grid.set_goal({n - 1, 0});
  return grid.to_mdp(true, 0.95).value();
}

void bm_bellman_sweep(benchmark::State& state) {
  const auto mdp = windy_square(state.range(0));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(mdp.num_states());
  Eigen::VectorXd out(mdp.num_states());
  ctrl::IndexVector greedy(mdp.num_states());
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctrl::bellman_backup(mdp, v, out, greedy));
    v.swap(out);
  }
  state.counters["states"] = static_cast<double>(mdp.num_states());
}

void bm_value_iteration(benchmark::State& state) {
  const auto mdp = windy_square(state.range(0));
  ctrl::DpOptions<double> options;
  options.tolerance = 1e-9;
  ctrl::Index iterations = 0;
  for (auto _ : state) {
    auto r = ctrl::value_iteration(mdp, options);
    iterations = r->iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["states"] = static_cast<double>(mdp.num_states());
  state.counters["iterations"] = static_cast<double>(iterations);
}

void bm_policy_iteration(benchmark::State& state) {
  const auto mdp = windy_square(state.range(0));
  ctrl::DpOptions<double> options;
  options.tolerance = 1e-9;
  ctrl::Index iterations = 0;
  for (auto _ : state) {
    auto r = ctrl::policy_iteration(mdp, options);
    iterations = r->iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["states"] = static_cast<double>(mdp.num_states());
  state.counters["iterations"] = static_cast<double>(iterations);
}

}  // namespace

BENCHMARK(bm_bellman_sweep)->Arg(10)->Arg(20)->Arg(40)->Arg(80);
BENCHMARK(bm_value_iteration)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(bm_policy_iteration)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
