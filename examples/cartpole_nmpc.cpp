// Cart-pole swing-up and balance from hanging by nonlinear MPC (receding-horizon constrained
// iLQR), against the two-step design (an offline plan tracked by its policy, eq. 3.48), on a
// plant the model gets wrong: pole mass +20 % and viscous cart friction the model does not
// know, and a 0.5 s push on the cart mid-run. Limits |u| <= 50 N (exercise 3) and the cart
// track |x| <= x_max, a state constraint chosen so that it binds (the plan without it leaves
// the track).
//
// Usage: cartpole_nmpc [output_dir]   (writes cartpole_nmpc.csv there and prints a summary)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctrl/ilqr/nonlinear_mpc.hpp>
#include <ctrl/model/integrate.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/cartpole.hpp>
#include <string>
#include <vector>

namespace {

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

const X goal(0.0, M_PI, 0.0, 0.0);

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
Inputs pumping_guess(double omega, double duration) {
  Inputs guess(N_plan, U::Zero());
  for (std::size_t t = 0; t < N_plan && t * dt < duration; ++t)
    guess[static_cast<std::size_t>(t)](0) = u_limit * std::sin(omega * t * dt);
  return guess;
}

// The offline plan over 10 s from hanging with the track limit x_max, multi-started from
// pumping guesses; the solver is left at the cheapest feasible plan. The cost and constraints
// go through the stage-offset adapters (offset 0) so that this solve and the controller's are
// one instantiation of the solver.
template <class Map>
bool plan(Solver& solver, const Map& f, const ReferenceCost& cost, const Track& track) {
  const ctrl::StageOffsetCost<ReferenceCost> c(cost, 0);
  const ctrl::StageOffsetConstraints<Track> k(track, 0);
  double best = INFINITY, best_omega = 0, best_duration = 0;
  for (const double omega : {2.6, 2.8, 3.0, 3.2, 3.4})
    for (const double duration : {3.0, 4.0, 5.0}) {
      solver.multipliers().set_zero();
      const auto r = solver.solve(f, c, k, X::Zero(), pumping_guess(omega, duration));
      if (r.ok() && r->cost < best) {
        best = r->cost;
        best_omega = omega;
        best_duration = duration;
      }
    }
  if (!std::isfinite(best)) return false;
  solver.multipliers().set_zero();
  const auto start = std::chrono::steady_clock::now();
  const bool ok = solver.solve(f, c, k, X::Zero(), pumping_guess(best_omega, best_duration)).ok();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "  plan: %lld outer iterations, %lld inner steps, %.1f ms (%.3f ms per inner step)\n",
      static_cast<long long>(solver.summary().outer_iterations),
      static_cast<long long>(solver.summary().iterations), 1e3 * seconds,
      1e3 * seconds / static_cast<double>(std::max<ctrl::Index>(solver.summary().iterations, 1)));
  return ok;
}

struct Run {
  const char* name;
  ctrl::Trajectory<double, 4, 1> traj;
  std::vector<double> times;  // compute time per step [s]
  ctrl::Index fallbacks = 0;
  ctrl::Index iterations = 0;
};

double angle_error(const X& s) {
  return std::abs(std::remainder(s(1) - M_PI, 2 * M_PI));
}

// ½ Σ (x_k − g)ᵀ Q (x_k − g) + R u_k² over the run, with the controller's u (push removed).
double closed_loop_cost(const Run& r, const ReferenceCost& cost) {
  double J = 0;
  for (std::size_t k = 0; k < r.traj.u.size(); ++k) {
    U u = r.traj.u[k];
    const double t = r.traj.t[k];
    if (t >= push_start - 1e-9 && t < push_start + push_duration - 1e-9) u(0) -= push_force;
    J += cost.stage(0, r.traj.x[k], u);
  }
  return J;
}

