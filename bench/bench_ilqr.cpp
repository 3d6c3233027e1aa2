// Cart-pole swing-up of exercise 3 (Euler dt = 0.1, N = 99, Q = diag(10, 10, 2, 2), R = 0.01,
// QN = 100 I, from rest hanging down, guess u = 0): time to converge for iLQR and DDP, with the
// Jacobians by AutoDiff and, as the numpy peer has them, in closed form; and the time per
// iteration against the flop count of one backward pass. The peer is
// bench/ilqr_numpy_peer.py (plain numpy, the same textbook algorithm), run separately with
// /usr/bin/python3; docs/ilqr.md reports both from one session.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/linearize.hpp>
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

// The Euler-discretized cart-pole with its Jacobians in closed form (the derivatives of the
// model in models/cartpole.hpp), which Ilqr uses instead of AutoDiff.
struct EulerCartPole {
  ctrl::DiscreteModel<ctrl::models::CartPole> f =
      ctrl::discretize(ctrl::models::CartPole{}, 0.1, ctrl::Integrator::Euler);

  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& s, const ctrl::Vector<T, 1>& u) const {
    return f(s, u);
  }

  void jacobians(const X& s, const ctrl::Vector<double, 1>& u, ctrl::Matrix<double, 4, 4>& A,
                 ctrl::Matrix<double, 4, 1>& B) const {
    const auto& p = f.model.params;
    const double dt = f.dt;
    const double st = std::sin(s(1)), ct = std::cos(s(1)), w = s(3);
    const double den = p.mc + p.mp * st * st;
    const double dden = 2 * p.mp * st * ct;
    const double n1 = p.mp * st * (p.l * w * w + p.g * ct) + u(0);
    const double dn1 = p.mp * ct * (p.l * w * w + p.g * ct) - p.mp * p.g * st * st;
    const double n2 = (p.mc + p.mp) * p.g * st + p.mp * p.l * w * w * st * ct + u(0) * ct;
    const double dn2 =
        (p.mc + p.mp) * p.g * ct + p.mp * p.l * w * w * (ct * ct - st * st) - u(0) * st;
    A.setIdentity();
    A(0, 2) = dt;
    A(1, 3) = dt;
    A(2, 1) = dt * (dn1 * den - n1 * dden) / (den * den);
    A(2, 3) = dt * 2 * p.mp * st * p.l * w / den;
    A(3, 1) = -dt * (dn2 * den - n2 * dden) / (p.l * den * den);
    A(3, 3) += -dt * 2 * p.mp * w * st * ct / den;
    B(0) = 0;
    B(1) = 0;
    B(2) = dt / den;
    B(3) = -dt * ct / (p.l * den);
  }
};

// Largest difference between the closed-form and the AutoDiff Jacobians at a few states.
double jacobian_mismatch() {
  const EulerCartPole g;
  double worst = 0;
  for (int i = 0; i < 8; ++i) {
    const X s(0.3 * i - 1, 0.8 * i, 0.5 - 0.2 * i, 1.5 - 0.4 * i);
    const ctrl::Vector<double, 1> u(10.0 * i - 35);
    ctrl::Matrix<double, 4, 4> A;
    ctrl::Matrix<double, 4, 1> B;
    g.jacobians(s, u, A, B);
    const auto ad = ctrl::linearize(g.f, s, u);
    worst = std::max({worst, (A - ad.A).cwiseAbs().maxCoeff(), (B - ad.B).cwiseAbs().maxCoeff()});
  }
  return worst;
}

template <class Map>
void swing_up(benchmark::State& state, const Map& f, bool second_order) {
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
  state.counters["accepted"] = static_cast<double>(solver.summary().iterations);
  state.counters["cost"] = J;
  state.counters["s_per_iter"] = benchmark::Counter(
      iterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["backward_flops"] = stage_flops() * N;
  char label[64];
  std::snprintf(label, sizeof label, "J=%.12g", J);
  state.SetLabel(label);
}

const auto autodiff_map = ctrl::discretize(ctrl::models::CartPole{}, 0.1, ctrl::Integrator::Euler);

void BM_ilqr_swing_up(benchmark::State& state) {
  swing_up(state, autodiff_map, false);
}
void BM_ilqr_swing_up_closed_form_jacobians(benchmark::State& state) {
  if (jacobian_mismatch() > 1e-12) {
    state.SkipWithError("closed-form Jacobians disagree with AutoDiff");
    return;
  }
  swing_up(state, EulerCartPole{}, false);
}
void BM_ddp_swing_up(benchmark::State& state) {
  swing_up(state, autodiff_map, true);
}

}  // namespace

BENCHMARK(BM_ilqr_swing_up)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ilqr_swing_up_closed_form_jacobians)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ddp_swing_up)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
