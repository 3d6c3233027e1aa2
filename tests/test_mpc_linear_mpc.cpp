// LinearMpc: condensing against the finite-horizon Riccati recursion, the LQR gain with the
// DARE terminal cost, hard constraints in closed loop, terminal sets, fallback, warm starts,
// allocation-free steps, run-time sizes against fixed ones, and references against deviation
// coordinates and an independent condensation.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>
#include <string>
#include <vector>

#include "support/allocation_counter.hpp"
#include "test_mpc_systems.hpp"

using ctrl::MpcStart;
using ctrl::Status;
using Eigen::Matrix2d;
using Eigen::Vector2d;

using namespace ctrl_test;

namespace {
const double inf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("condensing matches the finite-horizon Riccati recursion without constraints") {
  // Unconstrained, the MPC's u_0 is −K_0 x with K_0 from eqs. 3.19–3.20 and P_N = Qf.
  auto p = double_integrator<6>(false);
  p.u_min << -inf;
  p.u_max << inf;
  p.x_min.setConstant(-inf);
  p.x_max.setConstant(inf);
  p.Qf << 3, 0.5, 0.5, 2;
  Mpc<6> mpc;
  REQUIRE(mpc.setup(p).ok());
  Matrix2d P = p.Qf;
  for (int k = 0; k < 5; ++k)
    P = riccati_step(p.A, p.B, p.Q, p.R(0), P);
  const Eigen::RowVector2d K0 = gain(p.A, p.B, p.R(0), P);
  const Matrix2d P0 = riccati_step(p.A, p.B, p.Q, p.R(0), P);
  for (const Vector2d& x : {Vector2d(1, 0), Vector2d(-2, 3), Vector2d(0.3, -0.7)}) {
    const ctrl::Outcome plan_step = mpc.solve(x);
    const auto& plan = mpc.plan();
    REQUIRE(plan_step.status() == Status::Ok);
    CHECK(plan.u0()(0) == Approx(-(K0 * x)(0)).epsilon(1e-10).margin(1e-12));
    // The optimal cost in the ½-weighted convention: ½ x₀ᵀP₀x₀ (half of the book's xᵀP₀x).
    CHECK(plan.cost == Approx(0.5 * x.dot(P0 * x)).epsilon(1e-10));
    CHECK(plan.states.col(0) == x);
  }
}

TEST_CASE("unconstrained MPC with the DARE terminal cost applies the LQR gain") {
  // Qf is P of eq. 3.22 by the fixed-point iteration of eq. 3.19 (test_lqr_finite_horizon_are
  // checks dare against it), so every stage's gain is K of eq. 3.20 at P, u = −Kx.
  auto p = double_integrator<20>(false);
  p.u_min << -inf;
  p.u_max << inf;
  p.x_min.setConstant(-inf);
  p.x_max.setConstant(inf);
  Mpc<20> mpc;
  REQUIRE(mpc.setup(p).ok());
  const Eigen::RowVector2d K = gain(p.A, p.B, p.R(0), p.Qf);
  for (const Vector2d& x : {Vector2d(4, 0), Vector2d(-1, 2), Vector2d(0.01, 0.02)}) {
    const ctrl::Outcome plan_step = mpc.solve(x);
    const auto& plan = mpc.plan();
    REQUIRE(plan_step.status() == Status::Ok);
    CHECK(plan.u0()(0) == Approx(-K.dot(x)).epsilon(1e-9).margin(1e-12));
    for (int k = 0; k < 20; ++k)  // every predicted input is the LQR one
      CHECK(plan.inputs(0, k) == Approx(-K.dot(plan.states.col(k))).epsilon(1e-8).margin(1e-11));
  }
}

TEST_CASE("the constrained double integrator's closed loop respects every hard constraint") {
  for (const bool tight : {false, true}) {
    INFO("tight velocity bound: " << tight);
    Mpc<20> mpc;
    const auto p = double_integrator<20>(tight);
    REQUIRE(mpc.setup(p).ok());
    Mpc<20> cold;
    REQUIRE(cold.setup(p).ok());
    cold.set_start(MpcStart::Cold);
    Vector2d x(4, 0);
    int active_velocity = 0;
    for (int t = 0; t < 50; ++t) {
      const ctrl::Outcome plan_step = mpc.solve(x);
      const auto& plan = mpc.plan();
      REQUIRE(plan_step.status() == Status::Ok);
      const ctrl::Outcome reference_step = cold.solve(x);
      const auto& reference = cold.plan();
      REQUIRE(reference_step.status() == Status::Ok);
      CHECK((plan.inputs - reference.inputs).lpNorm<Eigen::Infinity>() <= 1e-9);
      for (int k = 0; k <= 20; ++k) {
        CHECK((plan.states.col(k).array() <= p.x_max.array() + 1e-9).all());
        CHECK((plan.states.col(k).array() >= p.x_min.array() - 1e-9).all());
        if (k < 20) CHECK(std::abs(plan.inputs(0, k)) <= 1 + 1e-12);
      }
      if (std::abs(std::abs(x(1)) - 1) < 1e-6) ++active_velocity;
      x = p.A * x + p.B * plan.u0();
    }
    CHECK(x.norm() < 0.5);                  // from ‖x_0‖ = 4, on its way to the origin
    if (tight) CHECK(active_velocity > 5);  // the velocity bound was active in closed loop
  }
}

TEST_CASE("warm and shifted starts give the cold plans with fewer iterations") {
  const auto p = double_integrator<20>(true);
  int total[3] = {0, 0, 0};
  const MpcStart starts[3] = {MpcStart::Cold, MpcStart::Warm, MpcStart::Shifted};
  std::vector<double> u[3];
  for (int s = 0; s < 3; ++s) {
    Mpc<20> mpc;
    REQUIRE(mpc.setup(p).ok());
    mpc.set_start(starts[s]);
    Vector2d x(4, 0);
    for (int t = 0; t < 50; ++t) {
      const ctrl::Outcome plan_step = mpc.solve(x);
      const auto& plan = mpc.plan();
      REQUIRE(plan_step.status() == Status::Ok);
      total[s] += plan.iterations;
      u[s].push_back(plan.u0()(0));
      x = p.A * x + p.B * plan.u0();
    }
  }
  for (int t = 0; t < 50; ++t) {
    CHECK(u[1][t] == Approx(u[0][t]).margin(1e-9));
    CHECK(u[2][t] == Approx(u[0][t]).margin(1e-9));
  }
  CHECK(total[1] < total[0]);
  CHECK(total[2] < total[0]);
}

TEST_CASE("terminal sets: x_N = 0 and a box") {
  Matrix2d A;
  A << 1, 1, 0, 1;
  const Matrix2d P = dare_by_iteration(A, Vector2d(0, 1), Matrix2d::Identity(), 10.0);
  Mpc<6> mpc;
  REQUIRE(mpc.setup(exercise<6>(P, 0.0)).ok());
  const ctrl::Outcome plan_step = mpc.solve(Vector2d(-5.5, 3));
  const auto& plan = mpc.plan();
  REQUIRE(plan_step.status() == Status::Ok);
  CHECK(plan.states.col(6).norm() <= 1e-10);
  const double equality_cost = plan.cost;  // plan refers to the controller's own plan
  REQUIRE(mpc.setup(exercise<6>(P, 0.25)).ok());
  const ctrl::Outcome box_step = mpc.solve(Vector2d(-5.5, 3));
  const auto& box = mpc.plan();
  REQUIRE(box_step.status() == Status::Ok);
  CHECK(box.states.col(6).lpNorm<Eigen::Infinity>() <= 0.25 + 1e-10);
  CHECK(box.states.col(6).lpNorm<Eigen::Infinity>() >= 0.25 - 1e-10);  // the bound is active
  CHECK(box.cost < equality_cost);  // a larger terminal set, a lower optimal cost
}

TEST_CASE("an infeasible step reports its status and falls back to the shifted plan") {
  Matrix2d A;
  A << 1, 1, 0, 1;
  Mpc<6> mpc;
  REQUIRE(mpc.setup(exercise<6>(Matrix2d::Identity(), 0.0)).ok());
  // First step with no plan yet: x_N = 0 unreachable from far away.
  const ctrl::Outcome first_step = mpc.solve(Vector2d(-5.9, 5));
  const auto& first = mpc.plan();
  CHECK(first_step.status() == Status::Infeasible);
  CHECK(first.fallback);
  CHECK(first.u0()(0) == 0.0);  // the input nearest to zero in the box
  const ctrl::Outcome good_step = mpc.solve(Vector2d(-5.5, 3));
  const auto& good = mpc.plan();
  REQUIRE(good_step.status() == Status::Ok);
  const Eigen::Matrix<double, 1, 6> previous = good.inputs;
  const ctrl::Outcome bad_step = mpc.solve(Vector2d(-5.9, 5));
  const auto& bad = mpc.plan();
  CHECK(bad_step.status() == Status::Infeasible);
  CHECK(bad.fallback);
  CHECK(std::string(bad_step.message()).size() > 0);
  for (int k = 0; k < 5; ++k)
    CHECK(bad.inputs(0, k) == previous(0, k + 1));
  CHECK(bad.inputs(0, 5) == previous(0, 5));
  CHECK(bad.states.col(0) == Vector2d(-5.9, 5));
  CHECK(bad.states.col(1) == A * Vector2d(-5.9, 5) + Vector2d(0, 1) * bad.inputs(0, 0));
  // And the next feasible step is solved normally again.
  CHECK(mpc.solve(Vector2d(-5.5, 3)).status() == Status::Ok);
}

TEST_CASE("polyhedral rows: G u_k ≤ h acts as an input bound") {
  DynamicMpc::Problem p(2, 1, 6, 1);
  const auto base = double_integrator<6>(false);
  p.A = base.A, p.B = base.B, p.Q = base.Q, p.R = base.R, p.Qf = base.Qf;
  p.G << 1;
  p.h << 0.3;
  DynamicMpc poly;
  REQUIRE(poly.setup(p).ok());
  Mpc<6> boxed;
  auto q = base;
  q.u_max << 0.3;
  q.u_min << -inf;
  q.x_min.setConstant(-inf);
  q.x_max.setConstant(inf);
  REQUIRE(boxed.setup(q).ok());
  const Vector2d x(-3, 0);
  const ctrl::Outcome a_step = poly.solve(x);
  const auto& a = poly.plan();
  const ctrl::Outcome b_step = boxed.solve(x);
  const auto& b = boxed.plan();
  REQUIRE(a_step.status() == Status::Ok);
  REQUIRE(b_step.status() == Status::Ok);
  CHECK((a.inputs - b.inputs).lpNorm<Eigen::Infinity>() <= 1e-10);
  CHECK(a.inputs.maxCoeff() == Approx(0.3));
  // A state row x1 + x2 ≤ 0.5 on k = 1 … N−1 holds in the prediction.
  p.G << 0;
  p.F << 1, 1;
  p.h << 0.5;
  REQUIRE(poly.setup(p).ok());
  const ctrl::Outcome c_step = poly.solve(x);
  const auto& c = poly.plan();
  REQUIRE(c_step.status() == Status::Ok);
  for (int k = 1; k < 6; ++k)
    CHECK(c.states(0, k) + c.states(1, k) <= 0.5 + 1e-9);
}

TEST_CASE("setup and step failures") {
  Mpc<6> mpc;
  CHECK(mpc.solve(Vector2d(1, 1)).status() == Status::InvalidInput);  // before setup
  auto p = exercise<6>(Matrix2d::Identity(), inf);
  auto bad = p;
  bad.A(0, 0) = std::nan("");
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.Q(0, 1) = 0.5;
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.x_min(0) = 2;
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.u_max(0) = std::nan("");
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.terminal_radius = -1;
  CHECK(mpc.setup(bad).status() == Status::InvalidInput);
  bad = p;
  bad.R << 0;
  bad.Q.setZero();
  bad.Qf.setZero();
  CHECK(mpc.setup(bad).status() == Status::NotConvex);
  REQUIRE(mpc.setup(p).ok());
  CHECK(mpc.solve(Vector2d(std::nan(""), 0)).status() == Status::InvalidInput);
  CHECK(mpc.solve(Vector2d(-5.5, 3)).status() == Status::Ok);
  mpc.qp().options().max_iterations = 0;
  const ctrl::Outcome capped_step = mpc.solve(Vector2d(0.9, -4));
  const auto& capped = mpc.plan();
  CHECK(capped_step.status() == Status::MaxIterations);
  CHECK(capped.fallback);
}

TEST_CASE("an MPC step allocates nothing") {
  for (const MpcStart start : {MpcStart::Shifted, MpcStart::Cold}) {
    Mpc<20> mpc;
    mpc.set_start(start);
    // Cold steps update the QP's row values (G formed by setup), the others compute them.
    CHECK(mpc.qp().row_value_updates() == (start == MpcStart::Cold));
    const auto p = double_integrator<20>(true);
    REQUIRE(mpc.setup(p).ok());
    Vector2d x(4, 0);
    bool all_optimal = true;
    const long allocations = ctrl_test::count_allocations([&] {
      for (int t = 0; t < 50; ++t) {
        const Eigen::Matrix<double, 1, 1> u = mpc(0.1 * t, x);
        all_optimal = all_optimal && !mpc.plan().fallback;
        x = p.A * x + p.B * u;
      }
    });
    CHECK(allocations == 0);
    CHECK(all_optimal);
  }
}

TEST_CASE("LinearMpc takes Eigen expressions, and its policy form applies the fall-back") {
  Mpc<6> mpc, reference;
  const auto p = exercise<6>(Matrix2d::Identity(), 0.0);
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(reference.setup(p).ok());
  REQUIRE(reference.solve(Vector2d(-5.5, 3)).ok());
  const Eigen::VectorXd x_dynamic = Vector2d(-11, 6);
  REQUIRE(mpc.solve(0.5 * x_dynamic).ok());
  CHECK((mpc.plan().inputs - reference.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
  const ctrl::Outcome wrong = mpc.solve(Eigen::VectorXd::Zero(3));
  CHECK(wrong.status() == Status::InvalidInput);
  CHECK(std::string(wrong.message()).find("x must have Nx entries") != std::string::npos);
  CHECK(mpc.plan().fallback);
  // An infeasible state: the call operator returns u_0 of the fall-back plan (the previous
  // plan shifted by one stage, whose first input was the second one of the last good plan).
  REQUIRE(mpc.solve(Vector2d(-5.5, 3)).ok());
  const double second = mpc.plan().inputs(0, 1);
  const Eigen::Matrix<double, 1, 1> u = mpc(0.0, Vector2d(-5.9, 5));
  CHECK(mpc.plan().fallback);
  CHECK(u(0) == second);
}

TEST_CASE("a QP step length that is not a number fails cleanly (fuzz finding)") {
  // B's second entry is the smallest normal double and R is negative (H is still positive
  // definite): the cold solve reached a partial step with no blocking multiplier, and dropped
  // constraint -1 (an out-of-bounds read). Any status but Ok is fine (the data sit at the edge
  // of the floating-point range: a cold start that takes the polyhedral rows at once finds an
  // infeasibility certificate, one that adds them one by one a step length that is not a
  // number); memory safety and a usable fall-back are what is checked.
  DynamicMpc::Problem p(2, 1, 5, 1);
  p.A << 0, 2.1875, 0, 2.1875;
  p.B << -5.5, std::numeric_limits<double>::min();
  p.R << -1;
  p.F << -6.25e-10, -6.25e-10;
  p.G << 0.3125;
  p.h << -0.3125;
  p.terminal_radius = 0;
  DynamicMpc mpc;
  mpc.set_start(MpcStart::Cold);
  REQUIRE(mpc.setup(p).ok());
  const ctrl::Outcome out = mpc.solve(Vector2d::Zero());
  CHECK(!out.ok());
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.allFinite());
}

TEST_CASE("a state bound holds in its own units when the inputs are tiny (fuzz finding)") {
  // B's second entry is −6.3e66, so the plan's inputs are about 1e-67 and move x₂ by order 1.
  // The QP measures a row along its unit normal: missing x₂ ≤ 6.8e-282 by 3.3 is a miss of
  // 5e-67 there, which an absolute tolerance of 1e-10 took for met. The plan must keep x₂ at
  // or below its bound up to rounding of the order-1 states.
  DynamicMpc::Problem p(2, 1, 5, 1);
  p.A << 0, 1, 0, 0;
  p.B << 0.25, -6.2774385622041925e+66;
  p.Q << 32, 32, 32, 32;
  p.R << -4;
  p.Qf << 32, 16, 16, 16;
  p.u_min << -2.4375;
  p.x_min << -std::numeric_limits<double>::infinity(), -3.5;
  p.x_max << std::numeric_limits<double>::infinity(), 6.7661608431844234e-282;
  DynamicMpc mpc;
  mpc.set_start(MpcStart::Cold);
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(mpc.solve(Vector2d(-4, -4)).ok());
  const auto& plan = mpc.plan();
  for (Eigen::Index k = 1; k < plan.states.cols(); ++k) {
    CHECK(plan.states(1, k) <= p.x_max(1) + 1e-12);
    CHECK(plan.states(1, k) >= p.x_min(1) - 1e-12);
  }
  // The plan follows the model it was condensed from.
  for (Eigen::Index k = 0; k + 1 < plan.states.cols(); ++k)
    CHECK((p.A * plan.states.col(k) + p.B * plan.inputs.col(k) - plan.states.col(k + 1))
              .cwiseAbs()
              .maxCoeff() <= 1e-12);
}

TEST_CASE("an active row holds beside inputs of 1e40 (fuzz finding)") {
  // Qf₁₁ = 5.4e113 drives u₀ … u₃ to 1e40 through B₂ = 1.8e-77, while the last stage's row
  // x₁ + x₂ + u₄ ≤ 1 binds at u₄ = −92. The QP's point z = J v carries the rounding of its
  // largest entry into every entry: u₄ came out as 3.5e24 with the row in the working set. An
  // active row must hold to the rounding of its own terms.
  DynamicMpc::Problem p(2, 1, 5, 1);
  p.A << 0, 2.1875, 0, 2.1875;
  p.B << 1.0420702321372507e-202, 1.7610745802320821e-77;
  p.Q << 1, 0, 0, 0;
  p.R << 1;
  p.Qf << 5.4310538725850741e+113, 1.4375, 1.4375, 1.4375;
  p.F << 1.4375, 1.4375;
  p.G << 1.4375;
  p.h << 1.4375;
  DynamicMpc mpc;
  mpc.set_start(MpcStart::Cold);
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(mpc.solve(Vector2d(-1, 2.0289416165753158)).ok());
  const auto& plan = mpc.plan();
  CHECK(plan.inputs.leftCols(4).cwiseAbs().minCoeff() > 1e39);
  for (Eigen::Index k = 0; k < 5; ++k) {
    const double row = (p.F * plan.states.col(k) + p.G * plan.inputs.col(k))(0);
    CHECK(row <= p.h(0) + 1e-12 * (1 + plan.states.col(k).cwiseAbs().sum()));
  }
  // The row binds at the last stage (u₄ = 1 − x₁ − x₂ there, x₄ of order 100).
  const double last = (p.F * plan.states.col(4) + p.G * plan.inputs.col(4))(0);
  CHECK(last == Approx(p.h(0)).margin(1e-10));
  CHECK(plan.inputs(0, 4) < -90);
}

TEST_CASE("a plan whose predicted states break the terminal set fails (fuzz finding)") {
  // A₂₁ = 2.2e6 and inputs of 1e83 make the condensed terminal row x₅ = 0 a sum of terms of
  // 2e20, which the QP meets to their rounding: the predicted x₅ = (0.03, −16776) left the
  // terminal set r = 0 under an Ok. The prediction is checked against the hard constraints.
  DynamicMpc::Problem p(2, 1, 5, 1);
  p.A << -0.3125, 2.1875, 2228223.9999999995, 2.1875;
  p.B << 1.0420702321372507e-202, 1.7610745802320821e-77;
  p.Q << 1, 0, 0, 0;
  p.R << 1;
  p.Qf << 5.4310538725850741e+113, 1.4375, 1.4375, 1.277607165028965e+111;
  p.F << 1.103326592096629e-19, 0.25;
  p.G << 0;
  p.h << 0;
  p.terminal_radius = 0;
  DynamicMpc mpc;
  mpc.set_start(MpcStart::Cold);
  REQUIRE(mpc.setup(p).ok());
  const ctrl::Outcome out = mpc.solve(Vector2d(-4, -4));
  CHECK(out.status() == Status::NumericalFailure);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.allFinite());
}

TEST_CASE("polyhedral rows hold at every stage, as an independent condensation says") {
  // Regression: the condensed rows F x_k + G u_k of stages k >= 1 were written down a column of
  // C instead of along their row. Here the rows bind at later stages; the plan must match the
  // QP condensed in the test with plain Eigen products and solved by solve_qp.
  constexpr int N = 5;
  DynamicMpc::Problem p(2, 1, N, 2);
  p.A << 1, 0.25, 0, 1;
  p.B << 0.03125, 0.25;
  p.R << 0.1;
  p.F << 1, -3.9375, 0, 1;
  p.G << 1, 0;
  p.h << 0.5, 0.3;
  p.u_min << -3;
  p.u_max << 3;
  DynamicMpc mpc;
  REQUIRE(mpc.setup(p).ok());
  const Vector2d x0(-1, 0.2);
  REQUIRE(mpc.solve(x0).ok());

  const Condensation c = condensation(p.A, p.B, p.Q, p.Qf, N);
  const Eigen::MatrixXd GtQ = times(c.Gamma.transpose(), c.Qbar);
  const Eigen::MatrixXd H = times(GtQ, c.Gamma) + p.R(0) * Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd g = times(times(GtQ, c.Phi), x0);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(2 * N, N);
  Eigen::VectorXd upper(2 * N);
  for (int k = 0; k < N; ++k) {
    const Eigen::VectorXd free =
        k == 0 ? times(p.F, x0) : times(times(p.F, c.Phi.middleRows(2 * (k - 1), 2)), x0);
    if (k > 0) C.middleRows(2 * k, 2) = times(p.F, c.Gamma.middleRows(2 * (k - 1), 2));
    C.block(2 * k, k, 2, 1) += p.G;
    upper.segment(2 * k, 2) = p.h - free;
  }
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(2 * N, -inf);
  const auto reference = ctrl::solve_qp(H, g, C, lower, upper, Eigen::VectorXd::Constant(N, -3),
                                        Eigen::VectorXd::Constant(N, 3));
  REQUIRE(reference.ok());
  const Eigen::VectorXd rows = C * reference.value() - upper;
  CHECK(rows.maxCoeff() > -1e-9);  // some row binds, so the test can tell a wrong C
  for (int k = 0; k < N; ++k) {
    CHECK(mpc.plan().inputs(0, k) == Approx(reference.value()(k)).margin(1e-9));
    const Eigen::Vector2d row = p.F * mpc.plan().states.col(k) + p.G * mpc.plan().inputs.col(k);
    CHECK(row(0) <= p.h(0) + 1e-9);
    CHECK(row(1) <= p.h(1) + 1e-9);
  }
}

TEST_CASE("a state whose cost overflows is NumericalFailure with the nearest-to-zero input") {
  // Fuzz finding: x = -7.7e269 gave an optimal, finite plan whose reported cost was +inf.
  DynamicMpc::Problem p(2, 1, 5);
  p.A << 1, 0.125, 0, 1;
  p.B << 0, 0.125;
  p.u_min << -0.5;
  p.u_max << 0.5;
  DynamicMpc mpc;
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(mpc.solve(Vector2d(1, 0)).ok());
  const ctrl::Outcome out = mpc.solve(Vector2d(-7.67162e269, 0));
  CHECK(out.status() == Status::NumericalFailure);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.cwiseAbs().maxCoeff() == 0.0);
  // The next ordinary state solves again.
  CHECK(mpc.solve(Vector2d(1, 0)).ok());
}

