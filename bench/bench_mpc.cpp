// Condensed double-integrator MPC: A = [[1, 0.1], [0, 1]], B = [0.005, 0.1]ᵀ, Q = I, R = 0.1,
// Qf = P from dare, |u| ≤ 1, |x_i| ≤ 5 ("easy") or additionally |velocity| ≤ 1 ("hard", state
// constraints become active), x0 = (4, 0), 50 closed-loop steps, N = 10, 20, 50. Each benchmark
// iteration runs the whole closed loop and times every step; the counters report the median
// step time (µs) and the mean QP iterations per step for cold, warm and shifted starts. The same
// QPs through cvxopt: bench/mpc_cvxopt_peer.py.
//
// Larger problems, each on one controller type with a run-time horizon (so the sweep adds two
// LinearMpc instantiations to the program, not seven):
// - mpc_dynamic_horizon/…: the same double integrator on one LinearMpc<double, 2, 1, Dynamic>
//   at N = 10, 20, 50, 100, 200, 400, 800; at N = 10, 20, 50 it is the fixed-horizon rows'
//   problem, so the two show what a run-time horizon costs.
// - mpc_riccati/…, mpc_riccati_quadrotor/… and mpc_riccati_two_mass/…: the same problems on
//   RiccatiMpc (interior point on the Riccati recursion, O(N) per iteration), for the crossover
//   with the dense QP.
// - mpc_quadrotor/…: a 12-state, 4-input quadrotor about hover (the problem of
//   tests/data/make_mpc_large_reference.py: Crazyflie-class constants, inputs the motor thrusts
//   as fractions of hover thrust minus one, zero-order hold at dt = 0.02 s, Q = diag(10 × 3,
//   1 × 6, 0.1 × 3), R = 0.1 I, Qf = P of the DARE, |u_i| ≤ 0.5, |x_i| ≤ 5, x0 a 1.5 m position
//   offset with 0.3 rad roll and −0.2 rad pitch) on one LinearMpc<double, 12, 4, Dynamic>, at
//   N = 10, 20, 50, 100, 200, 50 closed-loop steps.
// - mpc_two_mass/…: two unit masses joined by a spring and a damper, a force on each (4 × 2,
//   ZOH at dt = 0.1, |u| ≤ 1, |x| ≤ 5), on one LinearMpc<double, 4, 2, Dynamic>, same horizons.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctrl/linalg/cholesky.hpp>
#include <ctrl/linalg/dense_map.hpp>
#include <ctrl/linalg/products.hpp>
#include <ctrl/lqr/are.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <ctrl/mpc/riccati_mpc.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using DynamicHorizonMpc = ctrl::LinearMpc<double, 2, 1, ctrl::Dynamic>;
using QuadrotorMpc = ctrl::LinearMpc<double, 12, 4, ctrl::Dynamic>;
using RiccatiHorizonMpc = ctrl::RiccatiMpc<double, 2, 1, ctrl::Dynamic>;
using RiccatiQuadrotorMpc = ctrl::RiccatiMpc<double, 12, 4, ctrl::Dynamic>;
using TwoMassMpc = ctrl::LinearMpc<double, 4, 2, ctrl::Dynamic>;
using RiccatiTwoMassMpc = ctrl::RiccatiMpc<double, 4, 2, ctrl::Dynamic>;

