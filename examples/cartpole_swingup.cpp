// Cart-pole swing-up by iLQR and DDP (exercise 3 of section 3.6): plan on the Euler-discretized
// model, then run the plan open loop and closed loop (eq. 3.48) on the continuous cart-pole
// integrated by RK4, without and with the control limit |u| <= 50. The limited Euler plan leans
// on energy the Euler model invents and fails on the true plant; a last case plans with the same
// limit on the RK4-discretized model, multi-started from energy-pumping guesses, and succeeds.
//
// Usage: cartpole_swingup [output_dir]   (writes cartpole_swingup_<case>.csv there and prints
// the path of each file it wrote)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/cartpole.hpp>
#include <string>

namespace {

using Solver = ctrl::Ilqr<double, 4, 1>;
using X = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 1>;

constexpr double dt = 0.1;
constexpr int N = 99;  // t = arange(0, 10, 0.1) has 100 samples, so 99 transitions

struct Case {
  const char* name;
  bool second_order;
  double limit;            // |u| <= limit, infinity for none
  ctrl::Integrator model;  // the planner's discretization of the cart-pole
  bool pumping_guess;      // multi-start from the pumping inputs below instead of u = 0
  bool must_reach_goal;    // the closed loop must end within 0.01 of the goal (exit status)
};

// u_t = limit · sin(ω t) for t < duration, then 0: a push on the cart that pumps energy into
// the swing. A weak actuator cannot lift the pole in one go, and from u = 0 the RK4 planner
// stops in a local optimum that never swings up.
Solver::Inputs pumping_guess(double limit, double omega, double duration) {
  Solver::Inputs guess(N, U::Zero());
  for (int t = 0; t < N && t * dt < duration; ++t)
    guess[static_cast<std::size_t>(t)](0) = limit * std::sin(omega * t * dt);
  return guess;
}

// Multi-start over pumping guesses: frequencies up to the small-oscillation frequency
// ω0 = √(g (mc + mp) / (l mc)) = 3.43 rad/s of the hanging pendulum (a large swing is slower),
// durations 3, 4, 5 s. Each start is a full solve; the solver is left at the cheapest plan.
template <class Map, class Cost>
ctrl::Result<ctrl::IlqrSummary<double>> solve_multistart(Solver& solver, const Map& f,
                                                         const Cost& cost, const X& s0,
                                                         double limit) {
  double best_cost = INFINITY, best_omega = 0, best_duration = 0;
  int starts = 0, found = 0;
  for (const double omega : {2.6, 2.8, 3.0, 3.2, 3.4})
    for (const double duration : {3.0, 4.0, 5.0}) {
      const auto r = solver.solve(f, cost, s0, pumping_guess(limit, omega, duration));
      ++starts;
      if (!r.ok()) continue;
      if (!(r->cost >= (1 - 1e-6) * best_cost)) {  // a new cheapest plan (best_cost starts at ∞)
        best_cost = r->cost;
        best_omega = omega;
        best_duration = duration;
        found = 1;
      } else if (r->cost <= (1 + 1e-6) * best_cost) {
        ++found;
      }
    }
  std::printf(
      "  %d pumping starts; the cheapest plan (from %d of them) starts at %.1f rad/s for "
      "%.0f s\n",
      starts, found, best_omega, best_duration);
  return solver.solve(f, cost, s0, pumping_guess(limit, best_omega, best_duration));
}

bool run(const Case& c, const std::string& dir) {
  const ctrl::models::CartPole plant;
  const auto f = ctrl::discretize(plant, dt, c.model);
  const X goal(0.0, M_PI, 0.0, 0.0);
  const X s0 = X::Zero();
  const ctrl::QuadraticCost<double, 4, 1> cost(X(10, 10, 2, 2).asDiagonal().toDenseMatrix(),
                                               ctrl::Matrix<double, 1, 1>::Constant(0.01),
                                               100 * ctrl::Matrix<double, 4, 4>::Identity(), goal);
  ctrl::IlqrOptions<double> options;
  options.second_order = c.second_order;
  if (c.pumping_guess) options.max_iterations = 1000;
  Solver solver(N, options);
  if (std::isfinite(c.limit)) {
    if (const ctrl::Outcome bounds = solver.set_input_bounds(U(-c.limit), U(c.limit)); !bounds) {
      std::printf("%s: %s\n", c.name, bounds.message());
      return false;
    }
  }
  const auto result =
      c.pumping_guess ? solve_multistart(solver, f, cost, s0, c.limit) : solver.solve(f, cost, s0);
  // On success the summary says which convergence test ended the solve; on failure the
  // message says what went wrong.
  std::printf("%s (%s model, guess %s): %s (%s) after %lld iterations, cost %.6g\n", c.name,
              c.model == ctrl::Integrator::Euler ? "Euler" : "RK4",
              c.pumping_guess ? "pumping" : "u = 0", ctrl::to_string(result.status()),
              result.ok() ? ctrl::to_string(result->converged_by) : result.message(),
              static_cast<long long>(result->iterations), result->cost);
  if (!result.ok()) return false;
  const X& sN = solver.x_bar(N);
  double peak = 0;
  for (const auto& u : solver.inputs())
    peak = std::max(peak, std::abs(u(0)));
  std::printf("  planned final state (%.4f, %.4f, %.4f, %.4f), max |u| %.2f\n", sN(0), sN(1), sN(2),
              sN(3), peak);

  const auto policy = solver.policy(dt);
  if (!policy.ok()) {
    std::printf("  no tracking policy: %s\n", policy.message());
    return false;
  }
  const double t_final = N * dt;
  const auto open = ctrl::simulate(
      plant, [&](double t, const X&) { return policy->nominal_input(policy->stage(t)); }, s0,
      t_final, dt);
  const auto closed = ctrl::simulate(plant, *policy, s0, t_final, dt);
  if (!open.ok() || !closed.ok()) {
    std::printf("  simulation failed: %s %s\n", open.message(), closed.message());
    return false;
  }
  const double closed_distance = (closed->x.back() - goal).norm();
  std::printf(
      "  on the continuous cart-pole (RK4): final distance to the goal open loop %.3f, "
      "closed loop %.4f\n",
      (open->x.back() - goal).norm(), closed_distance);
  double closed_peak = 0;
  for (const auto& u : closed->u)
    closed_peak = std::max(closed_peak, std::abs(u(0)));
  if ((c.must_reach_goal && !(closed_distance < 0.01)) || closed_peak > c.limit) {
    std::printf("  the closed loop missed the goal or left the input box\n");
    return false;
  }

  const std::string path = dir + "/cartpole_swingup_" + c.name + ".csv";
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) {
    std::printf("  cannot write %s\n", path.c_str());
    return false;
  }
  std::fprintf(out,
               "t,x_plan,theta_plan,v_plan,omega_plan,u_plan,x_open,theta_open,v_open,omega_open,"
               "x_closed,theta_closed,v_closed,omega_closed,u_closed\n");
  for (int k = 0; k <= N; ++k) {
    const X& p = solver.x_bar(k);
    const X& o = open->x[static_cast<std::size_t>(k)];
    const X& q = closed->x[static_cast<std::size_t>(k)];
    const double up = k < N ? solver.u_bar(k)(0) : NAN;
    const double uc = k < N ? closed->u[static_cast<std::size_t>(k)](0) : NAN;
    std::fprintf(
        out, "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", k * dt,
        p(0), p(1), p(2), p(3), up, o(0), o(1), o(2), o(3), q(0), q(1), q(2), q(3), uc);
  }
  std::fclose(out);
  std::printf("  wrote %s\n", path.c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const double inf = INFINITY;
  bool ok = true;
  const auto euler = ctrl::Integrator::Euler;
  for (const Case& c :
       {Case{"ilqr", false, inf, euler, false, true}, Case{"ddp", true, inf, euler, false, true},
        Case{"ilqr_limited", false, 50.0, euler, false, false},
        Case{"ilqr_limited_rk4", false, 50.0, ctrl::Integrator::RK4, true, true}})
    ok = run(c, dir) && ok;
  return ok ? 0 : 1;
}