TEST_CASE("a run-time sized controller plans as the fixed one, allocation-free after setup") {
  const auto p = double_integrator<20>(true);
  Mpc<20> fixed;
  DynamicMpc dynamic;
  REQUIRE(fixed.setup(p).ok());
  REQUIRE(dynamic.setup(to_dynamic(p)).ok());
  Vector2d x(4, 0);
  Eigen::VectorXd x_dynamic(2);
  long allocations = 0;
  bool same = true;
  for (int t = 0; t < 50; ++t) {
    REQUIRE(fixed.solve(x).ok());
    x_dynamic = x;
    allocations += ctrl_test::count_allocations([&] { same = dynamic.solve(x_dynamic).ok(); });
    REQUIRE(same);
    CHECK((fixed.plan().inputs - dynamic.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
    CHECK((fixed.plan().states - dynamic.plan().states).lpNorm<Eigen::Infinity>() <= 1e-12);
    CHECK(fixed.plan().iterations == dynamic.plan().iterations);
    x = p.A * x + p.B * fixed.plan().u0();
  }
  CHECK(allocations == 0);
  CHECK(x.norm() < 0.5);
}

TEST_CASE("size errors name the argument, with run-time and fixed sizes") {
  const auto p = exercise<6>(Matrix2d::Identity(), inf);
  const auto message = [](const ctrl::Outcome& o) { return std::string(o.message()); };
  Mpc<6> fixed;
  auto wrong_horizon = p;
  wrong_horizon.horizon = 5;
  CHECK(message(fixed.setup(wrong_horizon)) == "the horizon must be N");
  DynamicMpc mpc;
  CHECK(mpc.solve(Eigen::VectorXd::Zero(2)).status() == Status::InvalidInput);  // before setup
  auto d = to_dynamic(p);
  d.B.resize(3, 1);
  d.B.setZero();
  CHECK(message(mpc.setup(d)) == "B must have nx rows");
  d = to_dynamic(p);
  d.horizon = 0;
  CHECK(message(mpc.setup(d)) == "the horizon must be at least 1");
  d = to_dynamic(p);
  d.Qf = Eigen::MatrixXd::Identity(3, 3);
  CHECK(message(mpc.setup(d)) == "Qf must be nx by nx");
  d = to_dynamic(p);
  d.x_max = Eigen::VectorXd::Ones(1);
  CHECK(message(mpc.setup(d)) == "x_min and x_max must have nx entries");
  d = to_dynamic(p);
  d.F = Eigen::MatrixXd::Zero(1, 2);  // one row of F, none of h
  CHECK(message(mpc.setup(d)) == "F must be np by nx");
  REQUIRE(mpc.setup(to_dynamic(p)).ok());
  CHECK(message(mpc.solve(Eigen::VectorXd::Zero(3))) == "x must have Nx entries");
  CHECK(mpc.plan().fallback);
  CHECK(mpc.solve(Eigen::VectorXd(Vector2d(-5.5, 3))).ok());
}

namespace {

// x_{t+1} = A x_t + B u_t with a leak, so that its steady states need an input: x = (2, 1) is
// held by u = 1 (x1 = 0.95 x1 + 0.1 x2, x2 = 0.9 x2 + 0.1 u).
template <class Problem>
void leaky_plant(Problem& p) {
  p.A << 0.95, 0.1, 0, 0.9;
  p.B << 0, 0.1;
  p.Q.setIdentity();
  p.R << 0.5;
  p.Qf = 10 * p.Q;
  p.u_min << -1.5;
  p.u_max << 1.5;
  p.x_min << -5, -5;
  p.x_max << 5, 5;
}

}  // namespace

TEST_CASE("a setpoint by references is the regulator in deviation coordinates") {
  const Vector2d x_ref(2, 1);
  const Eigen::Matrix<double, 1, 1> u_ref(1.0);
  Mpc<20>::Problem absolute;
  leaky_plant(absolute);
  REQUIRE((absolute.A * x_ref + absolute.B * u_ref - x_ref).norm() < 1e-15);  // a steady state
  Mpc<20>::Problem deviation = absolute;  // δx = x − x_ref, δu = u − u_ref, shifted bounds
  deviation.u_min -= u_ref, deviation.u_max -= u_ref;
  deviation.x_min -= x_ref, deviation.x_max -= x_ref;
  Mpc<20> mpc, shifted, cold;  // cold: the unconstrained plan about the references each step
  REQUIRE(mpc.setup(absolute).ok());
  REQUIRE(shifted.setup(deviation).ok());
  REQUIRE(cold.setup(absolute).ok());
  cold.set_start(MpcStart::Cold);
  CHECK(mpc.set_reference(x_ref, u_ref).ok());
  CHECK(cold.set_reference(x_ref, u_ref).ok());
  Vector2d x(-1, 0);
  int saturated = 0;
  for (int t = 0; t < 300; ++t) {
    REQUIRE(mpc.solve(x).ok());
    REQUIRE(shifted.solve(x - x_ref).ok());
    REQUIRE(cold.solve(x).ok());
    const auto& a = mpc.plan();
    const auto& b = shifted.plan();
    CHECK((a.inputs - cold.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-10);
    CHECK((a.inputs - (b.inputs.array() + u_ref(0)).matrix()).lpNorm<Eigen::Infinity>() <= 1e-10);
    CHECK((a.states - (b.states.colwise() + x_ref)).lpNorm<Eigen::Infinity>() <= 1e-10);
    CHECK(a.cost == Approx(b.cost).epsilon(1e-10).margin(1e-12));
    if (a.u0()(0) >= 1.5 - 1e-12) ++saturated;
    x = absolute.A * x + absolute.B * a.u0();
  }
  CHECK(saturated > 0);              // the absolute bound u ≤ 1.5 was active
  CHECK((x - x_ref).norm() < 1e-6);  // settled at the setpoint
  CHECK(mpc.plan().u0()(0) == Approx(1.0).margin(1e-6));
  // A terminal equality holds at the reference, x_N = x_ref.
  absolute.terminal_radius = 0;
  REQUIRE(mpc.setup(absolute).ok());  // the references are kept: the sizes still fit
  CHECK(mpc.state_reference().col(20) == x_ref);
  REQUIRE(mpc.solve(Vector2d(2, 0.5)).ok());
  CHECK((mpc.plan().states.col(20) - x_ref).norm() <= 1e-9);
}

TEST_CASE("per-stage references match an independent condensation") {
  // min ½ Σ (x_k − r_k)ᵀQ(x_k − r_k) + (u_k − v_k)ᵀR(u_k − v_k) + ½ (x_N − r_N)ᵀQf(x_N − r_N)
  // is the QP ½UᵀHU + gᵀU with H = ΓᵀQ̄Γ + R̄ and g = ΓᵀQ̄(Φx_0 − X_r) − R̄V, built here with plain
  // products and solved by solve_qp.
  constexpr int N = 6;
  DynamicMpc::Problem p(2, 1, N);
  leaky_plant(p);
  p.u_min << -0.4;
  p.u_max << 0.8;
  DynamicMpc mpc;
  REQUIRE(mpc.setup(p).ok());
  Eigen::MatrixXd r(2, N + 1), v(1, N);
  for (int k = 0; k <= N; ++k)
    r.col(k) = Vector2d(std::sin(0.4 * k), 0.5 * std::cos(0.3 * k));
  for (int k = 0; k < N; ++k)
    v(0, k) = 0.1 * k - 0.2;
  REQUIRE(mpc.set_reference(r, v).ok());
  const Vector2d x0(0.3, -0.6);
  const long allocations = ctrl_test::count_allocations([&] { mpc.set_reference(r, v); });
  CHECK(allocations == 0);
  REQUIRE(mpc.solve(Eigen::VectorXd(x0)).ok());

  const Condensation c = condensation(p.A, p.B, p.Q, p.Qf, N);
  Eigen::VectorXd Xr(2 * N);
  for (int k = 0; k < N; ++k)
    Xr.segment(2 * k, 2) = r.col(k + 1);
  const Eigen::MatrixXd GtQ = times(c.Gamma.transpose(), c.Qbar);
  const Eigen::MatrixXd H = times(GtQ, c.Gamma) + p.R(0) * Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd g =
      times(GtQ, times(c.Phi, x0) - Xr) - p.R(0) * Eigen::VectorXd(v.row(0).transpose());
  const Eigen::MatrixXd C(0, N);
  const auto reference =
      ctrl::solve_qp(H, g, C, Eigen::VectorXd(0), Eigen::VectorXd(0),
                     Eigen::VectorXd::Constant(N, -0.4), Eigen::VectorXd::Constant(N, 0.8));
  REQUIRE(reference.ok());
  CHECK((reference.value().array().abs() >= 0.4 - 1e-12).any());  // a bound is active
  for (int k = 0; k < N; ++k)
    CHECK(mpc.plan().inputs(0, k) == Approx(reference.value()(k)).margin(1e-10));
  // The cost: ½ of the tracking sum along the plan, x_0's term included.
  double cost = 0;
  for (int k = 0; k <= N; ++k) {
    const Eigen::Vector2d e = mpc.plan().states.col(k) - r.col(k);
    cost += e.dot((k < N ? p.Q : p.Qf) * e);
    if (k < N) cost += p.R(0) * std::pow(mpc.plan().inputs(0, k) - v(0, k), 2);
  }
  CHECK(mpc.plan().cost == Approx(0.5 * cost).epsilon(1e-12));
  // A cold step after the references change starts from the new unconstrained plan: the warm
  // controller's plan for the same references.
  DynamicMpc cold;
  REQUIRE(cold.setup(p).ok());
  cold.set_start(MpcStart::Cold);
  REQUIRE(cold.set_reference(r, v).ok());
  REQUIRE(cold.solve(Eigen::VectorXd(x0)).ok());
  CHECK((cold.plan().inputs - mpc.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
  REQUIRE(cold.set_reference(3 * r, 3 * v).ok());
  REQUIRE(mpc.set_reference(3 * r, 3 * v).ok());
  REQUIRE(cold.solve(Eigen::VectorXd(x0)).ok());
  REQUIRE(mpc.solve(Eigen::VectorXd(x0)).ok());
  CHECK((cold.plan().inputs - mpc.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
  CHECK((cold.plan().inputs.array() >= 0.8 - 1e-12).any());  // the upper bound is active
}

TEST_CASE("reference failures, and the fall-back holds the reference input") {
  Mpc<6>::Problem p;
  leaky_plant(p);
  p.terminal_radius = 0;
  Mpc<6> mpc;
  CHECK(mpc.set_reference(Vector2d(2, 1), Eigen::Matrix<double, 1, 1>(1.0)).status() ==
        Status::InvalidInput);  // before setup
  REQUIRE(mpc.setup(p).ok());
  const auto message = [](const ctrl::Outcome& o) { return std::string(o.message()); };
  CHECK(message(mpc.set_reference(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1))) ==
        "x_ref must be an Nx-vector or Nx by N + 1");
  CHECK(message(mpc.set_reference(Eigen::MatrixXd::Zero(2, 6), Eigen::VectorXd::Zero(1))) ==
        "x_ref must be an Nx-vector or Nx by N + 1");
  CHECK(message(mpc.set_reference(Vector2d::Zero(), Eigen::MatrixXd::Zero(1, 7))) ==
        "u_ref must be an Nu-vector or Nu by N");
  CHECK(message(mpc.set_reference(Vector2d(std::nan(""), 0), Eigen::VectorXd::Zero(1))) ==
        "a reference is not finite");
  CHECK(mpc.state_reference().isZero(0));  // a rejected reference changes nothing
  // u_ref = 2 lies above u_max = 1.5: the fall-back before any plan holds it clamped.
  REQUIRE(mpc.set_reference(Vector2d(2, 1), Eigen::Matrix<double, 1, 1>(2.0)).ok());
  const ctrl::Outcome far = mpc.solve(Vector2d(-5, -5));  // x_6 = x_ref is out of reach
  CHECK(far.status() == Status::Infeasible);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.isConstant(1.5));
}