void summarize(const Run& r, const ReferenceCost& cost, double x_max) {
  std::vector<double> t = r.times;
  std::sort(t.begin(), t.end());
  double top = 0;
  for (const auto& s : r.traj.x)
    top = std::max(top, std::abs(s(0)));
  const X& last = r.traj.x.back();
  std::printf(
      "%-22s final |θ − π| %.4f, |x − goal| %.4f, max |x| %.3f (%s), cost %.1f, step time "
      "median %.3f ms, worst %.3f ms",
      r.name, angle_error(last), (last - goal).norm(), top,
      top <= x_max + 1e-6 ? "on the track" : "OFF the track", closed_loop_cost(r, cost),
      1e3 * t[t.size() / 2], 1e3 * t.back());
  if (r.iterations > 0)
    std::printf(", %lld inner steps, %lld fall-backs", static_cast<long long>(r.iterations),
                static_cast<long long>(r.fallbacks));
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const Rk4Map f;
  const ReferenceCost cost;  // toward the goal
  // The track limit: 90 % of the largest |x| of the plan without it.
  ctrl::ConstrainedIlqrOptions<double> plan_options;
  plan_options.inner.max_iterations = 1000;
  Solver solver(static_cast<ctrl::Index>(N_plan), plan_options);
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  if (!plan(solver, f, cost, Track{1e3})) {
    std::printf("no swing-up plan without the track limit\n");
    return 1;
  }
  double free_top = 0;
  for (const auto& s : solver.states())
    free_top = std::max(free_top, std::abs(s(0)));
  const double x_max = std::floor(0.9 * free_top * 100) / 100;
  const Track track{x_max};
  if (!plan(solver, f, cost, track)) {
    std::printf("no swing-up plan with the track limit %.2f m\n", x_max);
    return 1;
  }
  std::printf(
      "plans (RK4 model, dt = %.2f s, N = %d, |u| <= %.0f): without the track max |x| = %.3f m; "
      "x_max = %.2f m; with it cost %.2f, violation %.1e\n",
      dt, static_cast<int>(N_plan), u_limit, free_top, x_max, solver.summary().cost,
      solver.summary().violation);

  const Plant plant;
  const auto samples = static_cast<std::size_t>(std::llround(t_final / dt));
  std::vector<Run> runs;

  // Two-step design: the plan's tracking policy u = ū_t − K_t (x − x̄_t) (eq. 3.48), the last
  // law held after the plan's 10 s.
  {
    const auto policy = solver.inner().policy(dt);
    if (!policy.ok()) {
      std::printf("no tracking policy: %s\n", policy.message());
      return 1;
    }
    Run r{"two-step (plan + 3.48)", {}, {}, 0, 0};
    r.times.reserve(samples);
    const auto timed = [&](double t, const X& s) {
      const auto start = std::chrono::steady_clock::now();
      const U u = (*policy)(t, s);
      r.times.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      return u;
    };
    auto traj = ctrl::simulate(plant, timed, X::Zero(), t_final, dt, 10, Push{});
    if (!traj.ok()) std::printf("two-step: %s\n", traj.message());
    r.traj = std::move(traj.value());
    runs.push_back(std::move(r));
  }

  ReferenceCost tracking;  // the plan as the reference, the goal after it
  tracking.x_ref = solver.states();
  tracking.u_ref = solver.inputs();

  // NMPC over 2.5 s, warm-started from the plan's first 2.5 s, converged and real-time iteration.
  for (const ctrl::NonlinearMpcMode mode :
       {ctrl::NonlinearMpcMode::RealTimeIteration, ctrl::NonlinearMpcMode::Converged}) {
    ctrl::NonlinearMpcOptions<double> options;
    options.mode = mode;
    // One outer iteration per step never raises the penalty, so the real-time iteration starts
    // it high enough to hold the track against the mismatch (at 1 the cart reaches 1.89 m).
    if (mode == ctrl::NonlinearMpcMode::RealTimeIteration) options.solver.penalty_initial = 1e5;
    options.log_capacity = static_cast<ctrl::Index>(samples);
    Mpc mpc(N_mpc, dt, options);
    mpc.set_input_bounds(U(-u_limit), U(u_limit));
    mpc.set_guess(Mpc::Inputs(solver.inputs().begin(), solver.inputs().begin() + N_mpc));
    auto traj =
        ctrl::simulate(plant, mpc.policy(f, tracking, track), X::Zero(), t_final, dt, 10, Push{});
    const bool rti = mode == ctrl::NonlinearMpcMode::RealTimeIteration;
    if (!traj.ok()) std::printf("NMPC: %s\n", traj.message());
    Run r{rti ? "NMPC real-time iter." : "NMPC converged", std::move(traj.value()), {}, 0, 0};
    for (const auto& s : mpc.log()) {
      r.times.push_back(s.time);
      r.fallbacks += s.fallback ? 1 : 0;
      r.iterations += s.iterations;
    }
    runs.push_back(std::move(r));
  }

  std::printf(
      "closed loop on the plant (pole +20 %%, cart friction %.0f N s/m, push %.0f N for %.1f s "
      "at t = %.0f s), %.0f s, NMPC N = %d:\n",
      friction, push_force, push_duration, push_start, t_final, N_mpc);
  for (const Run& r : runs)
    summarize(r, cost, x_max);

  const std::string path = dir + "/cartpole_nmpc.csv";
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) {
    std::printf("cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(out, "t,x_max,x_plan,theta_plan");
  for (const char* key : {"two_step", "rti", "converged"})
    std::fprintf(out, ",x_%s,theta_%s,u_%s", key, key, key);
  std::fprintf(out, "\n");
  for (std::size_t k = 0; k <= samples; ++k) {
    const X& p = solver.states()[std::min<std::size_t>(k, N_plan)];
    std::fprintf(out, "%.3f,%.4f,%.9g,%.9g", k * dt, x_max, p(0), p(1));
    for (const Run& r : runs) {
      const bool has = k < r.traj.x.size();
      const double u = k < r.traj.u.size() ? r.traj.u[k](0) : NAN;
      std::fprintf(out, ",%.9g,%.9g,%.9g", has ? r.traj.x[k](0) : NAN, has ? r.traj.x[k](1) : NAN,
                   u);
    }
    std::fprintf(out, "\n");
  }
  std::fclose(out);
  std::printf("wrote %s\n", path.c_str());
  // The target of the design: within 0.05 rad of upright at the end, never off the track.
  for (const Run& r : runs) {
    double top = 0;
    for (const auto& s : r.traj.x)
      top = std::max(top, std::abs(s(0)));
    const bool met = angle_error(r.traj.x.back()) < 0.05 && top <= x_max + 1e-6;
    std::printf("%-22s %s\n", r.name,
                met ? "balances within 0.05 rad on the track" : "misses the target");
  }
  return 0;
}
