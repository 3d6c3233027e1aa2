// The unicycle-around-obstacles problem of examples/unicycle_obstacles.cpp, shared with
// bench/bench_nmpc so that the benchmark times the example's controller: the Euler model
// (dt = 0.05 s), the discs with their safety margin as constraints, the goal cost, exercise 5's
// noise, the NMPC's settings and its closed loop on one seed.

#pragma once

#include <array>
#include <cmath>
#include <ctrl/ilqr/nonlinear_mpc.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/unicycle.hpp>
#include <limits>
#include <random>
#include <vector>

namespace unicycle_obstacles {

using X = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 2>;
using Mpc = ctrl::NonlinearMpc<double, 4, 2, 3, 0, 3>;  // 3 stage and 3 terminal inequalities
using Traj = ctrl::Trajectory<double, 4, 2>;

constexpr double tf = 25.0;          // run length [s], exercise 5's
constexpr int samples = 500;         // exercise 5's sampling: dt = tf / 500
constexpr double dt = tf / samples;  // controller, model and noise step [s]
constexpr int N = 40;                // NMPC horizon: 2 s
constexpr int seeds = 100;           // seeds 1..100
constexpr int shown_seed = 42;       // exercise 5's seed, the one whose trajectories are written
constexpr int substeps = 10;         // RK4 steps of the plant per sample
constexpr double margin = 0.1;       // added to the radii in the NMPC's constraints [m]

struct Disc {
  double cx, cy, r;
};
// Centres 0.14 m off the diagonal y = x, which crosses every one of them.
constexpr std::array<Disc, 3> discs{{{1.2, 1.4, 0.5}, {2.7, 2.5, 0.6}, {3.9, 4.1, 0.5}}};

inline const X start(0.0, 0.0, 0.5,
                     M_PI / 4);           // heading along the straight path, v = 0.5 as exercise 5
inline const X goal(5.0, 5.0, 0.0, 0.0);  // at rest at (5, 5), any heading (θ has no weight)

// The model under forward Euler with the step dt, x⁺ = x + dt (v cos θ, v sin θ, a, ω), with its
// closed-form Jacobians (AutoDiff of a discretized model costs more to compile).
struct EulerUnicycle {
  static constexpr int nx = 4;
  static constexpr int nu = 2;
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& x, const ctrl::Vector<T, 2>& u) const {
    using std::cos;
    using std::sin;
    ctrl::Vector<T, 4> next = x;
    next(0) += T(dt) * x(2) * cos(x(3));
    next(1) += T(dt) * x(2) * sin(x(3));
    next(2) += T(dt) * u(0);
    next(3) += T(dt) * u(1);
    return next;
  }
  void jacobians(const X& x, const U&, ctrl::Matrix<double, 4, 4>& A,
                 ctrl::Matrix<double, 4, 2>& B) const {
    A.setIdentity();
    A(0, 2) = dt * std::cos(x(3));
    A(0, 3) = -dt * x(2) * std::sin(x(3));
    A(1, 2) = dt * std::sin(x(3));
    A(1, 3) = dt * x(2) * std::cos(x(3));
    B.setZero();
    B(2, 0) = dt;
    B(3, 1) = dt;
  }
};

// The discs as constraints on the position, (r + margin)² − |p − c|² <= 0, at every stage and at
// the end, with closed-form Jacobians. The plan's first stage, whose state is the measured one
// (no input of the plan changes it), is left out: `measured_stage` is set to its absolute stage
// before each step, so that noise that pushes the plant into a margin never makes the plan
// infeasible.
struct Obstacles {
  ctrl::Index measured_stage = -1;
  template <class T>
  ctrl::Vector<T, 3> terminal_inequality(const ctrl::Vector<T, 4>& x) const {
    ctrl::Vector<T, 3> c;
    for (int j = 0; j < 3; ++j) {
      const T dx = x(0) - T(discs[j].cx), dy = x(1) - T(discs[j].cy);
      const T r = T(discs[j].r + margin);
      c(j) = r * r - dx * dx - dy * dy;
    }
    return c;
  }
  template <class T>
  ctrl::Vector<T, 3> inequality(ctrl::Index t, const ctrl::Vector<T, 4>& x,
                                const ctrl::Vector<T, 2>&) const {
    if (t == measured_stage) return ctrl::Vector<T, 3>::Constant(T(-1));
    return terminal_inequality(x);
  }
  void terminal_inequality_jacobian(const X& x, ctrl::Matrix<double, 3, 4>& Cx) const {
    Cx.setZero();
    for (int j = 0; j < 3; ++j) {
      Cx(j, 0) = -2 * (x(0) - discs[j].cx);
      Cx(j, 1) = -2 * (x(1) - discs[j].cy);
    }
  }
  void inequality_jacobians(ctrl::Index t, const X& x, const U&, ctrl::Matrix<double, 3, 4>& Cx,
                            ctrl::Matrix<double, 3, 2>& Cu) const {
    Cu.setZero();
    if (t == measured_stage)
      Cx.setZero();
    else
      terminal_inequality_jacobian(x, Cx);
  }
};

