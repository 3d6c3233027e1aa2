// TimeVaryingMpc: constant stages against cvxopt's closed loop, time-varying stages with affine
// terms against a QP condensed by simulation and solved by solve_qp, the terminal set, a receding
// horizon with shifted stages, failures, and allocation-free steps at fixed and run-time sizes.

#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/time_varying_mpc.hpp>
#include <limits>
#include <string>

#include "support/allocation_counter.hpp"
#include "support/mpc_float_reference.hpp"
#include "support/qp_kkt.hpp"
#include "test_mpc_systems.hpp"
#include "test_mpc_time_varying_plant.hpp"

using ctrl::Status;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using namespace ctrl_test;

namespace {

using Tv = ctrl::TimeVaryingMpc<double, 2, 1, 8>;
using DynamicTv = ctrl::TimeVaryingMpc<double, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic>;
using Input = Eigen::Matrix<double, 1, 1>;

// The plant of test_mpc_time_varying_plant.hpp.
using ctrl_test::time_varying_stage;

template <class Mpc>
void set_stages(Mpc& mpc, int first, int horizon, const Eigen::MatrixXd& x_ref, double u_ref) {
  for (int k = 0; k < horizon; ++k) {
    const auto s = time_varying_stage(first + k);
    const Eigen::Matrix2d Q = Eigen::Vector2d(1 + 0.1 * k, 0.5).asDiagonal();
    REQUIRE(mpc.set_stage(k, s.A, s.B, s.c, Q, Input(0.2), x_ref.col(k), Input(u_ref)).ok());
  }
  REQUIRE(mpc.set_terminal(5 * Matrix2d::Identity(), x_ref.col(horizon)).ok());
}

}  // namespace

TEST_CASE("constant stages give cvxopt's closed loop of the time-invariant problem") {
  // The double integrator of test_mpc_linear_mpc_float.cpp (Q = I, R = 0.1, Qf = 10 I, |u| ≤ 1,
  // |x_1| ≤ 5, |x_2| ≤ 1, N = 20, x0 = (4, 0)) against cvxopt's uncondensed QPs, each step's
  // solution certified by its KKT conditions (tests/data/mpc_float_reference.txt, from
  // make_mpc_float_reference.py).
  const auto reference = read_mpc_float_reference(MpcFloatCase::Linear);
  REQUIRE(reference.size() == 60);
  constexpr int N = 20;
  Matrix2d A;
  A << 1, 0.1, 0, 1;
  const Vector2d B(0.005, 0.1);
  DynamicTv tv;
  DynamicTv::Problem q(2, 1, N);
  q.u_min << -1;
  q.u_max << 1;
  q.x_min << -5, -1;
  q.x_max << 5, 1;
  REQUIRE(tv.setup(q).ok());
  for (int k = 0; k < N; ++k)
    REQUIRE(tv.set_stage(k, A, B, Vector2d::Zero(), Matrix2d::Identity(), Input(0.1),
                         Vector2d::Zero(), Input(0))
                .ok());
  REQUIRE(tv.set_terminal(10 * Matrix2d::Identity(), Vector2d::Zero()).ok());
  Vector2d x(4, 0);
  bool velocity_active = false;
  for (std::size_t t = 0; t < reference.size(); ++t) {
    REQUIRE(tv.solve(x).ok());
    CHECK(std::abs(tv.plan().u0()(0) - reference[t].u0) <= 1e-9);
    velocity_active = velocity_active || reference[t].velocity >= 1 - 1e-9;
    x = A * x + B * reference[t].u0;  // the reference's closed loop
  }
  CHECK(velocity_active);  // a state bound shaped the plans
}

