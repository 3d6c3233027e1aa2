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
#include <ctrl/model/simulate.hpp>
#include <string>
#include <vector>

#include "cartpole_nmpc_problem.hpp"

namespace {

using namespace cartpole_nmpc;

// The offline plan over 10 s from hanging with the track limit x_max, multi-started from
// pumping guesses; the solver is left at the cheapest feasible plan.
template <class Map>
bool plan(Solver& solver, const Map& f, const ReferenceCost& cost, const Track& track) {
  const PumpingStart best = best_pumping_start(solver, f, cost, track);
  if (!std::isfinite(best.cost)) return false;
  const ctrl::StageOffsetCost<ReferenceCost> c(cost, 0);
  const ctrl::StageOffsetConstraints<Track> k(track, 0);
  solver.multipliers().set_zero();
  const auto start = std::chrono::steady_clock::now();
  const bool ok = solver.solve(f, c, k, X::Zero(), pumping_guess(best.omega, best.duration)).ok();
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
  std::vector<double> times;  // compute time per step of the loop [s]
  double initialization = 0;  // the step before the loop [s] (NMPC only)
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
    std::printf(" (%.3f ms before the loop), %lld inner steps, %lld fall-backs",
                1e3 * r.initialization, static_cast<long long>(r.iterations),
                static_cast<long long>(r.fallbacks));
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const Rk4Map f;
  const ReferenceCost cost;  // toward the goal
  // The track limit: 90 % of the largest |x| of the plan without it.
  Solver solver(static_cast<ctrl::Index>(N_plan), plan_options());
  solver.set_input_bounds(U(-u_limit), U(u_limit));
  if (!plan(solver, f, cost, Track{1e3})) {
    std::printf("no swing-up plan without the track limit\n");
    return 1;
  }
  double free_top = 0;
  for (const auto& s : solver.states())
    free_top = std::max(free_top, std::abs(s(0)));
  const double x_max = track_limit(free_top);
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
    const auto options = nmpc_options(mode, samples + 1);
    Mpc mpc(N_mpc, dt, options);
    mpc.set_input_bounds(U(-u_limit), U(u_limit));
    mpc.set_guess(Mpc::Inputs(solver.inputs().begin(), solver.inputs().begin() + N_mpc));
    // The initialization a controller runs before actuation: one converged step at t = 0, so
    // that every step of the loop (its first at t = 0 included) is a real-time-iteration step.
    mpc.step(f, tracking, track, 0.0, X::Zero());
    auto traj =
        ctrl::simulate(plant, mpc.policy(f, tracking, track), X::Zero(), t_final, dt, 10, Push{});
    const bool rti = mode == ctrl::NonlinearMpcMode::RealTimeIteration;
    if (!traj.ok()) std::printf("NMPC: %s\n", traj.message());
    Run r{rti ? "NMPC real-time iter." : "NMPC converged", std::move(traj.value()), {}, 0, 0};
    r.initialization = mpc.log().front().time;
    for (const auto& s : mpc.log()) {
      if (s.step == 0) continue;  // the initialization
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