// The double integrator for a controller of type Mpc (a fixed N, or `Dynamic` with `horizon`).
template <class Mpc>
typename Mpc::Problem double_integrator(ctrl::Index horizon, bool hard) {
  typename Mpc::Problem p(2, 1, horizon);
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
typename ctrl::LinearMpc<double, 2, 1, N>::Problem problem(bool hard) {
  return double_integrator<ctrl::LinearMpc<double, 2, 1, N>>(N, hard);
}

// op(a)·b by ctrl's run-time sized product, which LinearMpc's condensing compiles anyway: the
// quadrotor's data below is set up with it rather than with Eigen products or
// ctrl::discretize_zoh and ctrl::dare at 12 × 4, each of which would add hundreds of MB to this
// file's compile for problem data.
Eigen::MatrixXd product(const Eigen::MatrixXd& a, bool transpose_a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd c(transpose_a ? a.cols() : a.rows(), b.cols());
  ctrl::view_product<double>(ctrl::strided_view(a), transpose_a, ctrl::strided_view(b), false,
                             ctrl::writable_strided_view(c));
  return c;
}

// The zero-order hold [[A, B], [0, I]] = exp([[Ac, Bc], [0, 0]] dt), summed as its power series
// until a term is below rounding (or ends: the quadrotor's M is nilpotent).
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> zero_order_hold(const Eigen::MatrixXd& Ac,
                                                            const Eigen::MatrixXd& Bc, double dt) {
  using Eigen::MatrixXd;
  const Eigen::Index nx = Ac.rows(), nu = Bc.cols();
  MatrixXd M = MatrixXd::Zero(nx + nu, nx + nu);
  M.topLeftCorner(nx, nx) = Ac * dt;
  M.topRightCorner(nx, nu) = Bc * dt;
  MatrixXd E = MatrixXd::Identity(nx + nu, nx + nu), term = E;
  for (int k = 1; k <= 60 && term.lpNorm<Eigen::Infinity>() > 1e-18; ++k) {
    term = product(term, false, M) / k;
    E += term;
  }
  return {E.topLeftCorner(nx, nx), E.topRightCorner(nx, nu)};
}

// P of eq. 3.22, the fixed point of the Riccati recursion (eq. 3.19) iterated from Q,
// symmetrized at every step: an open loop's unstable modes would otherwise grow its rounding's
// skew part.
Eigen::MatrixXd riccati_fixed_point(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  using Eigen::MatrixXd;
  MatrixXd P = Q;
  for (int i = 0; i < 10000; ++i) {
    const MatrixXd PA = product(P, false, A), BtPA = product(B, true, PA);
    MatrixXd S = R + product(B, true, product(P, false, B)), gain = BtPA;
    if (!ctrl::cholesky_in_place(S)) break;  // not reached: R + BᵀPB ≻ 0
    ctrl::cholesky_solve_in_place(S, gain);  // (R + BᵀPB)⁻¹BᵀPA
    MatrixXd next = Q + product(A, true, PA) - product(BtPA, true, gain);
    next = (0.5 * (next + next.transpose())).eval();
    const bool done = (next - P).norm() <= 1e-14 * next.norm();
    P = next;
    if (done) break;
  }
  return P;
}

// The quadrotor about hover with a horizon of `horizon` stages (see the file comment; the
// motor layout and signs are those of make_mpc_large_reference.py, whose A, B and Qf these
// match to rounding).
QuadrotorMpc::Problem quadrotor(ctrl::Index horizon) {
  using Eigen::MatrixXd;
  const double mass = 0.027, arm = 0.046, g = 9.81, yaw_coefficient = 0.006, dt = 0.02;
  const double inertia[3] = {1.66e-5, 1.66e-5, 2.93e-5};
  const double f_hover = mass * g / 4, a = arm / std::sqrt(2.0);
  const double s_x[4] = {1, -1, -1, 1}, s_y[4] = {-1, -1, 1, 1}, s_z[4] = {-1, 1, -1, 1};
  MatrixXd Ac = MatrixXd::Zero(12, 12), Bc = MatrixXd::Zero(12, 4);
  for (int i = 0; i < 3; ++i) {
    Ac(i, 6 + i) = 1;      // position' = velocity
    Ac(3 + i, 9 + i) = 1;  // angles' = body rates
  }
  Ac(6, 4) = g;   // vx' = g pitch
  Ac(7, 3) = -g;  // vy' = −g roll
  for (int j = 0; j < 4; ++j) {
    Bc(8, j) = f_hover / mass;                     // vz' = (f_hover / m) Σ u_j
    Bc(9, j) = f_hover * a * s_y[j] / inertia[0];  // body torques / inertia
    Bc(10, j) = -f_hover * a * s_x[j] / inertia[1];
    Bc(11, j) = f_hover * yaw_coefficient * s_z[j] / inertia[2];
  }
  const auto [A, B] = zero_order_hold(Ac, Bc, dt);
  QuadrotorMpc::Problem p(12, 4, horizon);
  p.A = A;
  p.B = B;
  p.Q.setZero();
  p.Q.diagonal() << 10, 10, 10, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1;
  p.R = 0.1 * Eigen::Matrix4d::Identity();
  p.Qf = riccati_fixed_point(A, B, p.Q, p.R);
  p.u_min.setConstant(-0.5);
  p.u_max.setConstant(0.5);
  p.x_min.setConstant(-5);
  p.x_max.setConstant(5);
  return p;
}

// Two unit masses joined by a spring (k = 1) and a damper (0.1), a force on each: states the
// positions and velocities, ZOH at dt = 0.1, Q = I, R = 0.1 I, Qf = P of the DARE, |u| ≤ 1,
// |x| ≤ 5, from positions (2, −2) at rest.
TwoMassMpc::Problem two_mass(ctrl::Index horizon) {
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(4, 4), Bc = Eigen::MatrixXd::Zero(4, 2);
  Ac(0, 2) = Ac(1, 3) = 1;
  Ac(2, 0) = Ac(3, 1) = -1, Ac(2, 1) = Ac(3, 0) = 1;
  Ac(2, 2) = Ac(3, 3) = -0.1, Ac(2, 3) = Ac(3, 2) = 0.1;
  Bc(2, 0) = Bc(3, 1) = 1;
  const auto [A, B] = zero_order_hold(Ac, Bc, 0.1);
  TwoMassMpc::Problem p(4, 2, horizon);
  p.A = A;
  p.B = B;
  p.R = 0.1 * Eigen::Matrix2d::Identity();
  p.Qf = riccati_fixed_point(A, B, p.Q, p.R);
  p.u_min.setConstant(-1);
  p.u_max.setConstant(1);
  p.x_min.setConstant(-5);
  p.x_max.setConstant(5);
  return p;
}

TwoMassMpc::StateVector two_mass_start() {
  return TwoMassMpc::StateVector(2, -2, 0, 0);
}

QuadrotorMpc::StateVector quadrotor_start() {
  QuadrotorMpc::StateVector x = QuadrotorMpc::StateVector::Zero();
  x.head<6>() << 1, -1, 0.5, 0.3, -0.2, 0;
  return x;
}

template <class Mpc>
void closed_loop(benchmark::State& state, const typename Mpc::Problem& p,
                 const typename Mpc::StateVector& x0, ctrl::MpcStart start) {
  Mpc mpc;
  if (!mpc.setup(p).ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  if constexpr (!std::is_same_v<Mpc, RiccatiHorizonMpc> &&
                !std::is_same_v<Mpc, RiccatiQuadrotorMpc> &&
                !std::is_same_v<Mpc, RiccatiTwoMassMpc>)
    mpc.set_start(start);
  std::vector<double> step_seconds;
  step_seconds.reserve(50 * 1000);
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    // A fresh controller state for every closed loop: the first step starts cold.
    if (!mpc.setup(p).ok()) state.SkipWithError("setup failed");
    state.ResumeTiming();
    typename Mpc::StateVector x = x0;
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
        closed_loop<ctrl::LinearMpc<double, 2, 1, N>>(st, problem<N>(hard),
                                                      Eigen::Vector2d(4.0, 0.0), start);
      })->Unit(benchmark::kMicrosecond);
    }
}

