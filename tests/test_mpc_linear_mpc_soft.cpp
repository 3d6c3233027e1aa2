// Soft state constraints of LinearMpc: the exact ℓ1 penalty recovers the hard optimum (cvxopt's)
// when the hard problem is feasible, and keeps a solution (with positive slack) when a
// disturbance has pushed the state outside the box, where the hard MPC is infeasible.

#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/linear_mpc.hpp>

#include "support/mpc_float_reference.hpp"
#include "test_mpc_systems.hpp"

using ctrl::Status;
using Eigen::Vector2d;
using namespace ctrl_test;

namespace {
using SoftMpc = ctrl::LinearMpc<double, 2, 1, 20, 0, true>;

SoftMpc::Problem soft_version(const Mpc<20>::Problem& h) {
  SoftMpc::Problem s;
  s.A = h.A, s.B = h.B, s.Q = h.Q, s.R = h.R, s.Qf = h.Qf;
  s.u_min = h.u_min, s.u_max = h.u_max, s.x_min = h.x_min, s.x_max = h.x_max;
  s.soft_linear_weight = 1e3;
  s.soft_quadratic_weight = 1.0;
  return s;
}
}  // namespace

TEST_CASE("soft constraints recover the hard optimum when it exists") {
  // The hard optimum from cvxopt along its closed loop (tests/data/mpc_float_reference.txt,
  // case 2: the double integrator with Q = I, R = 0.1, Qf = 10 I, |u| ≤ 1, |x_1| ≤ 5,
  // |x_2| ≤ 1, N = 20, x0 = (4, 0); each step certified by its KKT conditions).
  const auto reference = read_mpc_float_reference(MpcFloatCase::Linear);
  REQUIRE(reference.size() == 60);
  auto hard_problem = double_integrator<20>(true);
  hard_problem.Qf = 10 * Eigen::Matrix2d::Identity();
  SoftMpc soft;
  REQUIRE(soft.setup(soft_version(hard_problem)).ok());
  Vector2d x(4, 0);
  int active = 0;
  for (std::size_t t = 0; t < reference.size(); ++t) {
    REQUIRE(soft.solve(x).status() == Status::Ok);
    CHECK(std::abs(soft.plan().u0()(0) - reference[t].u0) <= 1e-8);
    CHECK(soft.slack().lpNorm<Eigen::Infinity>() <= 1e-10);
    if (reference[t].velocity >= 1 - 1e-9) ++active;  // the box binds
    x = hard_problem.A * x + hard_problem.B * reference[t].u0;
  }
  CHECK(active > 5);
}

TEST_CASE("a disturbed state keeps a soft solution where the hard MPC is infeasible") {
  const auto hard_problem = double_integrator<20>(true);
  SoftMpc soft;
  REQUIRE(soft.setup(soft_version(hard_problem)).ok());
  // A push to velocity 1.3: the bound |v| ≤ 1 fails at x_1 whatever u_0 (|Δv| ≤ 0.1), so the
  // hard MPC has no plan (test_mpc_linear_mpc's infeasible step).
  const Vector2d pushed(0.0, 1.3);
  const ctrl::Outcome s_step = soft.solve(pushed);
  const auto& s = soft.plan();
  REQUIRE(s_step.status() == Status::Ok);
  CHECK(soft.slack()(1) == Approx(0.2).margin(1e-9));  // the least violation: 1.3 − 0.1 − 1
  CHECK(soft.slack()(0) <= 1e-10);
  CHECK(s.u0()(0) == Approx(-1.0));  // brake as hard as allowed
  // In closed loop the soft MPC brings the velocity back inside and the slack to zero.
  Vector2d x = pushed;
  for (int t = 0; t < 30; ++t) {
    soft.solve(x);
    x = hard_problem.A * x + hard_problem.B * soft.plan().u0();
  }
  CHECK(std::abs(x(1)) <= 1.0);
  CHECK(soft.slack().lpNorm<Eigen::Infinity>() <= 1e-10);
}

TEST_CASE("soft prices must be positive") {
  SoftMpc soft;
  auto p = soft_version(double_integrator<20>(true));
  p.soft_linear_weight = 0;
  CHECK(soft.setup(p).status() == Status::InvalidInput);
}

TEST_CASE("inputs at their bounds hold them exactly beside huge slacks (fuzz finding)") {
  // x₂ = 4.4e40 far outside its soft box |x₂| ≤ 0.25: the slacks are of that size, and the QP's
  // point z = J v met the active input bounds only to its rounding (u₀ = 1.9e23 was reported
  // against |u| ≤ 0.5). An input whose bound is active must equal it.
  SoftMpc::Problem p;
  p.A << 1, 0.125, 0, 1;
  p.B << 0, 0.125;
  p.Q.setIdentity();
  p.R << 0.125;
  p.Qf << -1.1875, 0, 0, 1;
  p.u_min << -0.5;
  p.u_max << 0.5;
  p.x_min << -1, -0.25;
  p.x_max << 1, 0.25;
  SoftMpc mpc;
  mpc.set_start(ctrl::MpcStart::Cold);
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(mpc.solve(Vector2d(2, 4.3559149305939546e+40)).ok());
  const auto& u = mpc.plan().inputs;
  CHECK(u.maxCoeff() <= 0.5);
  CHECK(u.minCoeff() >= -0.5);
}
