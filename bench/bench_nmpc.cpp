// Nonlinear MPC on the cart-pole of examples/cartpole_nmpc.cpp, whose problem this program
// shares (examples/cartpole_nmpc_problem.hpp): the RK4 model at dt = 0.05 s, |u| ≤ 50, the
// track |x| ≤ x_max (x_max = 90 % of the unconstrained plan's largest |x|, 0.96 m), the plant
// with the pole 20 % heavier and cart friction, and the 20 N push at 11 s; the NMPC (N = 50)
// tracks the offline plan (N = 199) in absolute stages. The plans are computed once, before the
// first benchmark, as the example computes them (multi-started from energy-pumping guesses).
//
// - nmpc_cartpole/real_time_iteration and nmpc_cartpole/converged: each benchmark iteration is
//   the example's whole 16 s closed loop (320 steps, a new controller warm-started from the
//   plan). Counters over every step of every run: median_step_us (steps after the first; in the
//   real-time iteration the first step is a converged one), p99_step_us (their 99th
//   percentile), first_step_us (median over the
//   runs), worst_step_us and worst_step_pct_dt (a run's worst step, the first included, median
//   over the runs), worst_later_step_us and worst_later_pct_dt (likewise with the first step
//   left out), max_later_step_us (the worst later step of all runs, which on the shared machine
//   is a preempted step more than the controller's cost), outer_per_step and
//   inner_per_step (accepted inner iLQR steps), fallbacks, and the closed loop's final |θ − π|
//   and max |x|. After each run, with the benchmark's timer paused, the offline solver times one
//   iteration on the same N = 50 problem (offline_iteration_us, as below); ratio_to_offline is
//   median_step_us / offline_iteration_us, both from the same runs.
// - nmpc_offline_iteration/constrained and nmpc_offline_iteration/unconstrained: one iteration
//   of the offline solver on the controller's N = 50 problem: a cold solve (multipliers zero,
//   the plan's inputs as the guess, the solver's default options with 1000 inner iterations) of
//   the windows at stages 0, 20, …, 300 from the states the real-time-iteration closed loop
//   reached there, by ConstrainedIlqr with the track (the controller's own solver type) and by
//   Ilqr without it; us_per_iteration is the time over the accepted inner steps (the
//   constrained solve's outer iterations with 0 inner steps count as time, not as steps).
// - cartpole_swing_up/track and cartpole_swing_up/unconstrained: the constrained solve's time to
//   converge against the unconstrained iLQR of the same problem: the offline plan (N = 199, from
//   hanging, each from the cheapest pumping guess of its own multi-start) by ConstrainedIlqr
//   with the track and by Ilqr without it. Counters: outer and inner iterations,
//   us_per_iteration, cost, violation, max |x|.
// - nmpc_unicycle/real_time_iteration (bench/nmpc/unicycle.cpp): the controller of
//   examples/unicycle_obstacles.cpp (problem shared through
//   examples/unicycle_obstacles_problem.hpp) on its closed loop for seed 42 (500 steps of dt = 0.05
//   s, N = 40), each benchmark iteration a new controller; the counters of nmpc_cartpole,
//   ratio_to_offline against one iteration of the cold first plan with the discs.
// - unicycle_plan/obstacles and unicycle_plan/unconstrained (same file): that first plan
//   (N = 40 from the start, inputs and multipliers zero) by the controller's ConstrainedIlqr with
//   the discs and by Ilqr without them: time to converge, inner iterations, us_per_iteration.
// docs/nmpc.md (Benchmarks) quotes the runs of the program it names.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/simulate.hpp>
#include <vector>

#include "../examples/cartpole_nmpc_problem.hpp"
#include "nmpc/statistics.hpp"

