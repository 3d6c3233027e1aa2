// The cart-pole NMPC problem of examples/cartpole_nmpc.cpp, shared with bench/bench_nmpc.cpp so
// that the benchmark times the example's closed loop: the RK4 model (dt = 0.05 s), the cost that
// tracks a reference in absolute stages, the track limit, the plant with its mismatch, the push,
// the energy-pumping guesses of the offline plan and the settings of both controllers.

#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <ctrl/ilqr/nonlinear_mpc.hpp>
#include <ctrl/model/integrate.hpp>
#include <ctrl/models/cartpole.hpp>

namespace cartpole_nmpc {

using X = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 1>;
using Mpc = ctrl::NonlinearMpc<double, 4, 1, 2>;
using Solver = Mpc::Solver;
using States = Solver::States;
using Inputs = Solver::Inputs;

constexpr double dt = 0.05;          // controller and model step [s]
constexpr std::size_t N_plan = 199;  // the offline plan: 10 s
constexpr int N_mpc = 50;            // the NMPC look-ahead: 2.5 s
constexpr double t_final = 16.0;     // closed-loop run [s]
constexpr double u_limit = 50.0;     // |u| <= 50 N
constexpr double push_start = 11.0;  // the push on the cart [s]
constexpr double push_duration = 0.5;
constexpr double push_force = 20.0;  // [N]
constexpr double friction = 2.0;     // viscous cart friction of the plant [N s/m]

inline const X goal(0.0, M_PI, 0.0, 0.0);

// ½ (x − x_ref,t)ᵀ Q (x − x_ref,t) + ½ R (u − u_ref,t)² per stage, ½ (x − goal)ᵀ Qf (x − goal) at
// the end, with the references held at their last entries after they end: the goal alone for
// the offline plan, the plan itself for the NMPC, which then tracks it in absolute stages (the
// controller's stage offset) and holds the goal after it.
struct ReferenceCost {
  ctrl::Matrix<double, 4, 4> Q = X(10, 10, 2, 2).asDiagonal();
  double R = 0.01;
  ctrl::Matrix<double, 4, 4> Qf = 100 * ctrl::Matrix<double, 4, 4>::Identity();
  States x_ref{goal};
  Inputs u_ref{U::Zero()};

  const X& xr(ctrl::Index t) const { return x_ref[std::min<std::size_t>(t, x_ref.size() - 1)]; }
  const U& ur(ctrl::Index t) const { return u_ref[std::min<std::size_t>(t, u_ref.size() - 1)]; }
  ctrl::Outcome validate(ctrl::Index) const { return {}; }
  double stage(ctrl::Index t, const X& x, const U& u) const {
    const X dx = x - xr(t);
    const double du = u(0) - ur(t)(0);
    return 0.5 * dx.dot(Q * dx) + 0.5 * R * du * du;
  }
  double terminal(const X& x) const { return 0.5 * (x - goal).dot(Qf * (x - goal)); }
  void stage_expansion(ctrl::Index t, const X& x, const U& u,
                       ctrl::StageCostExpansion<double, 4, 1>& e) const {
    e.value = stage(t, x, u);
    e.q = Q * (x - xr(t));
    e.r(0) = R * (u(0) - ur(t)(0));
    e.Q = Q;
    e.R(0, 0) = R;
    e.S.setZero();
  }
  void terminal_expansion(const X& x, ctrl::TerminalCostExpansion<double, 4>& e) const {
    e.value = terminal(x);
    e.q = Qf * (x - goal);
    e.Q = Qf;
  }
};

// The nominal model discretized by one RK4 step of dt, with Jacobians by central differences of
// the map (step 1e-5 relative, error O(h²)), which keep the example cheap to compile: without them
// the solver differentiates the RK4 step by AutoDiff.
struct Rk4Map {
  static constexpr int nx = 4;
  static constexpr int nu = 1;
  ctrl::models::CartPole model;  // the nominal model (mp = 2 kg, no friction)
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& s, const ctrl::Vector<T, 1>& u) const {
    return ctrl::rk4_step(model, s, u, T(dt));
  }
  void jacobians(const X& s, const U& u, ctrl::Matrix<double, 4, 4>& A,
                 ctrl::Matrix<double, 4, 1>& B) const {
    const double h = 1e-5;
    for (int j = 0; j < 5; ++j) {
      X sp = s, sm = s;
      U up = u, um = u;
      const double step = h * std::max(1.0, std::abs(j < 4 ? s(j) : u(0)));
      if (j < 4) {
        sp(j) += step;
        sm(j) -= step;
      } else {
        up(0) += step;
        um(0) -= step;
      }
      const X column = ((*this)(sp, up) - (*this)(sm, um)) / (2 * step);
      if (j < 4)
        A.col(j) = column;
      else
        B.col(0) = column;
    }
  }
};