TEST_CASE("time-varying stages with affine terms match a QP condensed by simulation") {
  // Γ column by column as the response of the stacked states to a unit input, the free
  // response F by simulating with U = 0: independent of the controller's recursions.
  constexpr int N = 8;
  Tv mpc;
  Tv::Problem p;
  p.u_min << -0.6;
  p.u_max << 0.4;
  p.x_min << -1, -0.35;
  p.x_max << 1, 1;
  REQUIRE(mpc.setup(p).ok());
  Eigen::MatrixXd x_ref(2, N + 1);
  for (int k = 0; k <= N; ++k)
    x_ref.col(k) = Vector2d(0.3 * std::cos(0.4 * k), -0.2);
  set_stages(mpc, 0, N, x_ref, 0.05);
  const Vector2d x0(-0.5, 0.3);
  REQUIRE(mpc.solve(x0).ok());

  const auto simulate = [&](const Eigen::VectorXd& U) {
    Eigen::VectorXd X(2 * N);
    Vector2d x = x0;
    for (int k = 0; k < N; ++k) {
      const auto s = time_varying_stage(k);
      x = s.A * x + s.B * U(k) + s.c;
      X.segment(2 * k, 2) = x;
    }
    return X;
  };
  const Eigen::VectorXd F = simulate(Eigen::VectorXd::Zero(N));
  Eigen::MatrixXd Gamma(2 * N, N);
  for (int j = 0; j < N; ++j)
    Gamma.col(j) = simulate(Eigen::VectorXd::Unit(N, j)) - F;
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  Eigen::VectorXd Xr(2 * N);
  for (int k = 1; k <= N; ++k) {
    Qbar.block(2 * (k - 1), 2 * (k - 1), 2, 2) =
        k < N ? Eigen::Matrix2d(Eigen::Vector2d(1 + 0.1 * k, 0.5).asDiagonal())
              : Eigen::Matrix2d(5 * Matrix2d::Identity());
    Xr.segment(2 * (k - 1), 2) = x_ref.col(k);
  }
  const Eigen::MatrixXd GtQ = times(Gamma.transpose(), Qbar);
  const Eigen::MatrixXd H = times(GtQ, Gamma) + 0.2 * Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd g = times(GtQ, F - Xr) - 0.2 * Eigen::VectorXd::Constant(N, 0.05);
  Eigen::VectorXd lower(2 * N), upper(2 * N);
  for (int k = 0; k < N; ++k) {
    lower.segment(2 * k, 2) = p.x_min - F.segment(2 * k, 2);
    upper.segment(2 * k, 2) = p.x_max - F.segment(2 * k, 2);
  }
  const auto reference =
      ctrl::solve_qp(H, g, Gamma, lower, upper, Eigen::VectorXd::Constant(N, -0.6),
                     Eigen::VectorXd::Constant(N, 0.4));
  REQUIRE(reference.ok());
  const Eigen::VectorXd rows = Gamma * reference.value();
  const bool state_bound_active =
      ((rows - lower).minCoeff() < 1e-9 || (upper - rows).minCoeff() < 1e-9);
  const bool input_bound_active = (reference.value().array() >= 0.4 - 1e-9).any() ||
                                  (reference.value().array() <= -0.6 + 1e-9).any();
  CHECK((state_bound_active || input_bound_active));  // the constraints shape the plan
  for (int k = 0; k < N; ++k)
    CHECK(mpc.plan().inputs(0, k) == Approx(reference.value()(k)).margin(1e-9));
  // The plan's states follow the time-varying model with its affine terms.
  const Eigen::VectorXd X = simulate(mpc.plan().inputs.row(0).transpose());
  for (int k = 0; k < N; ++k)
    CHECK((mpc.plan().states.col(k + 1) - X.segment(2 * k, 2)).norm() <= 1e-12);
  // The controller's QP is this one scaled by 2 (H = 2(ΓᵀQ̄Γ + R̄)) with the terminal rows
  // (here unbounded) after the state rows: its solution and multipliers meet that QP's KKT
  // conditions.
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd C(2 * N + 2, N);
  C << Gamma, Gamma.bottomRows(2);
  Eigen::VectorXd l(2 * N + 2), u(2 * N + 2);
  l << lower, -inf, -inf;
  u << upper, inf, inf;
  const auto kkt =
      kkt_residuals(2 * H, 2 * g, C, l, u, Eigen::VectorXd::Constant(N, -0.6),
                    Eigen::VectorXd::Constant(N, 0.4), mpc.qp().z(), mpc.qp().y(), mpc.qp().w());
  CHECK(kkt.worst() <= 1e-9);
}

