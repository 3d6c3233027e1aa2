// LinearMpc and its dense QP in single precision: a double integrator whose velocity bound is
// active over several steps, solved in float against cvxopt's closed loop
// (tests/data/mpc_float_reference.txt, from make_mpc_float_reference.py).
//
// What float reaches: a QP with a fixed active set moves its solution by at most about
// κ(H) ε relative to its size under relative perturbations ε of its data, κ(H) the condition
// number of the condensed Hessian H = 2(ΓᵀQ̄Γ + R̄) of eq. 3.55. With 16 roundings per entry and
// the errors of k earlier steps carried by a contracting closed loop, the applied inputs agree
// with exact ones to 16 (k + 1) κ(H) ε_float max(1, ‖x0‖∞); measured (κ(H) = 68, 60 steps),
// they agree to 2.6e-4 of that bound.

#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>

#include "support/mpc_float_reference.hpp"

namespace {

constexpr int N = 20;
constexpr int steps = 60;

using Mpc = ctrl::LinearMpc<float, 2, 1, N>;

// x = (position, velocity), dt = 0.1, in double, the plant of the reference loop.
const Eigen::Matrix2d A = (Eigen::Matrix2d() << 1, 0.1, 0, 1).finished();
const Eigen::Vector2d B(0.005, 0.1);

// Its float MPC problem: Q = I, R = 0.1, Qf = 10 I, |u| ≤ 1, |x_1| ≤ 5, |x_2| ≤ 1; from
// x0 = (4, 0) the unconstrained plan exceeds the velocity bound.
Mpc::Problem problem() {
  Mpc::Problem p;
  p.A = A.cast<float>();
  p.B = B.cast<float>();
  p.Q.setIdentity();
  p.R << 0.1f;
  p.Qf = 10 * p.Q;
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -5, -1;
  p.x_max << 5, 1;
  return p;
}

}  // namespace

TEST_CASE("the QP's primal tolerance is max(1e-10, 64 eps) for each scalar") {
  CHECK(ctrl::QpOptions<double>{}.primal_tolerance == 1e-10);
  CHECK(ctrl::QpOptions<float>{}.primal_tolerance == 64 * std::numeric_limits<float>::epsilon());
}

TEST_CASE("float LinearMpc with an active state bound follows cvxopt's closed loop") {
  const auto reference = ctrl_test::read_mpc_float_reference(ctrl_test::MpcFloatCase::Linear);
  REQUIRE(reference.size() == static_cast<std::size_t>(steps));
  Mpc mpc;
  REQUIRE(mpc.setup(problem()).ok());
  const double kappa = reference[0].kappa;  // the same at every step (an LTI problem)
  const double eps = std::numeric_limits<float>::epsilon();
  Eigen::Vector2d x(4, 0);
  Eigen::Vector2f xf(4, 0);
  bool bound_active = false;
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    // Before the fix, a row at its bound in float looked violated forever: MaxIterations at
    // every step.
    const ctrl::Outcome out = mpc.solve(xf);
    INFO("step " << k << ": " << out.message());
    REQUIRE(out.ok());
    bound_active = bound_active || reference[k].velocity >= 1 - 1e-9;
    const double u = reference[k].u0, uf = mpc.plan().u0()(0);
    const double tolerance = 16.0 * (k + 1) * kappa * eps * 4.0;  // max(1, ‖x0‖∞) = 4
    CHECK(std::abs(uf - u) <= tolerance);
    worst = std::max(worst, std::abs(uf - u) / tolerance);
    // The float plan meets the velocity bound to float's primal tolerance.
    CHECK(mpc.plan().states.row(1).cwiseAbs().maxCoeff() <=
          1 + 8 * ctrl::QpOptions<float>{}.primal_tolerance);
    x = A * x + B * u;
    xf = mpc.problem().A * xf + mpc.problem().B * mpc.plan().u0();
  }
  CHECK(bound_active);  // the case exercises an active state row
  INFO("κ(H) = " << kappa << ", worst |u_float − u_cvxopt| / tolerance = " << worst);
  CHECK((xf.cast<double>() - x).cwiseAbs().maxCoeff() <= 16.0 * steps * kappa * eps * 4.0);
  CHECK(xf.norm() < 0.5);  // the float loop settles
}
