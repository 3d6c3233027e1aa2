// Condensed double-integrator MPC: A = [[1, 0.1], [0, 1]], B = [0.005, 0.1]ᵀ, Q = I, R = 0.1,
// Qf = P from dare, |u| ≤ 1, |x_i| ≤ 5 ("easy") or additionally |velocity| ≤ 1 ("hard", state
// constraints become active), x0 = (4, 0), 50 closed-loop steps, N = 10, 20, 50. Each benchmark
// iteration runs the whole closed loop and times every step; the counters report the median
// step time (µs) and the mean QP iterations per step for cold, warm and shifted starts. The same
// QPs through cvxopt: bench/mpc_cvxopt_peer.py.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctrl/lqr/are.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <vector>

namespace {

template <int N>
typename ctrl::LinearMpc<double, 2, 1, N>::Problem problem(bool hard) {
  typename ctrl::LinearMpc<double, 2, 1, N>::Problem p;
  p.A << 1, 0.1, 0, 1;
  p.B << 0.005, 0.1;
  p.Q.setIdentity();
  p.R << 0.1;
  p.Qf = ctrl::dare(p.A, p.B, p.Q, p.R).value();
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -5, (hard ? -1 : -5);
  p.x_max << 5, (hard ? 1 : 5);
  return p;
}

template <int N>
void closed_loop(benchmark::State& state, bool hard, ctrl::MpcStart start) {
  using Mpc = ctrl::LinearMpc<double, 2, 1, N>;
  const typename Mpc::Problem p = problem<N>(hard);
  Mpc mpc;
  if (!mpc.setup(p).ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  mpc.set_start(start);
  std::vector<double> step_seconds;
  step_seconds.reserve(50 * 1000);
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    // A fresh controller state for every closed loop: the first step starts cold.
    if (!mpc.setup(p).ok()) state.SkipWithError("setup failed");
    state.ResumeTiming();
    Eigen::Vector2d x(4.0, 0.0);
    for (int t = 0; t < 50; ++t) {
      const auto t0 = std::chrono::steady_clock::now();
      const ctrl::Outcome step = mpc.solve(x);
      const auto t1 = std::chrono::steady_clock::now();
      if (!step.ok()) state.SkipWithError("a step failed");
      const auto& plan = mpc.plan();
      step_seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
      iterations += plan.iterations;
      ++steps;
      x = p.A * x + p.B * plan.u0();
    }
    benchmark::DoNotOptimize(x);
  }
  std::nth_element(step_seconds.begin(), step_seconds.begin() + step_seconds.size() / 2,
                   step_seconds.end());
  state.counters["median_step_us"] = 1e6 * step_seconds[step_seconds.size() / 2];
  state.counters["qp_iterations_per_step"] =
      static_cast<double>(iterations) / static_cast<double>(steps);
}

template <int N>
void register_all() {
  const char* names[] = {"cold", "warm", "shifted"};
  const ctrl::MpcStart starts[] = {ctrl::MpcStart::Cold, ctrl::MpcStart::Warm,
                                   ctrl::MpcStart::Shifted};
  for (const bool hard : {false, true})
    for (int s = 0; s < 3; ++s) {
      const std::string name = std::string("mpc/") + (hard ? "hard" : "easy") + "/N" +
                               std::to_string(N) + "/" + names[s];
      const ctrl::MpcStart start = starts[s];
      benchmark::RegisterBenchmark(name.c_str(), [hard, start](benchmark::State& st) {
        closed_loop<N>(st, hard, start);
      })->Unit(benchmark::kMicrosecond);
    }
}

}  // namespace

int main(int argc, char** argv) {
  register_all<10>();
  register_all<20>();
  register_all<50>();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
