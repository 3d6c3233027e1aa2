// Cart-pole swing-up of exercise 3 (Euler dt = 0.1, N = 99, Q = diag(10, 10, 2, 2), R = 0.01,
// QN = 100 I, from rest hanging down, guess u = 0): time to converge for iLQR and DDP, and the
// time per iteration against the flop count of one backward pass. The peer is
// bench/ilqr_numpy_peer.py (plain numpy, the same textbook algorithm), run separately with
// /usr/bin/python3; docs/ilqr.md reports both from one session.

// GCC 12 at -O3 -march=native reports false -W(maybe-)uninitialized warnings inside its own AVX-512
// intrinsics when Eigen vectorizes the 4x4 products; the warning is about compiler headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/cartpole.hpp>

namespace {

using X = ctrl::Vector<double, 4>;
constexpr int N = 99;
constexpr int nx = 4;
constexpr int nu = 1;

// Flops of one stage of the Riccati recursion as the engine evaluates it (multiply-adds count
// 2): AᵀP, AᵀPA, AᵀPB, BᵀP, BᵀPB, P c, Aᵀ(p + Pc), Bᵀ(p + Pc), the Cholesky solve of the gains,
// and the cost-to-go update Hxu K, Huu K, KᵀHuu K and the p terms.
constexpr double stage_flops() {
  const double n = nx, m = nu;
  const double hamiltonian = 2 * n * n * n + 2 * n * n * n + 2 * n * n * m + 2 * m * n * n +
                             2 * m * m * n + 2 * n * n + 2 * n * n + 2 * n * m;
  const double gains = m * m * m / 3 + 2 * m * m * (n + 1);
  const double update = 2 * n * n * m + 2 * m * m * n + 2 * n * n * m + 4 * 2 * n * m;
  return hamiltonian + gains + update;
}

void swing_up(benchmark::State& state, bool second_order) {
  const auto f = ctrl::discretize(ctrl::models::CartPole{}, 0.1, ctrl::Integrator::Euler);
  const X goal(0.0, M_PI, 0.0, 0.0);
  const ctrl::QuadraticCost<double, 4, 1> cost(X(10, 10, 2, 2).asDiagonal().toDenseMatrix(),
                                               ctrl::Matrix<double, 1, 1>::Constant(0.01),
                                               100 * ctrl::Matrix<double, 4, 4>::Identity(), goal);
  ctrl::IlqrOptions<double> options;
  options.second_order = second_order;
  options.max_iterations = 1000;
  ctrl::Ilqr<double, 4, 1> solver(N, options);
  const ctrl::Ilqr<double, 4, 1>::Inputs guess(N, ctrl::Vector<double, 1>::Zero());
  int iterations = 0;
  double J = 0;
  for (auto _ : state) {
    const auto r = solver.solve(f, cost, X::Zero(), guess);
    iterations = static_cast<int>(solver.log().size());
    J = r->cost;
    benchmark::DoNotOptimize(J);
  }
  state.counters["iterations"] = iterations;
  state.counters["accepted"] = solver.summary().iterations;
  state.counters["cost"] = J;
  state.counters["s_per_iter"] = benchmark::Counter(
      iterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["backward_flops"] = stage_flops() * N;
  char label[64];
  std::snprintf(label, sizeof label, "J=%.12g", J);
  state.SetLabel(label);
}

void BM_ilqr_swing_up(benchmark::State& state) {
  swing_up(state, false);
}
void BM_ddp_swing_up(benchmark::State& state) {
  swing_up(state, true);
}

}  // namespace

BENCHMARK(BM_ilqr_swing_up)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ddp_swing_up)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
