#pragma once
// Definition of are_bench::bench_ctrl, included only by the instantiation units in bench/are/.

#include "are/problem.hpp"
#include "ctrl/lqr/are.hpp"

namespace are_bench {

template <int N, int M>
void bench_ctrl(benchmark::State& state, const Problem& p, bool checks) {
  using SqN = Eigen::Matrix<double, N, N>;
  using SqM = Eigen::Matrix<double, M, M>;
  const SqN A = p.A, Q = p.Q;
  const Eigen::Matrix<double, N, M> B = p.B;
  const SqM R = p.R;
  ctrl::AreOptions<double> options;
  options.check_preconditions = checks;
  const auto solve = [&] {
    return p.discrete ? ctrl::dare(A, B, Q, R, options) : ctrl::care(A, B, Q, R, options);
  };
  const auto first = solve();
  if (!first.ok()) {
    state.SkipWithError(first.message());
    return;
  }
  for (auto _ : state) {
    auto r = solve();
    benchmark::DoNotOptimize(r);
  }
  state.counters["residual"] = relative_residual(p, first.value());
}

}  // namespace are_bench
