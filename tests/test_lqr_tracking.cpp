// LQR tracking (eqs. 3.38 and 3.44): the AffinePolicy u = (ū_t − k_t) − K_t (x − x̄_t) built by
// linearizing along a nominal trajectory, checked against the finite-horizon recursion, against
// rolled-out costs, against the linear prediction of the deviations, and under simulate.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/lqr/finite_horizon.hpp"
#include "ctrl/lqr/tracking.hpp"
#include "ctrl/model/discretize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/pendulum.hpp"
#include "support/allocation_counter.hpp"

namespace {

using V2 = ctrl::Vector<double, 2>;
using V1 = ctrl::Vector<double, 1>;
using M2 = ctrl::Matrix<double, 2, 2>;
using M1 = ctrl::Matrix<double, 1, 1>;
using States = std::vector<V2, Eigen::aligned_allocator<V2>>;
using Inputs = std::vector<V1, Eigen::aligned_allocator<V1>>;

// A discrete linear map x⁺ = A x + B u, templated on the scalar like every model.
struct LinearMap {
  M2 A = (M2() << 1.0, 0.1, 0.3, 0.95).finished();
  ctrl::Matrix<double, 2, 1> B = (ctrl::Matrix<double, 2, 1>() << 0.0, 0.1).finished();
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& u) const {
    return A.cast<T>() * x + B.cast<T>() * u;
  }
};

// A map whose AutoDiff Jacobian at x = 0 is 0/0.
struct Blowup {
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& u) const {
    using std::sqrt;
    return ctrl::Vector<T, 2>(sqrt(x(0) * x(0)) + u(0), x(1));
  }
};

const M2 kQ = (M2() << 2.0, 0.0, 0.0, 0.5).finished();
const M1 kR = M1::Constant(0.1);
const M2 kQf = (M2() << 5.0, 1.0, 1.0, 3.0).finished();

// A feasible nominal: ū_t = sin(0.3 t) rolled through f from x̄_0.
template <class F>
void feasible_nominal(const F& f, int N, States& xs, Inputs& us) {
  xs.assign(1, V2(0.2, -0.1));
  us.clear();
  for (int t = 0; t < N; ++t) {
    us.push_back(V1(std::sin(0.3 * t)));
    xs.push_back(f(xs.back(), us.back()));
  }
}

// Σ ½δxᵀQδx + ½δuᵀRδu + ½δx_NᵀQf δx_N of the closed loop on f from x0.
template <class F, class Policy>
double closed_loop_cost(const F& f, const Policy& policy, const States& xs, const Inputs& us,
                        const V2& x0, double dt) {
  V2 x = x0;
  double J = 0;
  for (std::size_t t = 0; t < us.size(); ++t) {
    const V1 u = policy(dt * double(t), x);
    const V2 dx = x - xs[t];
    const V1 du = u - us[t];
    J += 0.5 * dx.dot(kQ * dx) + 0.5 * du.dot(kR * du);
    x = f(x, u);
  }
  const V2 dx = x - xs.back();
  return J + 0.5 * dx.dot(kQf * dx);
}

}  // namespace

TEST_CASE("tracking a feasible nominal of a linear map is finite-horizon LQR", "[tracking]") {
  const LinearMap f;
  const int N = 40;
  const double dt = 0.1;
  States xs;
  Inputs us;
  feasible_nominal(f, N, xs, us);
  const auto policy = ctrl::tracking_lqr(f, xs, us, dt, kQ, kR, kQf);
  REQUIRE(policy.ok());
  const auto designed = ctrl::finite_horizon_lqr(N, f.A, f.B, kQ, kR, kQf);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 2, 1>& rec = designed.value();
  REQUIRE(policy->horizon() == N);
  for (Eigen::Index t = 0; t < N; ++t) {
    CHECK((policy->gain(t) - rec.K(t)).norm() < 1e-12 * rec.K(t).norm());
    // Without defects k_t = 0: the nominal input is ū_t itself.
    CHECK(policy->nominal_input(t) == us[std::size_t(t)]);
    CHECK(policy->nominal_state(t) == xs[std::size_t(t)]);
  }
  // The deviations are exactly linear, so the closed-loop cost is the ½-weighted ½δx0ᵀP_0δx0 of
  // the independent finite-horizon design.
  const V2 x0 = xs[0] + V2(0.5, -0.3);
  const double J = closed_loop_cost(f, policy.value(), xs, us, x0, dt);
  CHECK(std::abs(J - rec.cost_to_go(0, x0 - xs[0])) < 1e-12 * J);
  // On the nominal the policy returns the nominal input.
  CHECK((policy.value()(dt * 7, xs[7]) - us[7]).norm() == 0);
  CHECK(policy->stage(dt * 7) == 7);
  CHECK(policy->stage(-1.0) == 0);
  CHECK(policy->stage(1e6) == N - 1);
}