TEST_CASE("a terminal equality holds at the terminal reference") {
  Tv mpc;
  Tv::Problem p;
  p.u_min << -3;
  p.u_max << 3;
  p.terminal_radius = 0;
  REQUIRE(mpc.setup(p).ok());
  Eigen::MatrixXd x_ref = Eigen::MatrixXd::Zero(2, 9);
  x_ref.col(8) = Vector2d(0.2, 0.1);
  set_stages(mpc, 0, 8, x_ref, 0.0);
  REQUIRE(mpc.solve(Vector2d(0.1, 0)).ok());
  CHECK((mpc.plan().states.col(8) - Vector2d(0.2, 0.1)).norm() <= 1e-9);
}

TEST_CASE("a receding horizon with shifted stages, allocation-free at fixed and run-time sizes") {
  constexpr int N = 8;
  Tv fixed;
  DynamicTv dynamic;
  Tv::Problem p;
  p.u_min << -0.5;
  p.u_max << 0.5;
  p.x_min << -2, -1;
  p.x_max << 2, 1;
  DynamicTv::Problem d(2, 1, N);
  d.u_min = p.u_min, d.u_max = p.u_max, d.x_min = p.x_min, d.x_max = p.x_max;
  REQUIRE(fixed.setup(p).ok());
  REQUIRE(dynamic.setup(d).ok());
  const Eigen::MatrixXd x_ref = Eigen::MatrixXd::Zero(2, N + 1);
  set_stages(fixed, 0, N, x_ref, 0.0);
  set_stages(dynamic, 0, N, x_ref, 0.0);
  Vector2d x(0.8, 0.2);
  Eigen::VectorXd x_dynamic(2);
  const Eigen::Matrix2d Q = Eigen::Vector2d(1 + 0.1 * (N - 1), 0.5).asDiagonal();
  long allocations = 0;
  bool ok = true;
  int saturated = 0;
  for (int t = 0; t < 60; ++t) {
    x_dynamic = x;
    allocations += ctrl_test::count_allocations([&] {
      ok = fixed.solve(x).ok() && dynamic.solve(x_dynamic).ok();
      // The next step's horizon: stages t + 1 … t + N.
      const auto s = time_varying_stage(t + N);
      fixed.shift_stages();
      dynamic.shift_stages();
      ok = ok &&
           fixed.set_stage(N - 1, s.A, s.B, s.c, Q, Input(0.2), Vector2d::Zero(), Input(0)).ok();
      ok = ok &&
           dynamic.set_stage(N - 1, s.A, s.B, s.c, Q, Input(0.2), Vector2d::Zero(), Input(0)).ok();
    });
    REQUIRE(ok);
    CHECK((fixed.plan().inputs - dynamic.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
    CHECK(std::abs(fixed.plan().u0()(0)) <= 0.5 + 1e-12);
    if (std::abs(fixed.plan().u0()(0)) >= 0.5 - 1e-12) ++saturated;
    const auto now = time_varying_stage(t);  // the plant is the model's stage t
    x = now.A * x + now.B * fixed.plan().u0() + now.c;
  }
  CHECK(allocations == 0);
  CHECK(x.norm() < 0.1);  // regulated against the drift and the push
  CHECK(saturated > 0);   // with the input bound active on the way
}

TEST_CASE("time-varying MPC failures") {
  Tv mpc;
  const auto message = [](const ctrl::Outcome& o) { return std::string(o.message()); };
  CHECK(message(mpc.solve(Vector2d::Zero())) == "setup has not succeeded");
  CHECK(message(mpc.set_stage(0, Matrix2d::Identity(), Vector2d::Zero(), Vector2d::Zero(),
                              Matrix2d::Identity(), Input(1), Vector2d::Zero(), Input(0))) ==
        "setup has not succeeded");
  Tv::Problem p;
  p.u_min << 1;
  p.u_max << -1;
  CHECK(message(mpc.setup(p)) == "u_min, u_max: a bound is NaN or crossed");
  p = Tv::Problem();
  p.horizon = 7;
  CHECK(message(mpc.setup(p)) == "the horizon must be N");
  p = Tv::Problem();
  p.terminal_radius = -1;
  CHECK(message(mpc.setup(p)) == "r_N is negative or NaN");
  REQUIRE(mpc.setup(Tv::Problem()).ok());
  const auto set = [&](ctrl::Index k, const Matrix2d& A, const Matrix2d& Q, double r) {
    return message(mpc.set_stage(k, A, Vector2d(0, 1), Vector2d::Zero(), Q, Input(r),
                                 Vector2d::Zero(), Input(0)));
  };
  CHECK(set(8, Matrix2d::Identity(), Matrix2d::Identity(), 1) == "the stage must be in 0 … N−1");
  CHECK(set(-1, Matrix2d::Identity(), Matrix2d::Identity(), 1) == "the stage must be in 0 … N−1");
  Matrix2d bad = Matrix2d::Identity();
  bad(0, 1) = std::nan("");
  CHECK(set(0, bad, Matrix2d::Identity(), 1) == "a stage matrix or reference is not finite");
  bad << 1, 0.5, 0, 1;
  CHECK(set(0, Matrix2d::Identity(), bad, 1) == "Q and R must be symmetric");
  CHECK(message(mpc.set_terminal(Eigen::MatrixXd::Identity(3, 3), Vector2d::Zero())) ==
        "Qf must be nx by nx and x_ref nx");
  CHECK(message(mpc.set_stage(0, Eigen::MatrixXd::Identity(3, 3), Vector2d(0, 1), Vector2d::Zero(),
                              Matrix2d::Identity(), Input(1), Vector2d::Zero(), Input(0))) ==
        "A must be nx by nx, B nx by nu, c nx, Q nx by nx, R nu by nu, x_ref nx, u_ref nu");
  // A negative R at one stage makes the condensed Hessian indefinite: NotConvex, and the
  // fall-back holds the reference input.
  REQUIRE(set(3, Matrix2d::Identity(), Matrix2d::Identity(), -5).empty());
  const ctrl::Outcome out = mpc.solve(Vector2d(1, 0));
  CHECK(out.status() == Status::NotConvex);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.isZero(0));
  CHECK(mpc.solve(Vector2d(std::nan(""), 0)).status() == Status::InvalidInput);
  // A fixed stage again: the next step solves.
  REQUIRE(set(3, Matrix2d::Identity(), Matrix2d::Identity(), 1).empty());
  CHECK(mpc.solve(Vector2d(1, 0)).ok());
}

TEST_CASE("a prediction that breaks a hard constraint beyond the QP's rounding fails (fuzz)") {
  // The last stage has A₂₂ = 2.4e77: the rows of x_N need x_{N−1,2} to 78 digits, and the QP met
  // them with a plan whose x_{N,2} is 1.3e61 against |x₂| ≤ 1 (reported Ok).
  DynamicTv::Problem p(2, 1, 4);
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -std::numeric_limits<double>::infinity(), -1;
  p.x_max << std::numeric_limits<double>::infinity(), 1;
  p.terminal_radius = 2;
  DynamicTv mpc;
  REQUIRE(mpc.setup(p).ok());
  Matrix2d A, Q;
  A << 1, 0.125, 0, 1;
  Q << 1, 0, 0, 0.25;
  for (int k = 0; k < 3; ++k)
    REQUIRE(mpc.set_stage(k, A, Vector2d(0, 0.125), Vector2d(0, 0.0625 * k), Q, Input(0.125),
                          Vector2d::Zero(), Input(0))
                .ok());
  Matrix2d last_A, last_Q;
  last_A << 0, -4, 0.0625, 2.3521687147705287e77;
  last_Q << -4, -4, -4, 0;
  REQUIRE(mpc.set_stage(3, last_A, Vector2d::Zero(), Vector2d(1, 0), last_Q, Input(1),
                        Vector2d(0, -3.9375), Input(1))
              .ok());
  Matrix2d Qf = Matrix2d::Zero();
  Qf(0, 0) = 0.125;  // no weight on x_{N,2}, so the Hessian stays well conditioned
  REQUIRE(mpc.set_terminal(Qf, Vector2d(1, 0)).ok());
  mpc.set_start(ctrl::MpcStart::Cold);
  const ctrl::Outcome out = mpc.solve(Vector2d(1, 0));
  if (out.ok()) {
    CHECK(mpc.plan().states.row(1).cwiseAbs().maxCoeff() <= 1 + 1e-6);
  } else {
    CHECK(out.status() == Status::NumericalFailure);
    CHECK(std::string(out.message()) ==
          "the predicted states break a hard constraint beyond the QP's rounding");
    CHECK(mpc.plan().fallback);
  }
}