void register_large() {
  const char* names[] = {"cold", "warm", "shifted"};
  const ctrl::MpcStart starts[] = {ctrl::MpcStart::Cold, ctrl::MpcStart::Warm,
                                   ctrl::MpcStart::Shifted};
  for (const bool hard : {false, true})
    for (const int n : {10, 20, 50, 100, 200, 400, 800}) {
      for (int s = 0; s < 3; ++s) {
        const std::string name = std::string("mpc_dynamic_horizon/") + (hard ? "hard" : "easy") +
                                 "/N" + std::to_string(n) + "/" + names[s];
        const ctrl::MpcStart start = starts[s];
        benchmark::RegisterBenchmark(name.c_str(), [hard, n, start](benchmark::State& st) {
          closed_loop<DynamicHorizonMpc>(st, double_integrator<DynamicHorizonMpc>(n, hard),
                                         Eigen::Vector2d(4.0, 0.0), start);
        })->Unit(benchmark::kMicrosecond);
      }
      // The interior point on the Riccati recursion (always a fresh start).
      const std::string name = std::string("mpc_riccati/") + (hard ? "hard" : "easy") + "/N" +
                               std::to_string(n) + "/cold";
      benchmark::RegisterBenchmark(name.c_str(), [hard, n](benchmark::State& st) {
        closed_loop<RiccatiHorizonMpc>(st, double_integrator<DynamicHorizonMpc>(n, hard),
                                       Eigen::Vector2d(4.0, 0.0), ctrl::MpcStart::Cold);
      })->Unit(benchmark::kMicrosecond);
    }
  for (const int n : {10, 20, 50, 100, 200}) {
    for (int s = 0; s < 3; ++s) {
      const ctrl::MpcStart start = starts[s];
      const std::string quad = "mpc_quadrotor/N" + std::to_string(n) + "/" + names[s];
      benchmark::RegisterBenchmark(quad.c_str(), [n, start](benchmark::State& st) {
        closed_loop<QuadrotorMpc>(st, quadrotor(n), quadrotor_start(), start);
      })->Unit(benchmark::kMicrosecond);
      const std::string masses = "mpc_two_mass/N" + std::to_string(n) + "/" + names[s];
      benchmark::RegisterBenchmark(masses.c_str(), [n, start](benchmark::State& st) {
        closed_loop<TwoMassMpc>(st, two_mass(n), two_mass_start(), start);
      })->Unit(benchmark::kMicrosecond);
    }
    const std::string quad = "mpc_riccati_quadrotor/N" + std::to_string(n) + "/cold";
    benchmark::RegisterBenchmark(quad.c_str(), [n](benchmark::State& st) {
      closed_loop<RiccatiQuadrotorMpc>(st, quadrotor(n), quadrotor_start(), ctrl::MpcStart::Cold);
    })->Unit(benchmark::kMicrosecond);
    const std::string masses = "mpc_riccati_two_mass/N" + std::to_string(n) + "/cold";
    benchmark::RegisterBenchmark(masses.c_str(), [n](benchmark::State& st) {
      closed_loop<RiccatiTwoMassMpc>(st, two_mass(n), two_mass_start(), ctrl::MpcStart::Cold);
    })->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all<10>();
  register_all<20>();
  register_all<50>();
  register_large();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
