// DeltaUMpc (eqs. 3.58–3.61): offset-free tracking of a constant reference against the steady
// state in closed form, optimality of the condensed plan against a direct simulation of the
// cost, constraints on u and δu in closed loop, the (t, x) policy form in closed loop with
// ctrl::simulate, Eigen-expression arguments, and an allocation-free step.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/mpc/delta_u_mpc.hpp>
#include <limits>
#include <random>
#include <string>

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

// The cost of eq. 3.61 (the book's, without the ½) of an increment sequence, by simulating
// x_{k+1} = A x_k + B u_k.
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
  const ctrl::Outcome plan_step =
      mpc.solve(x0, Eigen::Matrix<double, 1, 1>(0.3), Eigen::Matrix<double, 1, 1>(1.0));
  const auto& plan = mpc.plan();
  REQUIRE(plan_step.status() == Status::Ok);
  Eigen::Matrix<double, 15, 1> du;
  double before = 0.3;
  for (int k = 0; k < 15; ++k)
    du(k) = plan.inputs(0, k) - before, before = plan.inputs(0, k);
  const double best = simulated_cost(p, x0, 0.3, 1.0, du);
  CHECK(plan.cost == Approx(0.5 * best).epsilon(1e-12));  // the ½-weighted convention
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
  // Steady state in closed form: x = A x + B u and C x = x_1 = r, so (x_2, u) solve the two
  // rows (1 − a11) r − a12 x_2 − b1 u = 0 and −a21 r + (1 − a22) x_2 − b2 u = 0 (Cramer's rule).
  const double a11 = p.A(0, 0), a12 = p.A(0, 1), a21 = p.A(1, 0), a22 = p.A(1, 1);
  const double b1 = p.B(0), b2 = p.B(1);
  const double rhs1 = -(1 - a11) * r, rhs2 = a21 * r, det = a12 * b2 + b1 * (1 - a22);
  const double x2_steady = (b1 * rhs2 - b2 * rhs1) / det;
  const double u_steady = (-a12 * rhs2 - (1 - a22) * rhs1) / det;
  Vector2d x(0, 0);
  Eigen::Matrix<double, 1, 1> u(0.0);
  double max_du = 0, max_u = 0;
  for (int t = 0; t < 300; ++t) {
    const ctrl::Outcome plan_step = mpc.solve(x, u, Eigen::Matrix<double, 1, 1>(r));
    const auto& plan = mpc.plan();
    REQUIRE(plan_step.status() == Status::Ok);
    max_du = std::max(max_du, std::abs(plan.u0()(0) - u(0)));
    u = plan.u0();
    max_u = std::max(max_u, std::abs(u(0)));
    x = p.A * x + p.B * u;
  }
  CHECK((p.C * x)(0) == Approx(r).margin(1e-9));
  CHECK(u(0) == Approx(u_steady).margin(1e-9));
  CHECK(x(1) == Approx(x2_steady).margin(1e-9));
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
  const ctrl::Outcome plan_step = mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(0.0), ramp);
  const auto& plan = mpc.plan();
  REQUIRE(plan_step.status() == Status::Ok);
  CHECK(plan.states.row(1).maxCoeff() <= 0.5 + 1e-9);
  CHECK(plan.states.row(1).maxCoeff() >= 0.5 - 1e-9);  // the bound binds while chasing the ramp
}

TEST_CASE("delta-u failures: invalid data and an infeasible step fall back") {
  Mpc mpc;
  CHECK(
      mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(1.0))
          .status() == Status::InvalidInput);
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
  const ctrl::Outcome plan_step =
      mpc.solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(3.0), Eigen::Matrix<double, 1, 1>(0.0));
  const auto& plan = mpc.plan();
  CHECK(plan_step.status() == Status::Infeasible);
  CHECK(plan.fallback);
  CHECK(plan.u0()(0) == 3.0);  // no plan yet: hold the last input

  // A state whose predicted cost overflows while the (bounded) QP stays finite:
  // NumericalFailure, holding the last input.
  Mpc::Problem bounded = plant();
  bounded.du_min << -0.1;
  bounded.du_max << 0.1;
  Mpc fresh;
  REQUIRE(fresh.setup(bounded).ok());
  REQUIRE(
      fresh
          .solve(Vector2d(0, 0), Eigen::Matrix<double, 1, 1>(0.5), Eigen::Matrix<double, 1, 1>(0.0))
          .ok());
  const ctrl::Outcome huge = fresh.solve(Vector2d(1e160, 0), Eigen::Matrix<double, 1, 1>(0.5),
                                         Eigen::Matrix<double, 1, 1>(0.0));
  CHECK(huge.status() == Status::NumericalFailure);
  CHECK(fresh.plan().fallback);
  CHECK(fresh.plan().u0()(0) == 0.5);
}

