// bench_nmpc's unicycle benchmarks (see the file comment of bench/bench_nmpc.cpp): the
// controller of examples/unicycle_obstacles.cpp, whose problem this file shares
// (examples/unicycle_obstacles_problem.hpp), and its first plan with and without the obstacles.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctrl/ilqr/constrained_ilqr.hpp>
#include <ctrl/ilqr/ilqr.hpp>
#include <type_traits>
#include <vector>

#include "../examples/unicycle_obstacles_problem.hpp"
#include "nmpc/statistics.hpp"

namespace {

using namespace unicycle_obstacles;
using Clock = std::chrono::steady_clock;
using Solver = Mpc::Solver;
using Unconstrained = ctrl::Ilqr<double, 4, 2>;

// The first plan of the closed loop from `start` (N = 40, inputs zero, multipliers zero), by
// the controller's solver type with the discs or by Ilqr without them, with the solver's
// default options; returns the seconds and sets the accepted inner steps and the status.
template <class Plan>
double cold_plan(Plan& solver, ctrl::Index& steps, ctrl::Status& status) {
  const EulerUnicycle f;
  const GoalCost cost;
  const typename Plan::Inputs guess(N, U::Zero());
  const auto start_time = Clock::now();
  if constexpr (std::is_same_v<Plan, Solver>) {
    solver.multipliers().set_zero();
    const auto r = solver.solve(f, cost, Obstacles{}, start, guess);
    steps = r->iterations;
    status = r.status();
  } else {
    const auto r = solver.solve(f, cost, start, guess);
    steps = r->iterations;
    status = r.status();
  }
  return std::chrono::duration<double>(Clock::now() - start_time).count();
}

// nmpc_unicycle/real_time_iteration: the example's closed loop on seed 42 (500 steps), each
// benchmark iteration a new controller; counters as nmpc_cartpole's, ratio_to_offline against
// one iteration of the cold first plan with the discs.
void BM_nmpc_unicycle_real_time_iteration(benchmark::State& state) {
  const std::vector<U> noise = draw_noise(shown_seed);
  Solver offline(N);
  offline.set_input_bounds(U(-1, -1), U(1, 1));
  std::vector<double> later, first, worst_later, offline_iteration;
  ctrl::Index outer = 0, inner = 0, steps = 0, fallbacks = 0;
  for (auto _ : state) {
    Mpc mpc(N, dt, nmpc_options());
    const auto traj = nmpc_closed_loop(mpc, noise);
    state.PauseTiming();
    if (!traj.ok()) {
      state.SkipWithError(traj.message());
      return;
    }
    double run_worst_later = 0;
    for (const auto& s : mpc.log()) {
      (s.step == 0 ? first : later).push_back(s.time);
      if (s.step > 0) run_worst_later = std::max(run_worst_later, s.time);
      outer += s.outer_iterations;
      inner += s.iterations;
      fallbacks += s.fallback ? 1 : 0;
      ++steps;
    }
    worst_later.push_back(run_worst_later);
    ctrl::Index plan_steps = 0;
    ctrl::Status status = ctrl::Status::Ok;
    const double seconds = cold_plan(offline, plan_steps, status);
    if (status != ctrl::Status::Ok) {
      state.SkipWithError(ctrl::to_string(status));
      return;
    }
    offline_iteration.push_back(seconds /
                                static_cast<double>(std::max<ctrl::Index>(plan_steps, 1)));
    state.ResumeTiming();
  }
  const double per_step = 1.0 / static_cast<double>(std::max<ctrl::Index>(steps, 1));
  const double median_later = nmpc_bench::median(later);
  const double offline_median = nmpc_bench::median(offline_iteration);
  state.counters["median_step_us"] = 1e6 * median_later;
  state.counters["p99_step_us"] = 1e6 * nmpc_bench::quantile(later, 0.99);
  state.counters["first_step_us"] = 1e6 * nmpc_bench::median(first);
  state.counters["worst_later_step_us"] = 1e6 * nmpc_bench::median(worst_later);
  state.counters["worst_later_pct_dt"] = 100 * nmpc_bench::median(worst_later) / dt;
  state.counters["outer_per_step"] = static_cast<double>(outer) * per_step;
  state.counters["inner_per_step"] = static_cast<double>(inner) * per_step;
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
  state.counters["offline_iteration_us"] = 1e6 * offline_median;
  state.counters["ratio_to_offline"] = median_later / offline_median;
}

// unicycle_plan/obstacles and unicycle_plan/unconstrained: the constrained solve's time to
// converge against the unconstrained iLQR of the same problem (the first plan, N = 40).
template <class Plan>
void unicycle_plan(benchmark::State& state) {
  Plan solver(N);
  solver.set_input_bounds(U(-1, -1), U(1, 1));
  ctrl::Index steps = 0;
  double seconds = 0;
  ctrl::Index runs = 0;
  ctrl::Status status = ctrl::Status::Ok;
  for (auto _ : state) {
    seconds += cold_plan(solver, steps, status);
    ++runs;
  }
  if (status != ctrl::Status::Ok) state.SkipWithError(ctrl::to_string(status));
  state.counters["inner_iterations"] = static_cast<double>(steps);
  state.counters["us_per_iteration"] =
      1e6 * seconds / static_cast<double>(std::max<ctrl::Index>(runs * steps, 1));
}

void BM_unicycle_plan_obstacles(benchmark::State& state) {
  unicycle_plan<Solver>(state);
}
void BM_unicycle_plan_unconstrained(benchmark::State& state) {
  unicycle_plan<Unconstrained>(state);
}

}  // namespace

BENCHMARK(BM_nmpc_unicycle_real_time_iteration)
    ->Name("nmpc_unicycle/real_time_iteration")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_unicycle_plan_obstacles)
    ->Name("unicycle_plan/obstacles")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_unicycle_plan_unconstrained)
    ->Name("unicycle_plan/unconstrained")
    ->Unit(benchmark::kMillisecond);