TEST_CASE("defects of an infeasible nominal enter as the affine term of eq. 3.28", "[tracking]") {
  // A reference that is no trajectory of f: x̄_t = (sin 0.2t, 0), ū = 0.
  const LinearMap f;
  const int N = 60;
  const double dt = 0.1;
  States xs;
  Inputs us(N, V1::Zero());
  for (int t = 0; t <= N; ++t)
    xs.push_back(V2(std::sin(0.2 * t), 0.0));
  ctrl::TrackingOptions<double> with;
  with.account_for_defects = true;
  const auto affine = ctrl::tracking_lqr(f, xs, us, dt, kQ, kR, kQf, with);
  const auto plain = ctrl::tracking_lqr(f, xs, us, dt, kQ, kR, kQf);
  REQUIRE(affine.ok());
  REQUIRE(plain.ok());
  // The reference solution: the affine recursion of eq. 3.28 on the deviations, with the
  // defects c_t = f(x̄_t, ū_t) − x̄_{t+1} as its affine term.
  ctrl::RiccatiRecursion<double, 2, 1> rec(N);
  auto stage = ctrl::AffineQuadraticStage<double, 2, 1>::zero();
  stage.A = f.A;
  stage.B = f.B;
  stage.Q = kQ;
  stage.R = kR;
  const auto stage_at = [&](Eigen::Index t) -> const ctrl::AffineQuadraticStage<double, 2, 1>& {
    const auto i = std::size_t(t);
    stage.c = f(xs[i], us[i]) - xs[i + 1];
    return stage;
  };
  REQUIRE(rec.solve(stage_at, kQf, V2::Zero().eval(), 0.0).ok());
  for (Eigen::Index t = 0; t < N; ++t) {
    const auto i = std::size_t(t);
    // The feedforward k_t is folded into the nominal input; the gains do not depend on c_t.
    CHECK((affine->nominal_input(t) - (us[i] - rec.k(t))).norm() <= 1e-12);
    CHECK((affine->gain(t) - rec.K(t)).norm() <= 1e-12 * rec.K(t).norm());
    CHECK(plain->nominal_input(t) == us[i]);
    CHECK(plain->gain(t) == affine->gain(t));
  }
  CHECK((affine->nominal_input(10) - us[10]).norm() > 0);
  const V2 x0 = xs[0] + V2(0.1, 0.2);
  // The affine policy's cost is the optimum ½δx0ᵀP0δx0 + p0ᵀδx0 + β0 the recursion predicts,
  // and it beats the policy that ignores the defects.
  const double J_affine = closed_loop_cost(f, affine.value(), xs, us, x0, dt);
  const double J_plain = closed_loop_cost(f, plain.value(), xs, us, x0, dt);
  CHECK(std::abs(J_affine - rec.cost_to_go(0, x0 - xs[0])) < 1e-10 * J_affine);
  CHECK(J_affine < 0.5 * J_plain);
}

TEST_CASE("nonlinear deviations follow the linearization to second order", "[tracking]") {
  // Pendulum under an RK4 map: the closed-loop deviation from the nominal differs from the
  // linear prediction δx_{t+1} = (A_t − B_t K_t) δx_t by O(|δ|²), which holds only when the
  // Jacobians along the nominal and the sign convention u = ū − Kδx are right.
  const auto f = ctrl::discretize(ctrl::models::Pendulum{}, 0.05, ctrl::Integrator::RK4);
  const int N = 60;
  const double dt = 0.05;
  States xs;
  Inputs us;
  xs.assign(1, V2(0.3, 0.0));
  for (int t = 0; t < N; ++t) {
    us.push_back(V1(-9.0 + 2.0 * std::cos(0.1 * t)));
    xs.push_back(f(xs.back(), us.back()));
  }
  const auto policy = ctrl::tracking_lqr(f, xs, us, dt, kQ, kR, kQf);
  REQUIRE(policy.ok());
  auto prediction_error = [&](double delta) {
    V2 x = xs[0] + delta * V2(1.0, -1.0);
    V2 dx_lin = x - xs[0];
    double worst = 0;
    for (int t = 0; t < N; ++t) {
      const auto J = ctrl::linearize(f, xs[std::size_t(t)], us[std::size_t(t)]);
      const auto& K = policy->gain(t);
      x = f(x, policy.value()(dt * t, x));
      dx_lin = (J.A - J.B * K) * dx_lin;
      worst = std::max(worst, (x - xs[std::size_t(t) + 1] - dx_lin).norm());
    }
    return worst;
  };
  const double e1 = prediction_error(1e-2), e2 = prediction_error(5e-3);
  CHECK(e1 > 0);
  CHECK(e1 / e2 == Approx(4.0).epsilon(0.1));
}