// ½ 3 |p − g|² + ½ 2 v² + ½ 0.3 |u|² per stage and ½ 50 |p − g|² + ½ 2 v² at the end, toward
// rest at g = (5, 5) with any heading, with its exact expansions (a cost type of
// ctrl/ilqr/cost.hpp written out: cheaper to compile than QuadraticCost here).
struct GoalCost {
  static constexpr double q_p = 3, q_v = 2, r = 0.3, qf_p = 50, qf_v = 2;
  ctrl::Outcome validate(ctrl::Index) const { return {}; }
  double stage(ctrl::Index, const X& x, const U& u) const {
    const double dx = x(0) - goal(0), dy = x(1) - goal(1);
    return 0.5 * (q_p * (dx * dx + dy * dy) + q_v * x(2) * x(2) + r * u.squaredNorm());
  }
  double terminal(const X& x) const {
    const double dx = x(0) - goal(0), dy = x(1) - goal(1);
    return 0.5 * (qf_p * (dx * dx + dy * dy) + qf_v * x(2) * x(2));
  }
  void stage_expansion(ctrl::Index t, const X& x, const U& u,
                       ctrl::StageCostExpansion<double, 4, 2>& e) const {
    e.value = stage(t, x, u);
    e.q = X(q_p * (x(0) - goal(0)), q_p * (x(1) - goal(1)), q_v * x(2), 0);
    e.r = r * u;
    e.Q = X(q_p, q_p, q_v, 0).asDiagonal();
    e.R = U(r, r).asDiagonal();
    e.S.setZero();
  }
  void terminal_expansion(const X& x, ctrl::TerminalCostExpansion<double, 4>& e) const {
    e.value = terminal(x);
    e.q = X(qf_p * (x(0) - goal(0)), qf_p * (x(1) - goal(1)), qf_v * x(2), 0);
    e.Q = X(qf_p, qf_p, qf_v, 0).asDiagonal();
  }
};

// One seed's noise, (n_v, n_ω) per sample, drawn as exercise 5 draws it.
std::vector<U> draw_noise(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, std::sqrt(0.2));
  std::vector<U> noise(samples);
  for (auto& n : noise) {
    n(0) = normal(rng);  // n_v first, then n_ω
    n(1) = normal(rng);
  }
  return noise;
}

// The noise hook of simulate: n_ω on the applied ω, n_v as the ẋ offset along the heading.
struct Noise {
  const std::vector<U>* noise;
  void operator()(ctrl::Index k, double, X& x, U& u, X& w) const {
    const U& n = (*noise)[static_cast<std::size_t>(k)];
    w(0) = n(0) * std::cos(x(3));
    w(1) = n(0) * std::sin(x(3));
    u(1) += n(1);
  }
};

// The NMPC's settings: real-time iteration (one inner iteration per step after a converged first
// step), the penalty started at 10⁴, since one outer iteration per step never raises it (at 10²,
// with a 0.05 m margin, the plant enters a disc on 7 of the 100 seeds), the statistics of every
// step kept. The converged mode (options.mode = Converged) keeps the plant out of the discs
// too, at about 5 times the time.
inline ctrl::NonlinearMpcOptions<double> nmpc_options() {
  ctrl::NonlinearMpcOptions<double> options;
  options.mode = ctrl::NonlinearMpcMode::RealTimeIteration;
  options.solver.penalty_initial = 1e4;
  options.log_capacity = samples;
  return options;
}

// One seed's closed loop of the NMPC on the plant under that seed's noise, from `start` over tf;
// the controller's log holds every step.
inline ctrl::Result<Traj> nmpc_closed_loop(Mpc& mpc, const std::vector<U>& noise) {
  const ctrl::models::Unicycle plant;
  const EulerUnicycle f;
  const GoalCost cost;
  Obstacles obstacles;
  mpc.set_input_bounds(U(-1, -1), U(1, 1));
  auto policy = [&](double t, const X& x) {
    obstacles.measured_stage = ctrl::stage_index(t, dt, std::numeric_limits<ctrl::Index>::max());
    mpc.step(f, cost, obstacles, t, x);
    return mpc.u0();
  };
  return ctrl::simulate(plant, policy, start, tf, dt, substeps, Noise{&noise});
}

}  // namespace unicycle_obstacles
