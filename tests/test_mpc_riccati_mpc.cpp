// RiccatiMpc: the interior-point path against LinearMpc's active-set solution (a second method)
// along closed loops, at a long horizon and with references, the terminal box, failures with
// their fall-backs, and allocation-free steps at a fixed and a run-time horizon.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/mpc/linear_mpc.hpp>
#include <ctrl/mpc/riccati_mpc.hpp>
#include <limits>
#include <string>

#include "support/allocation_counter.hpp"
#include "test_mpc_systems.hpp"

using ctrl::Status;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using namespace ctrl_test;

namespace {
using Riccati = ctrl::RiccatiMpc<double, 2, 1, 20>;
using DynamicRiccati = ctrl::RiccatiMpc<double, 2, 1, ctrl::Dynamic>;
using DenseDynamic = ctrl::LinearMpc<double, 2, 1, ctrl::Dynamic>;
const double inf = std::numeric_limits<double>::infinity();

// Every predicted state within the problem's box (and the terminal box) up to `slack`.
template <class Plan, class Problem>
bool within_bounds(const Plan& plan, const Problem& p, double slack) {
  for (int k = 1; k < plan.states.cols(); ++k)
    if ((plan.states.col(k).array() > p.x_max.array() + slack).any() ||
        (plan.states.col(k).array() < p.x_min.array() - slack).any())
      return false;
  return (plan.inputs.array() <= p.u_max(0) + slack).all() &&
         (plan.inputs.array() >= p.u_min(0) - slack).all();
}
}  // namespace

