// Cart-pole swing-up by iLQR and DDP (exercise 3 of section 3.6): plan on the Euler-discretized
// model, then run the plan open loop and closed loop (eq. 3.48) on the continuous cart-pole
// integrated by RK4, without and with the control limit |u| <= 50.
//
// Usage: cartpole_swingup [output_dir]   (writes cartpole_swingup_<case>.csv there)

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
  double limit;  // |u| <= limit, infinity for none
};

bool run(const Case& c, const std::string& dir) {
  const ctrl::models::CartPole plant;
  const auto f = ctrl::discretize(plant, dt, ctrl::Integrator::Euler);
  const X goal(0.0, M_PI, 0.0, 0.0);
  const X s0 = X::Zero();
  const ctrl::QuadraticCost<double, 4, 1> cost(X(10, 10, 2, 2).asDiagonal().toDenseMatrix(),
                                               ctrl::Matrix<double, 1, 1>::Constant(0.01),
                                               100 * ctrl::Matrix<double, 4, 4>::Identity(), goal);
  ctrl::IlqrOptions<double> options;
  options.second_order = c.second_order;
  Solver solver(N, options);
  if (std::isfinite(c.limit)) solver.set_input_bounds(U(-c.limit), U(c.limit));
  const auto result = solver.solve(f, cost, s0);
  std::printf("%s: %s (%s) after %d iterations, cost %.6g\n", c.name,
              ctrl::to_string(result.status()), result.message(), result->iterations, result->cost);
  if (!result.ok()) return false;
  const X& sN = solver.x_bar(N);
  double peak = 0;
  for (const auto& u : solver.inputs())
    peak = std::max(peak, std::abs(u(0)));
  std::printf("  planned final state (%.4f, %.4f, %.4f, %.4f), max |u| %.2f\n", sN(0), sN(1), sN(2),
              sN(3), peak);

  const auto policy = solver.policy(dt);
  const double t_final = N * dt;
  const auto open = ctrl::simulate(
      plant, [&](double t, const X&) { return policy.nominal_input(t); }, s0, t_final, dt);
  const auto closed = ctrl::simulate(plant, policy, s0, t_final, dt);
  if (!open.ok() || !closed.ok()) {
    std::printf("  simulation failed: %s %s\n", open.message(), closed.message());
    return false;
  }
  std::printf(
      "  on the continuous cart-pole (RK4): final distance to the goal open loop %.3f, "
      "closed loop %.4f\n",
      (open->x.back() - goal).norm(), (closed->x.back() - goal).norm());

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
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const double inf = INFINITY;
  bool ok = true;
  for (const Case& c :
       {Case{"ilqr", false, inf}, Case{"ddp", true, inf}, Case{"ilqr_limited", false, 50.0}})
    ok = run(c, dir) && ok;
  return ok ? 0 : 1;
}
