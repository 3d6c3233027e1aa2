// Time-varying linear MPC about an iLQR swing-up (section 3.4 about the nominal of exercise 3):
// iLQR plans the cart-pole swing-up with |u| <= 50 on the RK4-discretized model, from the
// energy-pumping guess that examples/cartpole_swingup finds cheapest (50 sin(2.6 t) N for 4 s).
// The plan swings the cart to x = -0.96 m, but the track ends at |x| = 0.6 m, where end stops
// halt the cart. Two controllers run on the continuous cart-pole (RK4, dt = 0.1 s) with those
// stops:
//   - the tracking policy of eq. 3.48, u = ū_t − K_t(x − x̄_t) clamped to |u| <= 50, which
//     knows nothing of the track;
//   - TimeVaryingMpc about the nominal: at step t the stages are the RK4 model linearized at
//     (x̄_{t+k}, ū_{t+k}) with its affine term, the references are the nominal, the bounds are
//     |u| <= 50 and |x| <= 0.6 m, over 20 stages (2 s); past the plan's end the stages hold the
//     upright goal.
// Prints each run's final distance to the goal, largest |x| and |u|, the stops' hits and the
// MPC's solve times; writes cartpole_ltv_mpc.csv into argv[1] (default the working directory).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/linearize.hpp>
#include <ctrl/models/cartpole.hpp>
#include <ctrl/mpc/time_varying_mpc.hpp>
#include <string>
#include <vector>