TEST_CASE("a delta-u plan that breaks a box beyond the QP's rounding is not Ok (fuzz finding)") {
  // B₁ = 3.7e78 and u₋₁ = −4 put offsets of 1.5e79 into the rows of x₁ ≥ 5e-119, so the state
  // bound is lost in their rounding: the QP met its rows with δu₀ = 4, inputs 0 and x₁ = −5 … −9
  // (reported Ok). A plan is Ok only if its states meet the box (x₂ = −4 stays in x₂ ≤ −3.875).
  Mpc::Problem p;
  p.A << 1, 0.25, 0, 1;
  p.B << 3.6619265544684577e78, 0;
  p.C << 0, -4;
  p.Qy << 0;
  p.R << 2;
  p.x_min << 4.9569236387383092e-119, -inf;
  p.x_max << 0.25, -3.875;
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  mpc.set_start(ctrl::MpcStart::Cold);
  const Eigen::Matrix<double, 1, 1> u_prev(-4.0), r(-4.0);
  const ctrl::Outcome out = mpc.solve(Vector2d(-4, -4), u_prev, r);
  if (out.ok()) {
    CHECK(mpc.plan().states.row(0).tail(15).minCoeff() >= -1e-6);
  } else {
    CHECK(out.status() == Status::NumericalFailure);
    CHECK(std::string(out.message()) == "the plan breaks a box beyond the QP's rounding");
    CHECK(mpc.plan().fallback);
    CHECK(mpc.plan().u0()(0) == -4.0);  // u₋₁ held
  }
  // A last input of 3.8e19 against |u| ≤ 2 puts offsets of 3.8e19 into the input rows: the QP
  // met them with u₁ = −1170 (reported Ok).
  Mpc::Problem q;
  q.A << 1, 0.25, 0, 1;
  q.B << 0.5625, 2.875;
  q.C << -4, -4;
  q.Qy << 4;
  q.R << 3.7758188115060056e19;
  q.u_min << -2;
  q.u_max << 2;
  q.x_min << -inf, -0.25;
  q.x_max << inf, 0.25;
  REQUIRE(mpc.setup(q).ok());
  mpc.set_start(ctrl::MpcStart::Cold);
  const Eigen::Matrix<double, 1, 1> huge_prev(3.7758188115060056e19), r2(-2.0);
  const ctrl::Outcome second = mpc.solve(Vector2d(-4, -4), huge_prev, r2);
  if (second.ok()) {
    CHECK(mpc.plan().inputs.cwiseAbs().maxCoeff() <= 2 + 1e-6);
  } else {
    CHECK(second.status() == Status::NumericalFailure);
    CHECK(mpc.plan().fallback);
  }
}

TEST_CASE(
    "a delta-u plan that misses a state bound by more than the QP's tolerance is not Ok "
    "(fuzz finding)") {
  // B = (−4, 1.1e5), an unstable A₂₂ = −3.94 and u₋₁ = −4 give the rows of x₁ ≥ 0.4375 terms of
  // about 1e8 over 5 stages. The QP met them to its primal tolerance (1e-10 of their terms) with
  // x₁ = 0.43743 at the last stage, a miss of 7e-5 (reported Ok).
  using DynamicMpc =
      ctrl::DeltaUMpc<double, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic>;
  DynamicMpc::Problem p(2, 1, 1, 5);
  p.A << 1, 0.125, 0, -3.9375;
  p.B << -4, 111648.14477444066;
  p.C << 0.125, 1;
  p.Qy << 0;
  p.x_min(0) = 0.4375;
  DynamicMpc mpc;
  REQUIRE(mpc.setup(p).ok());
  mpc.set_start(ctrl::MpcStart::Cold);
  Eigen::VectorXd x(2), u_prev = Eigen::VectorXd::Constant(1, -4.0);
  x << 1, -4;
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(1, -4.0);
  const ctrl::Outcome out = mpc.solve(x, u_prev, r);
  if (out.ok()) {
    CHECK(mpc.plan().states.row(0).tail(5).minCoeff() >= 0.4375 - 1e-6);
  } else {
    CHECK(out.status() == Status::NumericalFailure);
    CHECK(std::string(out.message()) == "the plan breaks a box beyond the QP's rounding");
    CHECK(mpc.plan().fallback);
    CHECK(mpc.plan().u0()(0) == -4.0);  // u₋₁ held
  }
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
      ok = ok && mpc.solve(x, u, r).ok();
      u = mpc.plan().u0();
      x = p.A * x + p.B * u;
    }
  });
  CHECK(allocations == 0);
  CHECK(ok);
}