TEST_CASE("simulate runs the tracking policy on the continuous model", "[tracking][simulate]") {
  const ctrl::models::Pendulum pendulum;
  const double dt = 0.05;
  const auto f = ctrl::discretize(pendulum, dt, ctrl::Integrator::RK4);
  const int N = 80;
  States xs;
  Inputs us;
  xs.assign(1, V2(0.3, 0.0));
  for (int t = 0; t < N; ++t) {
    us.push_back(V1(-9.0 + 2.0 * std::cos(0.1 * t)));
    xs.push_back(f(xs.back(), us.back()));
  }
  const auto policy = ctrl::tracking_lqr(f, xs, us, dt, kQ, kR, kQf);
  REQUIRE(policy.ok());
  const V2 x0 = xs[0] + V2(0.2, -0.3);
  const auto closed = ctrl::simulate(pendulum, policy.value(), x0, dt * N, dt, 10);
  const auto open = ctrl::simulate(
      pendulum, [&](double t, const V2&) { return us[std::size_t(policy->stage(t))]; }, x0, dt * N,
      dt, 10);
  REQUIRE(closed.ok());
  REQUIRE(open.ok());
  const double closed_error = (closed->x.back() - xs.back()).norm();
  const double open_error = (open->x.back() - xs.back()).norm();
  CHECK(closed_error < 1e-2);
  CHECK(open_error > 100 * closed_error);
}

TEST_CASE("evaluating the tracking policy allocates nothing", "[tracking][alloc]") {
  const LinearMap f;
  States xs;
  Inputs us;
  feasible_nominal(f, 20, xs, us);
  const auto policy = ctrl::tracking_lqr(f, xs, us, 0.1, kQ, kR, kQf);
  REQUIRE(policy.ok());
  V1 sum = V1::Zero();
  const V2 x(0.1, 0.2);
  const long allocations = ctrl_test::count_allocations([&] {
    for (int i = 0; i < 20; ++i)
      sum += policy.value()(0.1 * i, x);
  });
  CHECK(allocations == 0);
  CHECK(sum.allFinite());
}

TEST_CASE("tracking failure statuses", "[tracking][failure]") {
  const LinearMap f;
  States xs;
  Inputs us;
  feasible_nominal(f, 10, xs, us);
  SECTION("no stage or mismatched lengths") {
    CHECK(ctrl::tracking_lqr(f, States(1, V2::Zero()), Inputs{}, 0.1, kQ, kR, kQf).status() ==
          ctrl::Status::InvalidInput);
    xs.pop_back();
    CHECK(ctrl::tracking_lqr(f, xs, us, 0.1, kQ, kR, kQf).status() == ctrl::Status::InvalidInput);
  }
  SECTION("bad dt") {
    CHECK(ctrl::tracking_lqr(f, xs, us, 0.0, kQ, kR, kQf).status() == ctrl::Status::InvalidInput);
  }
  SECTION("non-finite nominal") {
    xs[4](1) = std::numeric_limits<double>::quiet_NaN();
    const auto out = ctrl::tracking_lqr(f, xs, us, 0.1, kQ, kR, kQf);
    CHECK(out.status() == ctrl::Status::InvalidInput);
  }
  SECTION("non-finite Jacobian") {
    States zero(11, V2::Zero());
    CHECK(ctrl::tracking_lqr(Blowup{}, zero, us, 0.1, kQ, kR, kQf).status() ==
          ctrl::Status::InvalidInput);
  }
  SECTION("a weight of the wrong size") {
    // With fixed sizes a wrong size is a compile error; a run-time sized weight is checked.
    const auto out = ctrl::tracking_lqr(f, xs, us, 0.1, kQ, Eigen::MatrixXd::Identity(2, 2), kQf);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "R must have nu rows and nu columns");
  }
  SECTION("R that makes Huu indefinite") {
    const M1 Rneg = M1::Constant(-100.0);
    CHECK(ctrl::tracking_lqr(f, xs, us, 0.1, kQ, Rneg, kQf).status() == ctrl::Status::NotConvex);
  }
}

TEST_CASE("tracking_lqr takes Eigen expressions as weights", "[tracking]") {
  const LinearMap f;
  States xs;
  Inputs us;
  feasible_nominal(f, 15, xs, us);
  const auto expression =
      ctrl::tracking_lqr(f, xs, us, 0.1, 2.0 * kQ, M1::Identity(), M2::Identity() * 4.0);
  const M2 Q2 = 2.0 * kQ, Qf4 = 4.0 * M2::Identity();
  const auto plain = ctrl::tracking_lqr(f, xs, us, 0.1, Q2, M1::Identity().eval(), Qf4);
  REQUIRE(expression.ok());
  REQUIRE(plain.ok());
  for (Eigen::Index t = 0; t < 15; ++t)
    CHECK(expression->gain(t) == plain->gain(t));
}
