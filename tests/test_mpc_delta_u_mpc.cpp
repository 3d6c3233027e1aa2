// DeltaUMpc (eqs. 3.58–3.61): offset-free tracking of a constant reference against the steady
// state in closed form, optimality of the condensed plan against a direct simulation of the
// cost, constraints on u and δu in closed loop, and an allocation-free step.

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/mpc/delta_u_mpc.hpp>
#include <limits>
#include <random>

#include "support/allocation_counter.hpp"

using ctrl::Status;
using Eigen::Matrix2d;
using Eigen::Vector2d;

namespace {

using Mpc = ctrl::DeltaUMpc<double, 2, 1, 1, 15>;
const double inf = std::numeric_limits<double>::infinity();

// A lightly damped plant with output y = x1 (position of a damped mass, dt = 0.1).
Mpc::Problem plant() {
  Mpc::Problem p;
  p.A << 1, 0.1, -0.05, 0.95;
  p.B << 0.005, 0.1;
  p.C << 1, 0;
  p.Qy << 10;
  p.R << 0.1;
  return p;
}

// The cost of eq. 3.61 of an increment sequence, by simulating x_{k+1} = A x_k + B u_k.
double simulated_cost(const Mpc::Problem& p, const Vector2d& x0, double u_prev, double r,
                      const Eigen::Matrix<double, 15, 1>& du) {
  Vector2d x = x0;
  double u = u_prev, cost = 0;
  for (int k = 0; k < 15; ++k) {
    u += du(k);
    x = p.A * x + p.B * u;
    const double e = (p.C * x)(0) - r;
    cost += p.Qy(0) * e * e + p.R(0) * du(k) * du(k);
  }
  return cost;
}

}  // namespace

TEST_CASE("the condensed plan minimizes the simulated cost of eq. 3.61") {
  const Mpc::Problem p = plant();
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  const Vector2d x0(0.2, -0.1);
  const auto& plan =
      mpc.solve(x0, Eigen::Matrix<double, 1, 1>(0.3), Eigen::Matrix<double, 1, 1>(1.0));
  REQUIRE(plan.status == Status::Optimal);
  Eigen::Matrix<double, 15, 1> du;
  double before = 0.3;
  for (int k = 0; k < 15; ++k)
    du(k) = plan.inputs(0, k) - before, before = plan.inputs(0, k);
  const double best = simulated_cost(p, x0, 0.3, 1.0, du);
  CHECK(plan.cost == Approx(best).epsilon(1e-12));
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {  // every perturbation costs more: ½ dᵀHd > 0
    Eigen::Matrix<double, 15, 1> d;
    for (int k = 0; k < 15; ++k)
      d(k) = 1e-3 * normal(rng);
    const double plus = simulated_cost(p, x0, 0.3, 1.0, du + d);
    const double minus = simulated_cost(p, x0, 0.3, 1.0, du - d);
    CHECK(plus > best);
    CHECK(minus > best);
    CHECK(std::abs(plus - minus) <= 1e-9 * best);  // the gradient vanishes at the optimum
  }
}

TEST_CASE("tracking a constant reference is offset-free") {
  Mpc::Problem p = plant();
  p.u_min << -2;
  p.u_max << 2;
  p.du_min << -0.2;
  p.du_max << 0.2;
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  const double r = 0.8;
  // Steady state in closed form: x = A x + B u, C x = r.
  Eigen::Matrix3d M;
  M << Matrix2d::Identity() - p.A, -p.B, p.C, 0;
  const Eigen::Vector3d steady = M.fullPivLu().solve(Eigen::Vector3d(0, 0, r));
  Vector2d x(0, 0);
  Eigen::Matrix<double, 1, 1> u(0.0);
  double max_du = 0, max_u = 0;
  for (int t = 0; t < 300; ++t) {
    const auto& plan = mpc.solve(x, u, Eigen::Matrix<double, 1, 1>(r));
    REQUIRE(plan.status == Status::Optimal);
    max_du = std::max(max_du, std::abs(plan.u0()(0) - u(0)));
    u = plan.u0();
    max_u = std::max(max_u, std::abs(u(0)));
    x = p.A * x + p.B * u;
  }
  CHECK((p.C * x)(0) == Approx(r).margin(1e-9));
  CHECK(u(0) == Approx(steady(2)).margin(1e-9));
  CHECK(x(1) == Approx(steady(1)).margin(1e-9));
  CHECK(max_du <= 0.2 + 1e-12);
  CHECK(max_du >= 0.2 - 1e-9);  // the increment bound was active at the start
  CHECK(max_u <= 2 + 1e-12);
}

TEST_CASE("a trajectory reference and a state bound") {
  Mpc::Problem p = plant();
  p.x_max << inf, 0.5;  // velocity at most 0.5
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  Mpc::Reference ramp;
  for (int k = 0; k < 15; ++k)
    ramp(0, k) = 2.0 + 0.01 * (k + 1);
  const auto& plan = mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(0.0), ramp);
  REQUIRE(plan.status == Status::Optimal);
  CHECK(plan.states.row(1).maxCoeff() <= 0.5 + 1e-9);
  CHECK(plan.states.row(1).maxCoeff() >= 0.5 - 1e-9);  // the bound binds while chasing the ramp
}

TEST_CASE("delta-u failures: invalid data and an infeasible step fall back") {
  Mpc mpc;
  CHECK(
      mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(1.0))
          .status == Status::InvalidInput);
  Mpc::Problem p = plant();
  Mpc::Problem bad = p;
  bad.du_min << 1;
  bad.du_max << -1;
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.C(0, 1) = inf;
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.R << -1;
  CHECK(mpc.setup(bad).status() == Status::NotConvex);
  p.u_min << -1;
  p.u_max << 1;
  p.du_min << -0.1;
  p.du_max << 0.1;
  REQUIRE(mpc.setup(p).ok());
  // u_prev = 3 lies outside |u| ≤ 1 and |δu| ≤ 0.1 cannot bring it back in one step.
  const auto& plan =
      mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(3.0), Eigen::Matrix<double, 1, 1>(0.0));
  CHECK(plan.status == Status::Infeasible);
  CHECK(plan.fallback);
  CHECK(plan.u0()(0) == 3.0);  // no plan yet: hold the last input
}

TEST_CASE("a delta-u step allocates nothing") {
  Mpc::Problem p = plant();
  p.du_min << -0.2;
  p.du_max << 0.2;
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  Vector2d x(0, 0);
  Eigen::Matrix<double, 1, 1> u(0.0), r(1.0);
  bool ok = true;
  const long allocations = ctrl_test::count_allocations([&] {
    for (int t = 0; t < 40; ++t) {
      u = mpc.solve(x, u, r).u0();
      ok = ok && mpc.plan().status == Status::Optimal;
      x = p.A * x + p.B * u;
    }
  });
  CHECK(allocations == 0);
  CHECK(ok);
}