namespace {
// The continuous plant ẋ₁ = x₂, ẋ₂ = −x₁ − 0.5 x₂ + u (a damped spring-mass), whose zero-order
// hold discretization is the model of the MPC below.
struct SpringMass {
  static constexpr int nx = 2, nu = 1;
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& u) const {
    return ctrl::Vector<T, 2>(x(1), -x(0) - T(0.5) * x(1) + u(0));
  }
};
}  // namespace

TEST_CASE("DeltaUMpc as a policy: offset-free tracking in closed loop with ctrl::simulate") {
  Matrix2d Ac;
  Ac << 0, 1, -1, -0.5;
  const double dt = 0.1;
  const auto d = ctrl::discretize_zoh(Ac, Vector2d(0, 1), dt);
  REQUIRE(d.ok());
  Mpc::Problem p;
  p.A = d->A;
  p.B = d->B;
  p.C << 1, 0;
  p.Qy << 10;
  p.R << 0.1;
  p.u_min << -2;
  p.u_max << 2;
  p.du_min << -0.2;
  p.du_max << 0.2;
  Mpc mpc;
  REQUIRE(mpc.setup(p).ok());
  CHECK(mpc.last_input()(0) == 0.0);  // zero until set
  const double r = 0.8, u_start = 0.1;
  REQUIRE(mpc.set_reference(Eigen::Matrix<double, 1, 1>(r)).ok());
  REQUIRE(mpc.set_last_input(Eigen::Matrix<double, 1, 1>(u_start)).ok());
  const auto sim = ctrl::simulate(SpringMass{}, mpc, Vector2d(0, 0), 20.0, dt, 20);
  REQUIRE(sim.ok());
  REQUIRE(sim->u.size() == 200);
  // The same loop by hand on the discrete model: the policy remembered the input it applied.
  Mpc manual;
  REQUIRE(manual.setup(p).ok());
  Vector2d x(0, 0);
  Eigen::Matrix<double, 1, 1> u(u_start);
  double max_du = 0;
  for (std::size_t k = 0; k < sim->u.size(); ++k) {
    REQUIRE(manual.solve(x, u, Eigen::Matrix<double, 1, 1>(r)).ok());
    max_du = std::max(max_du, std::abs(manual.plan().u0()(0) - u(0)));
    u = manual.plan().u0();
    CHECK(sim->u[k](0) == Approx(u(0)).margin(1e-6));
    x = p.A * x + p.B * u;
  }
  CHECK(max_du <= 0.2 + 1e-12);
  CHECK(max_du >= 0.2 - 1e-9);  // the increment bound was active at the start
  // Offset-free: y = r and, at the steady state of the spring, u = x₁ = r.
  CHECK(sim->x.back()(0) == Approx(r).margin(1e-6));
  CHECK(sim->x.back()(1) == Approx(0.0).margin(1e-6));
  CHECK(sim->u.back()(0) == Approx(r).margin(1e-6));
  CHECK(mpc.last_input()(0) == sim->u.back()(0));
  CHECK(mpc.reference()(0, 14) == r);
}