namespace {

using namespace cartpole_nmpc;
using Clock = std::chrono::steady_clock;
using Unconstrained = ctrl::Ilqr<double, 4, 1>;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double max_abs_x(const States& states) {
  double top = 0;
  for (const X& s : states)
    top = std::max(top, std::abs(s(0)));
  return top;
}

using nmpc_bench::median;
using nmpc_bench::quantile;

// The example's plans and the states of its real-time-iteration closed loop, computed once.
struct Problem {
  Rk4Map f;
  ReferenceCost goal_cost;  // toward the goal: the offline plans
  ReferenceCost tracking;   // the plan with the track as the reference: the NMPC
  double x_max = 0;
  PumpingStart free_start, track_start;
  States loop_states;  // the real-time-iteration closed loop, one state per sample
  bool ok = false;
};

std::size_t samples() {
  return static_cast<std::size_t>(std::llround(t_final / dt));
}

// One closed loop of the example in `mode`; the controller's log has one entry per step.
ctrl::Trajectory<double, 4, 1> closed_loop(const Problem& p, Mpc& mpc) {
  const Track track{p.x_max};
  mpc.set_input_bounds(U(-u_limit), U(u_limit));
  mpc.set_guess(Mpc::Inputs(p.tracking.u_ref.begin(), p.tracking.u_ref.begin() + N_mpc));
  auto traj = ctrl::simulate(Plant{}, mpc.policy(p.f, p.tracking, track), X::Zero(), t_final, dt,
                             10, Push{});
  return traj.ok() ? std::move(traj.value()) : ctrl::Trajectory<double, 4, 1>{};
}

const Problem& problem() {
  static const Problem p = [] {
    Problem q;
    Solver solver(static_cast<ctrl::Index>(N_plan), plan_options());
    solver.set_input_bounds(U(-u_limit), U(u_limit));
    const ctrl::StageOffsetCost<ReferenceCost> c(q.goal_cost, 0);
    q.free_start = best_pumping_start(solver, q.f, q.goal_cost, Track{1e3});
    if (!std::isfinite(q.free_start.cost)) return q;
    solver.multipliers().set_zero();
    if (!solver
             .solve(q.f, c, ctrl::StageOffsetConstraints<Track>(Track{1e3}, 0), X::Zero(),
                    pumping_guess(q.free_start.omega, q.free_start.duration))
             .ok())
      return q;
    q.x_max = track_limit(max_abs_x(solver.states()));
    const Track track{q.x_max};
    q.track_start = best_pumping_start(solver, q.f, q.goal_cost, track);
    if (!std::isfinite(q.track_start.cost)) return q;
    solver.multipliers().set_zero();
    if (!solver
             .solve(q.f, c, ctrl::StageOffsetConstraints<Track>(track, 0), X::Zero(),
                    pumping_guess(q.track_start.omega, q.track_start.duration))
             .ok())
      return q;
    q.tracking.x_ref = solver.states();
    q.tracking.u_ref = solver.inputs();
    Mpc mpc(N_mpc, dt, nmpc_options(ctrl::NonlinearMpcMode::RealTimeIteration, samples()));
    q.loop_states = closed_loop(q, mpc).x;
    q.ok = q.loop_states.size() == samples() + 1;
    return q;
  }();
  return p;
}

// The N = 50 window at stage k: the plan's inputs from k on, held at the last, as the guess.
Inputs window_guess(const Problem& p, std::size_t k) {
  Inputs guess(N_mpc, U::Zero());
  for (std::size_t i = 0; i < guess.size(); ++i)
    guess[i] = p.tracking.ur(static_cast<ctrl::Index>(k + i));
  return guess;
}

constexpr std::size_t window_stride = 20;  // windows at stages 0, 20, …, 300

struct IterationTime {
  double seconds = 0;
  ctrl::Index iterations = 0;  // accepted inner steps
  double per_iteration() const {
    return seconds / static_cast<double>(std::max<ctrl::Index>(iterations, 1));
  }
};

// Cold solves of the windows by the controller's solver type, with the track.
IterationTime constrained_windows(const Problem& p, Solver& solver) {
  const Track track{p.x_max};
  IterationTime r;
  for (std::size_t k = 0; k < samples(); k += window_stride) {
    const Inputs guess = window_guess(p, k);
    const ctrl::StageOffsetCost<ReferenceCost> c(p.tracking, static_cast<ctrl::Index>(k));
    const ctrl::StageOffsetConstraints<Track> g(track, static_cast<ctrl::Index>(k));
    solver.multipliers().set_zero();
    const auto start = Clock::now();
    const auto s = solver.solve(p.f, c, g, p.loop_states[k], guess);
    r.seconds += seconds_since(start);
    r.iterations += s->iterations;
  }
  return r;
}

// The same windows by Ilqr, without the track.
IterationTime unconstrained_windows(const Problem& p, Unconstrained& solver) {
  IterationTime r;
  for (std::size_t k = 0; k < samples(); k += window_stride) {
    const Inputs guess = window_guess(p, k);
    const ctrl::StageOffsetCost<ReferenceCost> c(p.tracking, static_cast<ctrl::Index>(k));
    const auto start = Clock::now();
    const auto s = solver.solve(p.f, c, p.loop_states[k], guess);
    r.seconds += seconds_since(start);
    r.iterations += s->iterations;
  }
  return r;
}

void nmpc_cartpole(benchmark::State& state, ctrl::NonlinearMpcMode mode) {
  const Problem& p = problem();
  if (!p.ok) {
    state.SkipWithError("no plan");
    return;
  }
  const auto options = nmpc_options(mode, samples());
  Solver offline(N_mpc, plan_options());
  offline.set_input_bounds(U(-u_limit), U(u_limit));
  std::vector<double> later, first, worst, worst_later, offline_iteration;
  double angle = 0, top = 0;
  ctrl::Index outer = 0, inner = 0, steps = 0, fallbacks = 0;
  for (auto _ : state) {
    Mpc mpc(N_mpc, dt, options);
    const auto traj = closed_loop(p, mpc);
    state.PauseTiming();
    double run_worst = 0, run_worst_later = 0;
    for (const auto& s : mpc.log()) {
      (s.step == 0 ? first : later).push_back(s.time);
      run_worst = std::max(run_worst, s.time);
      if (s.step > 0) run_worst_later = std::max(run_worst_later, s.time);
      outer += s.outer_iterations;
      inner += s.iterations;
      fallbacks += s.fallback ? 1 : 0;
      ++steps;
    }
    worst.push_back(run_worst);
    worst_later.push_back(run_worst_later);
    angle = traj.x.empty() ? NAN : std::abs(std::remainder(traj.x.back()(1) - M_PI, 2 * M_PI));
    top = max_abs_x(traj.x);
    offline_iteration.push_back(constrained_windows(p, offline).per_iteration());
    state.ResumeTiming();
  }
  const double per_step = 1.0 / static_cast<double>(std::max<ctrl::Index>(steps, 1));
  const double median_later = median(later);
  const double offline_median = median(offline_iteration);
  state.counters["median_step_us"] = 1e6 * median_later;
  state.counters["p99_step_us"] = 1e6 * quantile(later, 0.99);
  state.counters["first_step_us"] = 1e6 * median(first);
  state.counters["worst_step_us"] = 1e6 * median(worst);
  state.counters["worst_step_pct_dt"] = 100 * median(worst) / dt;
  state.counters["worst_later_step_us"] = 1e6 * median(worst_later);
  state.counters["worst_later_pct_dt"] = 100 * median(worst_later) / dt;
  state.counters["max_later_step_us"] =
      1e6 * (worst_later.empty() ? NAN : *std::max_element(worst_later.begin(), worst_later.end()));
  state.counters["outer_per_step"] = static_cast<double>(outer) * per_step;
  state.counters["inner_per_step"] = static_cast<double>(inner) * per_step;
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
  state.counters["final_angle_error"] = angle;
  state.counters["max_abs_x"] = top;
  state.counters["offline_iteration_us"] = 1e6 * offline_median;
  state.counters["ratio_to_offline"] = median_later / offline_median;
}

void BM_nmpc_cartpole_real_time_iteration(benchmark::State& state) {
  nmpc_cartpole(state, ctrl::NonlinearMpcMode::RealTimeIteration);
}
void BM_nmpc_cartpole_converged(benchmark::State& state) {
  nmpc_cartpole(state, ctrl::NonlinearMpcMode::Converged);
}

void report_iterations(benchmark::State& state, const IterationTime& r) {
  state.counters["iterations"] = static_cast<double>(r.iterations);
  state.counters["us_per_iteration"] = 1e6 * r.per_iteration();
}

void BM_nmpc_offline_iteration_constrained(benchmark::State& state) {
  const Problem& p = problem();
  if (!p.ok) {
    state.SkipWithError("no plan");
    return;
  }
  Solver solver(N_mpc, plan_options());
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  IterationTime r;
  for (auto _ : state) {
    r = constrained_windows(p, solver);
    benchmark::DoNotOptimize(r.seconds);
  }
  report_iterations(state, r);
}

void BM_nmpc_offline_iteration_unconstrained(benchmark::State& state) {
  const Problem& p = problem();
  if (!p.ok) {
    state.SkipWithError("no plan");
    return;
  }
  Unconstrained solver(N_mpc, plan_options().inner);
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  IterationTime r;
  for (auto _ : state) {
    r = unconstrained_windows(p, solver);
    benchmark::DoNotOptimize(r.seconds);
  }
  report_iterations(state, r);
}

void report_swing_up(benchmark::State& state, ctrl::Index outer, ctrl::Index inner, double cost,
                     double violation, const States& states, double seconds) {
  state.counters["outer_iterations"] = static_cast<double>(outer);
  state.counters["inner_iterations"] = static_cast<double>(inner);
  state.counters["us_per_iteration"] =
      1e6 * seconds / static_cast<double>(std::max<ctrl::Index>(inner, 1));
  state.counters["cost"] = cost;
  state.counters["violation"] = violation;
  state.counters["max_abs_x"] = max_abs_x(states);
}

void BM_cartpole_swing_up_track(benchmark::State& state) {
  const Problem& p = problem();
  if (!p.ok) {
    state.SkipWithError("no plan");
    return;
  }
  Solver solver(static_cast<ctrl::Index>(N_plan), plan_options());
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  const ctrl::StageOffsetCost<ReferenceCost> c(p.goal_cost, 0);
  const Track track{p.x_max};  // the adapter holds a reference
  const ctrl::StageOffsetConstraints<Track> g(track, 0);
  const Inputs guess = pumping_guess(p.track_start.omega, p.track_start.duration);
  bool ok = true;
  double seconds = 0;
  for (auto _ : state) {
    solver.multipliers().set_zero();
    const auto start = Clock::now();
    ok = solver.solve(p.f, c, g, X::Zero(), guess).ok() && ok;
    seconds = seconds_since(start);
  }
  if (!ok) state.SkipWithError("the constrained swing-up did not converge");
  const auto& s = solver.summary();
  report_swing_up(state, s.outer_iterations, s.iterations, s.cost, s.violation, solver.states(),
                  seconds);
}

void BM_cartpole_swing_up_unconstrained(benchmark::State& state) {
  const Problem& p = problem();
  if (!p.ok) {
    state.SkipWithError("no plan");
    return;
  }
  Unconstrained solver(static_cast<ctrl::Index>(N_plan), plan_options().inner);
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  const ctrl::StageOffsetCost<ReferenceCost> c(p.goal_cost, 0);
  const Inputs guess = pumping_guess(p.free_start.omega, p.free_start.duration);
  bool ok = true;
  double seconds = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    ok = solver.solve(p.f, c, X::Zero(), guess).ok() && ok;
    seconds = seconds_since(start);
  }
  if (!ok) state.SkipWithError("the unconstrained swing-up did not converge");
  const auto& s = solver.summary();
  report_swing_up(state, 1, s.iterations, s.cost, 0, solver.states(), seconds);
}

}  // namespace

BENCHMARK(BM_nmpc_cartpole_real_time_iteration)
    ->Name("nmpc_cartpole/real_time_iteration")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nmpc_cartpole_converged)
    ->Name("nmpc_cartpole/converged")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nmpc_offline_iteration_constrained)
    ->Name("nmpc_offline_iteration/constrained")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nmpc_offline_iteration_unconstrained)
    ->Name("nmpc_offline_iteration/unconstrained")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cartpole_swing_up_track)
    ->Name("cartpole_swing_up/track")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cartpole_swing_up_unconstrained)
    ->Name("cartpole_swing_up/unconstrained")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