namespace {

using X = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 1>;
using Solver = ctrl::Ilqr<double, 4, 1>;

constexpr double dt = 0.1;
constexpr int N = 99;        // the plan: 10 s
constexpr int Steps = 120;   // the closed loops: 12 s
constexpr int Horizon = 20;  // the MPC's look-ahead: 2 s
constexpr double u_limit = 50.0;
constexpr double track = 0.6;  // |x| <= 0.6 m

using Mpc = ctrl::TimeVaryingMpc<double, 4, 1, Horizon>;

// One step of the plant: the continuous cart-pole over dt by RK4, then the track's end stops,
// which halt the cart where it would pass them (an inelastic stop).
struct Plant {
  ctrl::DiscreteModel<ctrl::models::CartPole, double> f =
      ctrl::discretize(ctrl::models::CartPole{}, dt, ctrl::Integrator::RK4);
  int hits = 0;
  X step(const X& x, const U& u) {
    X next = f(x, u);
    if (std::abs(next(0)) > track) {
      next(0) = std::copysign(track, next(0));
      next(2) = 0;
      ++hits;
    }
    return next;
  }
};

struct Run {
  std::vector<X> x;
  std::vector<double> u;
  int hits = 0;
};

void summarize(const char* name, const Run& r, const X& goal) {
  double x_peak = 0, u_peak = 0;
  for (const X& s : r.x)
    x_peak = std::max(x_peak, std::abs(s(0)));
  for (const double u : r.u)
    u_peak = std::max(u_peak, std::abs(u));
  std::printf(
      "  %-16s final distance to the goal %9.3g, max |x| %.3f m, max |u| %.2f N, %d stop%s\n", name,
      (r.x.back() - goal).norm(), x_peak, u_peak, r.hits, r.hits == 1 ? "" : "s");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const X goal(0.0, M_PI, 0.0, 0.0);
  const X s0 = X::Zero();
  Plant plant;

  // The nominal: iLQR on the RK4 model with |u| <= 50 (as the last case of cartpole_swingup).
  const ctrl::QuadraticCost<double, 4, 1> cost(X(10, 10, 2, 2).asDiagonal().toDenseMatrix(),
                                               ctrl::Matrix<double, 1, 1>::Constant(0.01),
                                               100 * ctrl::Matrix<double, 4, 4>::Identity(), goal);
  ctrl::IlqrOptions<double> options;
  options.max_iterations = 1000;
  Solver solver(N, options);
  if (!solver.set_input_bounds(U(-u_limit), U(u_limit)).ok()) return 1;
  Solver::Inputs guess(N, U::Zero());
  for (int t = 0; t < N && t * dt < 4.0; ++t)
    guess[static_cast<std::size_t>(t)](0) = u_limit * std::sin(2.6 * t * dt);
  const auto plan = solver.solve(plant.f, cost, s0, guess);
  if (!plan.ok()) {
    std::printf("iLQR failed: %s\n", plan.message());
    return 1;
  }
  double plan_peak = 0;
  for (int k = 0; k <= N; ++k)
    plan_peak = std::max(plan_peak, std::abs(solver.x_bar(k)(0)));
  std::printf(
      "iLQR swing-up plan: cost %.2f after %lld iterations, max |x| %.3f m (track %.1f m)\n",
      plan->cost, static_cast<long long>(plan->iterations), plan_peak, track);
  const auto nominal_x = [&](int i) { return i <= N ? solver.x_bar(i) : goal; };
  const auto nominal_u = [&](int i) { return i < N ? solver.u_bar(i) : U::Zero(); };

  // The tracking policy of eq. 3.48 on the plant with its stops.
  const auto policy = solver.policy(dt);
  if (!policy.ok()) return 1;
  Run tracked;
  tracked.x.push_back(s0);
  for (int t = 0; t < Steps; ++t) {
    const U u = (*policy)(t * dt, tracked.x.back()).cwiseMax(-u_limit).cwiseMin(u_limit);
    tracked.u.push_back(u(0));
    tracked.x.push_back(plant.step(tracked.x.back(), u));
  }
  tracked.hits = plant.hits;

  // LTV MPC about the nominal.
  Mpc mpc;
  Mpc::Problem p;
  p.u_min << -u_limit;
  p.u_max << u_limit;
  p.x_min << -track, -INFINITY, -INFINITY, -INFINITY;
  p.x_max << track, INFINITY, INFINITY, INFINITY;
  if (const ctrl::Outcome set = mpc.setup(p); !set.ok()) {
    std::printf("MPC setup failed: %s\n", set.message());
    return 1;
  }
  const ctrl::Matrix<double, 4, 4> Q = X(10, 10, 1, 1).asDiagonal();
  const ctrl::Matrix<double, 1, 1> R = ctrl::Matrix<double, 1, 1>::Constant(0.01);
  // Stage k of the window starting at step t: the model linearized at the nominal, with
  // c = f(x̄, ū) − A x̄ − B ū so that x_{k+1} = A x_k + B u_k + c is exact to first order.
  const auto set_stage = [&](int k, int t) {
    const X xb = nominal_x(t + k);
    const U ub = nominal_u(t + k);
    const auto J = ctrl::linearize(plant.f, xb, ub);
    const X c = plant.f(xb, ub) - J.A * xb - J.B * ub;
    return mpc.set_stage(k, J.A, J.B, c, Q, R, xb, ub);
  };
  for (int k = 0; k < Horizon; ++k)
    if (!set_stage(k, 0).ok()) return 1;
  mpc.set_terminal(100 * Q, nominal_x(Horizon));
  plant.hits = 0;
  Run mpc_run;
  mpc_run.x.push_back(s0);
  std::vector<double> solve_us;
  int failures = 0;
  for (int t = 0; t < Steps; ++t) {
    const auto start = std::chrono::steady_clock::now();
    const ctrl::Outcome step = mpc.solve(mpc_run.x.back());
    solve_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
    if (!step.ok()) ++failures;
    const U u = mpc.plan().u0();
    mpc_run.u.push_back(u(0));
    mpc_run.x.push_back(plant.step(mpc_run.x.back(), u));
    // The next window: stages t + 1 … t + Horizon.
    mpc.shift_stages();
    if (!set_stage(Horizon - 1, t + 1).ok()) return 1;
    mpc.set_terminal(100 * Q, nominal_x(t + 1 + Horizon));
  }
  mpc_run.hits = plant.hits;

  std::sort(solve_us.begin(), solve_us.end());
  std::printf(
      "closed loops on the continuous cart-pole (RK4) with end stops at |x| = %.1f m, %g s:\n",
      track, Steps * dt);
  summarize("tracking policy", tracked, goal);
  summarize("LTV MPC", mpc_run, goal);
  std::printf(
      "  LTV MPC: %d-stage horizon, %d failed steps, solve time median %.0f us, worst %.0f us\n",
      Horizon, failures, solve_us[solve_us.size() / 2], solve_us.back());

  const std::string path = dir + "/cartpole_ltv_mpc.csv";
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) {
    std::printf("cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(out,
               "t,x_plan,theta_plan,u_plan,x_tracking,theta_tracking,u_tracking,x_mpc,theta_mpc,"
               "u_mpc\n");
  for (int t = 0; t <= Steps; ++t) {
    const X& a = tracked.x[static_cast<std::size_t>(t)];
    const X& b = mpc_run.x[static_cast<std::size_t>(t)];
    const bool last = t == Steps;
    std::fprintf(out, "%.2f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t * dt,
                 nominal_x(t)(0), nominal_x(t)(1), last ? NAN : nominal_u(t)(0), a(0), a(1),
                 last ? NAN : tracked.u[static_cast<std::size_t>(t)], b(0), b(1),
                 last ? NAN : mpc_run.u[static_cast<std::size_t>(t)]);
  }
  std::fclose(out);
  std::printf("wrote %s\n", path.c_str());
  const bool reached = (mpc_run.x.back() - goal).norm() < (tracked.x.back() - goal).norm();
  return reached && mpc_run.hits == 0 ? 0 : 1;
}