TEST_CASE("DeltaUMpc takes Eigen expressions and names a wrong argument") {
  const Mpc::Problem p = plant();
  Mpc mpc, reference;
  REQUIRE(mpc.setup(p).ok());
  REQUIRE(reference.setup(p).ok());
  const Vector2d x(0.2, -0.1);
  const Eigen::Matrix<double, 1, 1> u(0.3), r(1.0);
  REQUIRE(reference.solve(x, u, r).ok());
  // Expressions and run-time sized vectors of the right sizes give the same plan.
  const Eigen::VectorXd x_dynamic = x;
  REQUIRE(mpc.solve(0.5 * (2.0 * x_dynamic), u + Eigen::Matrix<double, 1, 1>::Zero(),
                    Eigen::Matrix<double, 1, 15>::Constant(1.0))
              .ok());
  CHECK((mpc.plan().inputs - reference.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
  const ctrl::Outcome short_x = mpc.solve(Eigen::VectorXd::Zero(3), u, r);
  CHECK(short_x.status() == Status::InvalidInput);
  CHECK(std::string(short_x.message()).find("x must have Nx entries") != std::string::npos);
  CHECK(mpc.plan().fallback);
  const ctrl::Outcome wide_r = mpc.solve(x, u, Eigen::MatrixXd::Zero(1, 3));
  CHECK(wide_r.status() == Status::InvalidInput);
  CHECK(std::string(wide_r.message()).find("reference") != std::string::npos);
  CHECK(mpc.set_reference(Eigen::MatrixXd::Zero(2, 15)).status() == Status::InvalidInput);
  CHECK(mpc.set_reference(Eigen::Matrix<double, 1, 1>(inf)).status() == Status::InvalidInput);
  CHECK(mpc.set_last_input(Eigen::VectorXd::Zero(2)).status() == Status::InvalidInput);
  CHECK(mpc.set_last_input(Eigen::Matrix<double, 1, 1>(std::nan(""))).status() ==
        Status::InvalidInput);
  CHECK(mpc.set_reference(Eigen::MatrixXd::Constant(1, 15, 0.5)).ok());
  CHECK(mpc.reference()(0, 3) == 0.5);
}

TEST_CASE("a run-time sized DeltaUMpc plans as the fixed one, allocation-free after setup") {
  using DynamicMpc =
      ctrl::DeltaUMpc<double, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic>;
  Mpc::Problem p = plant();
  p.u_min << -1;
  p.u_max << 1;
  p.du_min << -0.2;
  p.du_max << 0.2;
  DynamicMpc::Problem d(2, 1, 1, 15);
  d.A = p.A, d.B = p.B, d.C = p.C, d.Qy = p.Qy, d.R = p.R;
  d.u_min = p.u_min, d.u_max = p.u_max, d.du_min = p.du_min, d.du_max = p.du_max;
  Mpc fixed;
  DynamicMpc dynamic;
  CHECK(dynamic.set_reference(Eigen::VectorXd::Ones(1)).status() ==
        Status::InvalidInput);  // run-time sizes are known after setup
  REQUIRE(fixed.setup(p).ok());
  REQUIRE(dynamic.setup(d).ok());
  Vector2d x(0, 0);
  Eigen::Matrix<double, 1, 1> u(0.0);
  Eigen::VectorXd x_dynamic(2), u_dynamic(1), r_dynamic = Eigen::VectorXd::Constant(1, 0.7);
  const DynamicMpc::Reference stages = DynamicMpc::Reference::Constant(1, 15, 0.7);
  long allocations = 0;
  bool ok = true;
  for (int t = 0; t < 60; ++t) {
    REQUIRE(fixed.solve(x, u, Eigen::Matrix<double, 1, 1>(0.7)).ok());
    x_dynamic = x, u_dynamic = u;
    allocations += ctrl_test::count_allocations([&] {
      ok = t % 2 == 0 ? dynamic.solve(x_dynamic, u_dynamic, r_dynamic).ok()
                      : dynamic.solve(x_dynamic, u_dynamic, stages).ok();
    });
    REQUIRE(ok);
    CHECK((fixed.plan().inputs - dynamic.plan().inputs).lpNorm<Eigen::Infinity>() <= 1e-12);
    CHECK(fixed.plan().iterations == dynamic.plan().iterations);
    u = fixed.plan().u0();
    x = p.A * x + p.B * u;
  }
  CHECK(allocations == 0);
  CHECK(x(0) == Approx(0.7).margin(1e-6));  // offset-free at run-time sizes too
  d.C.resize(1, 3);
  d.C.setZero();
  CHECK(std::string(dynamic.setup(d).message()) == "C must have nx columns");
  auto wrong_horizon = p;
  wrong_horizon.horizon = 3;
  CHECK(std::string(fixed.setup(wrong_horizon).message()) == "the horizon must be N");
}