// The track |x| <= x_max as two stage inequalities, with their closed-form Jacobians.
struct Track {
  double x_max;
  template <class T>
  ctrl::Vector<T, 2> inequality(ctrl::Index, const ctrl::Vector<T, 4>& s,
                                const ctrl::Vector<T, 1>&) const {
    return ctrl::Vector<T, 2>(s(0) - x_max, -s(0) - x_max);
  }
  void inequality_jacobians(ctrl::Index, const X&, const U&, ctrl::Matrix<double, 2, 4>& Cx,
                            ctrl::Matrix<double, 2, 1>& Cu) const {
    Cx.setZero();
    Cx(0, 0) = 1;
    Cx(1, 0) = -1;
    Cu.setZero();
  }
};

// The true plant: the pole 20 % heavier and viscous friction on the cart, F = u − b ẋ.
struct Plant {
  static constexpr int nx = 4;
  static constexpr int nu = 1;
  ctrl::models::CartPole pole{ctrl::models::CartPole::Params{2.4, 10.0, 1.0, 9.81}};
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& s, const ctrl::Vector<T, 1>& u) const {
    const ctrl::Vector<T, 1> force(u(0) - T(friction) * s(2));
    return pole(s, force);
  }
};

// The push: +push_force on the cart over [push_start, push_start + push_duration), added to
// the input as applied.
struct Push {
  template <class S>
  void operator()(ctrl::Index, double t, S&, U& u, S&) const {
    if (t >= push_start - 1e-9 && t < push_start + push_duration - 1e-9) u(0) += push_force;
  }
};

// u_t = u_limit · sin(ω t) for t < duration, then 0: energy-pumping guesses for the swing-up
// (as examples/cartpole_swingup.cpp: from u = 0 the RK4 planner stops in a local optimum).
inline Inputs pumping_guess(double omega, double duration) {
  Inputs guess(N_plan, U::Zero());
  for (std::size_t t = 0; t < N_plan && t * dt < duration; ++t)
    guess[static_cast<std::size_t>(t)](0) = u_limit * std::sin(omega * t * dt);
  return guess;
}

// The settings of the offline plan (N = N_plan): the solver's defaults, 1000 inner iterations.
inline ctrl::ConstrainedIlqrOptions<double> plan_options() {
  ctrl::ConstrainedIlqrOptions<double> options;
  options.inner.max_iterations = 1000;
  return options;
}

// The track limit of the run: 90 % of the largest |x| of the plan without it, in cm below.
inline double track_limit(double free_top) {
  return std::floor(0.9 * free_top * 100) / 100;
}

// The NMPC settings of the run in `mode`, keeping the statistics of `samples` steps.
inline ctrl::NonlinearMpcOptions<double> nmpc_options(ctrl::NonlinearMpcMode mode,
                                                      std::size_t samples) {
  ctrl::NonlinearMpcOptions<double> options;
  options.mode = mode;
  // One outer iteration per step never raises the penalty, so the real-time iteration starts
  // it high enough to hold the track against the mismatch (at 1 the cart reaches 1.89 m).
  if (mode == ctrl::NonlinearMpcMode::RealTimeIteration) options.solver.penalty_initial = 1e5;
  options.log_capacity = static_cast<ctrl::Index>(samples);
  return options;
}

// The cheapest of the plan's energy-pumping guesses (ω, duration) and its cost.
struct PumpingStart {
  double omega = 0;
  double duration = 0;
  double cost = INFINITY;  // not finite when no guess gave a feasible plan
};

// The multi-start of the offline plan from hanging: one cold solve from each pumping guess,
// ω in {2.6, …, 3.4} rad/s and durations 3, 4, 5 s; returns the cheapest feasible one. The cost
// and constraints go through the stage-offset adapters (offset 0) so that this solve and the
// controller's are one instantiation of the solver.
template <class Map>
PumpingStart best_pumping_start(Solver& solver, const Map& f, const ReferenceCost& cost,
                                const Track& track) {
  const ctrl::StageOffsetCost<ReferenceCost> c(cost, 0);
  const ctrl::StageOffsetConstraints<Track> k(track, 0);
  PumpingStart best;
  for (const double omega : {2.6, 2.8, 3.0, 3.2, 3.4})
    for (const double duration : {3.0, 4.0, 5.0}) {
      solver.multipliers().set_zero();
      const auto r = solver.solve(f, c, k, X::Zero(), pumping_guess(omega, duration));
      if (r.ok() && r->cost < best.cost) best = {omega, duration, r->cost};
    }
  return best;
}

}  // namespace cartpole_nmpc
