// LinearMpc: condensing against the finite-horizon Riccati recursion, the LQR gain with the
// DARE terminal cost, hard constraints in closed loop, terminal sets, fallback, warm starts and
// allocation-free steps.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/lqr/are.hpp>
#include <ctrl/lqr/lqr.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>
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
    const auto& plan = mpc.solve(x);
    REQUIRE(plan.status == Status::Optimal);
    CHECK(plan.u0()(0) == Approx(-(K0 * x)(0)).epsilon(1e-10).margin(1e-12));
    CHECK(plan.cost == Approx(x.dot(P0 * x)).epsilon(1e-10));  // optimal cost xᵀP₀x
    CHECK(plan.states.col(0) == x);
  }
}

TEST_CASE("unconstrained MPC with the DARE terminal cost applies the LQR gain") {
  auto p = double_integrator<20>(false);
  p.u_min << -inf;
  p.u_max << inf;
  p.x_min.setConstant(-inf);
  p.x_max.setConstant(inf);
  const auto dare = ctrl::dare(p.A, p.B, p.Q, p.R);
  REQUIRE(dare.ok());
  // The library's DARE agrees with the fixed point of eq. 3.19.
  CHECK((dare.value() - p.Qf).norm() <= 1e-9 * p.Qf.norm());
  p.Qf = dare.value();
  Mpc<20> mpc;
  REQUIRE(mpc.setup(p).ok());
  const auto K = ctrl::dlqr(p.A, p.B, p.Q, p.R);  // value().K, u = −Kx
  REQUIRE(K.ok());
  for (const Vector2d& x : {Vector2d(4, 0), Vector2d(-1, 2), Vector2d(0.01, 0.02)}) {
    const auto& plan = mpc.solve(x);
    REQUIRE(plan.status == Status::Optimal);
    CHECK(plan.u0()(0) == Approx(-(K.value().K * x)(0)).epsilon(1e-9).margin(1e-12));
    for (int k = 0; k < 20; ++k)  // every predicted input is the LQR one
      CHECK(plan.inputs(0, k) ==
            Approx(-(K.value().K * plan.states.col(k))(0)).epsilon(1e-8).margin(1e-11));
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
      const auto& plan = mpc.solve(x);
      REQUIRE(plan.status == Status::Optimal);
      const auto& reference = cold.solve(x);
      REQUIRE(reference.status == Status::Optimal);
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
      const auto& plan = mpc.solve(x);
      REQUIRE(plan.status == Status::Optimal);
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
  const auto& plan = mpc.solve(Vector2d(-5.5, 3));
  REQUIRE(plan.status == Status::Optimal);
  CHECK(plan.states.col(6).norm() <= 1e-10);
  const double equality_cost = plan.cost;  // plan refers to the controller's own plan
  REQUIRE(mpc.setup(exercise<6>(P, 0.25)).ok());
  const auto& box = mpc.solve(Vector2d(-5.5, 3));
  REQUIRE(box.status == Status::Optimal);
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
  const auto& first = mpc.solve(Vector2d(-5.9, 5));
  CHECK(first.status == Status::Infeasible);
  CHECK(first.fallback);
  CHECK(first.u0()(0) == 0.0);  // the input nearest to zero in the box
  const auto& good = mpc.solve(Vector2d(-5.5, 3));
  REQUIRE(good.status == Status::Optimal);
  const Eigen::Matrix<double, 1, 6> previous = good.inputs;
  const auto& bad = mpc.solve(Vector2d(-5.9, 5));
  CHECK(bad.status == Status::Infeasible);
  CHECK(bad.fallback);
  CHECK(std::string(bad.message).size() > 0);
  for (int k = 0; k < 5; ++k)
    CHECK(bad.inputs(0, k) == previous(0, k + 1));
  CHECK(bad.inputs(0, 5) == previous(0, 5));
  CHECK(bad.states.col(0) == Vector2d(-5.9, 5));
  CHECK(bad.states.col(1) == A * Vector2d(-5.9, 5) + Vector2d(0, 1) * bad.inputs(0, 0));
  // And the next feasible step is solved normally again.
  CHECK(mpc.solve(Vector2d(-5.5, 3)).status == Status::Optimal);
}

TEST_CASE("polyhedral rows: G u_k ≤ h acts as an input bound") {
  using PolyMpc = ctrl::LinearMpc<double, 2, 1, 6, 1>;
  PolyMpc::Problem p;
  const auto base = double_integrator<6>(false);
  p.A = base.A, p.B = base.B, p.Q = base.Q, p.R = base.R, p.Qf = base.Qf;
  p.G << 1;
  p.h << 0.3;
  PolyMpc poly;
  REQUIRE(poly.setup(p).ok());
  Mpc<6> boxed;
  auto q = base;
  q.u_max << 0.3;
  q.u_min << -inf;
  q.x_min.setConstant(-inf);
  q.x_max.setConstant(inf);
  REQUIRE(boxed.setup(q).ok());
  const Vector2d x(-3, 0);
  const auto& a = poly.solve(x);
  const auto& b = boxed.solve(x);
  REQUIRE(a.status == Status::Optimal);
  REQUIRE(b.status == Status::Optimal);
  CHECK((a.inputs - b.inputs).lpNorm<Eigen::Infinity>() <= 1e-10);
  CHECK(a.inputs.maxCoeff() == Approx(0.3));
  // A state row x1 + x2 ≤ 0.5 on k = 1 … N−1 holds in the prediction.
  p.G << 0;
  p.F << 1, 1;
  p.h << 0.5;
  REQUIRE(poly.setup(p).ok());
  const auto& c = poly.solve(x);
  REQUIRE(c.status == Status::Optimal);
  for (int k = 1; k < 6; ++k)
    CHECK(c.states(0, k) + c.states(1, k) <= 0.5 + 1e-9);
}

TEST_CASE("setup and step failures") {
  Mpc<6> mpc;
  CHECK(mpc.solve(Vector2d(1, 1)).status == Status::InvalidInput);  // before setup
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
  CHECK(mpc.solve(Vector2d(std::nan(""), 0)).status == Status::InvalidInput);
  CHECK(mpc.solve(Vector2d(-5.5, 3)).status == Status::Optimal);
  mpc.qp().settings().max_iterations = 0;
  const auto& capped = mpc.solve(Vector2d(0.9, -4));
  CHECK(capped.status == Status::MaxIterations);
  CHECK(capped.fallback);
}

TEST_CASE("an MPC step allocates nothing") {
  Mpc<20> mpc;
  const auto p = double_integrator<20>(true);
  REQUIRE(mpc.setup(p).ok());
  Vector2d x(4, 0);
  bool all_optimal = true;
  const long allocations = ctrl_test::count_allocations([&] {
    for (int t = 0; t < 50; ++t) {
      const Eigen::Matrix<double, 1, 1> u = mpc(0.1 * t, x);
      all_optimal = all_optimal && mpc.plan().status == Status::Optimal;
      x = p.A * x + p.B * u;
    }
  });
  CHECK(allocations == 0);
  CHECK(all_optimal);
}
