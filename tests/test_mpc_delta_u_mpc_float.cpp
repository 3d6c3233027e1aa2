// DeltaUMpc in single precision: the damped mass of test_mpc_delta_u_mpc.cpp tracking a constant
// reference from rest with its increment bound active at the start and a velocity bound active
// on the way, solved in float against cvxopt's closed loop (tests/data/mpc_float_reference.txt,
// from make_mpc_float_reference.py), allocation-free; a negative R and an unreachable input box
// give double's statuses.
//
// What float reaches (the bound of test_mpc_linear_mpc_float.cpp): a QP with a fixed active set
// moves its solution by at most about κ(H) ε relative to its size under relative perturbations ε
// of its data, κ(H) the condition number of the condensed Hessian H = 2(Γ_δᵀC̄ᵀQ̄_yC̄Γ_δ + R̄);
// with 16 roundings per entry and the errors of k earlier steps carried by a contracting closed
// loop, the applied inputs agree with exact ones to 16 (k + 1) κ(H) ε_float, the data's scale
// being 1. Measured (κ(H) = 965, 150 steps): the inputs agree to 0.25 κ(H) ε (2.8e-5), the
// final states to 0.014 κ(H) ε; the float loop is offset-free to 8.5e-7 (7 ε); the float plans
// meet the increment bound to 7.6e-7 and the velocity bound to 1.4e-6, inside the float QP's
// acceptance (primal_tolerance = 64 ε along a row normal).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/delta_u_mpc.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "support/mpc_float_reference.hpp"

namespace {

constexpr int N = 15;
constexpr int steps = 150;

using Mpc = ctrl::DeltaUMpc<float, 2, 1, 1, N>;

// The damped mass of test_mpc_delta_u_mpc.cpp (dt = 0.1, y = x1) in double, the plant of the
// reference loop.
const Eigen::Matrix2d A = (Eigen::Matrix2d() << 1, 0.1, -0.05, 0.95).finished();
const Eigen::Vector2d B(0.005, 0.1);

// Its float MPC problem (Qy = 10, R = 0.1) with |u| ≤ 2, |δu| ≤ 0.2 and the velocity at most 0.3.
Mpc::Problem problem() {
  Mpc::Problem p;
  p.A = A.cast<float>();
  p.B = B.cast<float>();
  p.C << 1, 0;
  p.Qy << 10;
  p.R << 0.1f;
  p.u_min << -2;
  p.u_max << 2;
  p.du_min << -0.2f;
  p.du_max << 0.2f;
  p.x_max << std::numeric_limits<float>::infinity(), 0.3f;
  return p;
}

}  // namespace

TEST_CASE("float DeltaUMpc with active increment and state bounds follows cvxopt's closed loop") {
  const auto reference = ctrl_test::read_mpc_float_reference(ctrl_test::MpcFloatCase::DeltaU);
  REQUIRE(reference.size() == static_cast<std::size_t>(steps));
  Mpc mpc;
  REQUIRE(mpc.setup(problem()).ok());
  const double kappa = reference[0].kappa;  // the same at every step (an LTI problem)
  const double eps = std::numeric_limits<float>::epsilon();
  const double tolerance_f = 64 * eps;  // the float QP's documented primal_tolerance
  const double r = 0.8;  // the scale max(1, ‖x0‖∞, |u₋₁|, |r|) of the data is 1
  Eigen::Vector2d x(0, 0);
  Eigen::Vector2f xf(0, 0);
  double u = 0;
  Eigen::Matrix<float, 1, 1> uf(0.0f);
  const Eigen::Matrix<float, 1, 1> ref_f(static_cast<float>(r));
  double worst = 0;
  bool increment_active = false, velocity_active = false;
  long allocations = 0;
  for (int k = 0; k < steps; ++k) {
    ctrl::Outcome out;
    allocations += ctrl_test::count_allocations([&] { out = mpc.solve(xf, uf, ref_f); });
    INFO("step " << k << ": " << out.message());
    REQUIRE(out.ok());
    const double u0 = reference[k].u0, velocity = reference[k].velocity;
    increment_active = increment_active || std::abs(u0 - u) >= 0.2 - 1e-9;
    velocity_active = velocity_active || velocity >= 0.3 - 1e-9;
    // The applied inputs agree to the κ(H) ε bound of the file comment.
    const double uf0 = mpc.plan().u0()(0);
    const double tolerance = 16.0 * (k + 1) * kappa * eps;
    CHECK(std::abs(uf0 - u0) <= tolerance);
    worst = std::max(worst, std::abs(uf0 - u0) / (kappa * eps));
    // The float plan meets its boxes to the float QP's acceptance: primal_tolerance along the
    // unit normal of a condensed row (times its norm for a velocity row), and the rounding of
    // u₋₁ + δu₀ (ε |u|, |u| ≤ 2) for the increment.
    CHECK(std::abs(uf0 - double(uf(0))) <= 0.2 + tolerance_f * 0.2 + 2 * eps);
    CHECK(mpc.plan().inputs.cwiseAbs().maxCoeff() <= 2 + tolerance_f * 2);
    CHECK(mpc.plan().states.row(1).maxCoeff() <=
          0.3 + tolerance_f * std::max(1.0, reference[k].row_norm));
    u = u0;
    uf = mpc.plan().u0();
    x = A * x + B * u;
    xf = mpc.problem().A * xf + mpc.problem().B * uf;
  }
  INFO("κ(H) = " << kappa << ", worst |u_float − u_cvxopt| = " << worst << " κ(H) ε");
  CHECK(allocations == 0);
  CHECK(increment_active);  // the case exercises the increment bound
  CHECK(velocity_active);   // and a state row
  CHECK((xf.cast<double>() - x).cwiseAbs().maxCoeff() <= 16.0 * steps * kappa * eps);
  // Offset-free in float: once settled, the output meets the reference to the error of one
  // step's solve (the settled loop has forgotten the earlier ones).
  CHECK(std::abs(double(xf(0)) - r) <= 16.0 * kappa * eps);
}

TEST_CASE("float DeltaUMpc failures are those of double") {
  Mpc mpc;
  auto p = problem();
  p.R << -1.0f;
  CHECK(mpc.setup(p).status() == ctrl::Status::NotConvex);
  p = problem();
  p.u_min << -1.0f;
  p.u_max << 1.0f;
  p.du_min << -0.1f;
  p.du_max << 0.1f;
  REQUIRE(mpc.setup(p).ok());
  // u₋₁ = 3 lies outside |u| ≤ 1, and |δu| ≤ 0.1 cannot bring it back in one step.
  const Eigen::Matrix<float, 1, 1> held(3.0f), zero(0.0f);
  CHECK(mpc.solve(Eigen::Vector2f::Zero(), held, zero).status() == ctrl::Status::Infeasible);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().u0()(0) == 3.0f);  // no plan yet: the last input held
}