TEST_CASE("the interior point plans what the active-set QP plans, along closed loops") {
  for (const bool tight : {false, true}) {
    INFO("tight velocity bound: " << tight);
    const auto p = double_integrator<20>(tight);
    DenseDynamic dense;
    Riccati riccati;
    REQUIRE(dense.setup(to_dynamic<DenseDynamic::Problem>(p)).ok());
    REQUIRE(riccati.setup(p).ok());
    Vector2d x(4, 0);
    int active = 0;
    for (int t = 0; t < 50; ++t) {
      REQUIRE(dense.solve(x).ok());
      const ctrl::Outcome step = riccati.solve(x);
      REQUIRE(step.ok());
      // The interior point stops at a relative KKT residual of 1e-10: its inputs agree with the
      // active-set solution to about the square root of that near an active bound.
      CHECK((riccati.plan().inputs - dense.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-6);
      CHECK(riccati.plan().cost == Approx(dense.plan().cost).epsilon(1e-8).margin(1e-10));
      CHECK(within_bounds(riccati.plan(), p, 1e-8));
      CHECK(riccati.plan().iterations <= 20);
      if (dense.qp().active_count() > 0) ++active;
      x = p.A * x + p.B * riccati.plan().u0();
    }
    CHECK(active > 5);  // the constraints shaped the plans
    CHECK(x.norm() < 0.5);
  }
}

TEST_CASE("a long horizon at run time, and references, as the active-set QP") {
  DenseDynamic::Problem d = to_dynamic<DenseDynamic::Problem>(double_integrator<20>(true));
  d.horizon = 200;
  DenseDynamic dense;
  DynamicRiccati riccati;
  REQUIRE(dense.setup(d).ok());
  REQUIRE(riccati.setup(d).ok());
  REQUIRE(dense.solve(Vector2d(4, 0)).ok());
  REQUIRE(riccati.solve(Vector2d(4, 0)).ok());
  CHECK((riccati.plan().inputs - dense.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-6);
  CHECK(riccati.plan().cost == Approx(dense.plan().cost).epsilon(1e-8));
  CHECK(dense.qp().active_count() > 10);
  // A setpoint x_ref = (2, 0), u_ref = 0, and a terminal box of radius 0.1 around it, 5 m
  // away at |v| ≤ 1: reachable in the 8 s of the horizon.
  d.horizon = 80;
  d.terminal_radius = 0.1;
  REQUIRE(dense.setup(d).ok());
  REQUIRE(riccati.setup(d).ok());
  const Vector2d target(2, 0);
  REQUIRE(dense.set_reference(target, Eigen::VectorXd::Zero(1)).ok());
  REQUIRE(riccati.set_reference(target, Eigen::VectorXd::Zero(1)).ok());
  const Vector2d x0(-3, 0.5);
  REQUIRE(dense.solve(x0).ok());
  REQUIRE(riccati.solve(x0).ok());
  CHECK((riccati.plan().inputs - dense.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-6);
  CHECK(riccati.plan().cost == Approx(dense.plan().cost).epsilon(1e-8));
  CHECK((riccati.plan().states.col(80) - target).lpNorm<Eigen::Infinity>() <= 0.1 + 1e-8);
}

TEST_CASE("a binding terminal box") {
  Matrix2d A;
  A << 1, 1, 0, 1;
  const Matrix2d P = dare_by_iteration(A, Vector2d(0, 1), Matrix2d::Identity(), 10.0);
  const DenseDynamic::Problem p = to_dynamic<DenseDynamic::Problem>(exercise<6>(P, 0.25));
  DenseDynamic dense;
  DynamicRiccati riccati;
  REQUIRE(dense.setup(p).ok());
  REQUIRE(riccati.setup(p).ok());
  REQUIRE(dense.solve(Vector2d(-5.5, 3)).ok());
  REQUIRE(riccati.solve(Vector2d(-5.5, 3)).ok());
  CHECK(riccati.plan().states.col(6).lpNorm<Eigen::Infinity>() == Approx(0.25).margin(1e-7));
  CHECK((riccati.plan().inputs - dense.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-6);
}

TEST_CASE("interior-point failures, and the fall-back") {
  const auto message = [](const ctrl::Outcome& o) { return std::string(o.message()); };
  Riccati mpc;
  CHECK(message(mpc.solve(Vector2d::Zero())) == "setup has not succeeded");
  auto p = double_integrator<20>(true);
  auto bad = p;
  bad.terminal_radius = 0;
  CHECK(message(mpc.setup(bad)) == "the Riccati path needs a terminal radius r_N > 0");
  bad = p;
  bad.horizon = 19;
  CHECK(message(mpc.setup(bad)) == "the horizon must be N");
  bad = p;
  bad.R << -0.1;
  CHECK(mpc.setup(bad).status() == Status::NotConvex);
  bad = p;
  bad.Q << 1, 0, 0, -1;
  CHECK(mpc.setup(bad).status() == Status::NotConvex);
  bad = p;
  bad.x_min(0) = std::nan("");
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  REQUIRE(mpc.setup(p).ok());
  CHECK(mpc.solve(Vector2d(std::nan(""), 0)).status() == Status::InvalidInput);
  CHECK(message(mpc.set_reference(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1))) ==
        "x_ref must be an Nx-vector or Nx by N + 1");
  // A first state the velocity box cannot hold (|v| ≤ 1 from v = 3 with |u| ≤ 1): the iterates
  // diverge; before any plan the fall-back holds the reference input clamped (0).
  const ctrl::Outcome far = mpc.solve(Vector2d(0, 3));
  CHECK(far.status() == Status::NumericalFailure);
  CHECK(message(far).find("diverge") != std::string::npos);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.isZero(0));
  REQUIRE(mpc.solve(Vector2d(4, 0)).ok());
  const double second = mpc.plan().inputs(0, 1);
  CHECK(mpc.solve(Vector2d(0, 3)).status() == Status::NumericalFailure);
  CHECK(mpc.plan().inputs(0, 0) == second);  // the previous plan, shifted
  mpc.options().max_iterations = 1;
  CHECK(mpc.solve(Vector2d(4, 0)).status() == Status::MaxIterations);
  mpc.options().max_iterations = 60;
  CHECK(mpc.solve(Vector2d(4, 0)).ok());
}

TEST_CASE("an interior-point step allocates nothing, at a fixed and a run-time horizon") {
  const auto p = double_integrator<20>(true);
  Riccati fixed;
  DynamicRiccati dynamic;
  const DenseDynamic::Problem d = to_dynamic<DenseDynamic::Problem>(p);
  REQUIRE(fixed.setup(p).ok());
  REQUIRE(dynamic.setup(d).ok());
  Vector2d x(4, 0);
  bool ok = true;
  const long allocations = ctrl_test::count_allocations([&] {
    for (int t = 0; t < 30; ++t) {
      ok = ok && fixed.solve(x).ok() && dynamic.solve(x).ok();
      ok = ok && (fixed.plan().inputs - dynamic.plan().inputs).cwiseAbs().maxCoeff() <= 1e-12;
      x = p.A * x + p.B * fixed.plan().u0();
    }
  });
  CHECK(allocations == 0);
  CHECK(ok);
  static_cast<void>(inf);
}
