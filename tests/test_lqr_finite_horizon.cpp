// Discrete finite-horizon LQR (eqs. 3.19–3.20, 3.24–3.26) through the Riccati engine: against the
// book's recursions written out directly, its statuses, and fixed against run-time sizes (long
// horizons against dare are in test_lqr_finite_horizon_are.cpp). The time-invariant recursion,
// the allocation test and the comparison with run-time sizes share the fixed size 2 × 2 (as many
// states as inputs: every matrix of the recursion then has one type, which makes the fixed size
// much cheaper to compile); the other tests have run-time sizes, so that this file compiles two
// instantiations of the recursion, not one per problem size.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/finite_horizon.hpp"
#include "support/allocation_counter.hpp"
#include "support/lqr_random_matrices.hpp"
#include "support/lqr_reference.hpp"

namespace {

template <int R, int C>
using Mat = ctrl::Matrix<double, R, C>;
using ctrl_test::inverse2;
using ctrl_test::mat;
using ctrl_test::max_abs;
using ctrl_test::mul;
using ctrl_test::random_dynamic_matrix;
using ctrl_test::random_dynamic_spd;
using ctrl_test::tr;
using Eigen::MatrixXd;

}  // namespace

TEST_CASE("time-invariant recursion matches eqs. 3.19-3.20 written out", "[finite_horizon]") {
  std::mt19937 rng(1);
  const int N = 30;
  const MatrixXd A = random_dynamic_matrix(rng, 2, 2, 0.6);
  const MatrixXd B = random_dynamic_matrix(rng, 2, 2);
  const MatrixXd Q = random_dynamic_spd(rng, 2, 0.1);
  const MatrixXd R = random_dynamic_spd(rng, 2, 0.5);
  const MatrixXd Qf = random_dynamic_spd(rng, 2, 0.0);
  const Mat<2, 2> Af = A, Bf = B, Qfix = Q, Rf = R, Qff = Qf;
  const auto designed = ctrl::finite_horizon_lqr(N, Af, Bf, Qfix, Rf, Qff);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 2, 2>& rec = designed.value();
  MatrixXd P = Qf;
  CHECK(max_abs(MatrixXd(rec.P(N)) - P) == 0);
  for (int t = N - 1; t >= 0; --t) {
    const MatrixXd BtP = mul(tr(B), P);
    const MatrixXd M = inverse2(R + mul(BtP, B));
    const MatrixXd K = mul(M, BtP, A);                                 // (3.20)
    P = Q + mul(tr(A), P, A) - mul(tr(A), mul(P, B), M, mul(BtP, A));  // (3.19)
    CHECK(max_abs(MatrixXd(rec.K(t)) - K) < 1e-10 * std::max(1.0, max_abs(K)));
    CHECK(max_abs(MatrixXd(rec.P(t)) - P) < 1e-10 * std::max(1.0, max_abs(P)));
    CHECK(rec.k(t).norm() == 0);
    CHECK(rec.p(t).norm() == 0);
  }
  // The reported cost is ½-weighted: the closed loop's ½x_NᵀQf x_N + Σ ½(xᵀQx + uᵀRu) from x0
  // is the cost-to-go ½x0ᵀP_0x0, half of the book's x0ᵀP_0x0 (eqs. 3.17–3.19).
  const auto policy = rec.policy(0.1);
  REQUIRE(policy.ok());
  const MatrixXd x0 = random_dynamic_matrix(rng, 2, 1);
  MatrixXd x = x0;
  double J = 0;
  for (int t = 0; t < N; ++t) {
    const MatrixXd u = policy.value()(0.1 * t, Mat<2, 1>(x));
    CHECK((u + mul(rec.K(t), x)).norm() <= 1e-15 * std::max(1.0, u.norm()));
    J += 0.5 * (mul(tr(x), Q, x) + mul(tr(u), R, u))(0, 0);
    x = mul(A, x) + mul(B, u);
  }
  J += 0.5 * mul(tr(x), Qf, x)(0, 0);
  CHECK(J == Approx(0.5 * mul(tr(x0), rec.P(0), x0)(0, 0)).epsilon(1e-12));
  CHECK(rec.cost_to_go(0, Mat<2, 1>(x0)) == Approx(J).epsilon(1e-12));
}

TEST_CASE("finite_horizon_lqr takes Eigen expressions", "[finite_horizon]") {
  const MatrixXd A = mat(2, 2, {1.0, 0.1, 0.0, 1.0});
  const MatrixXd B = mat(2, 1, {0.0, 0.1});
  const MatrixXd R = MatrixXd::Constant(1, 1, 2.0);
  const MatrixXd I = MatrixXd::Identity(2, 2);
  const auto expression =
      ctrl::finite_horizon_lqr(20, A, B, MatrixXd::Identity(2, 2), 0.5 * R, 3.0 * I);
  const MatrixXd Rh = 0.5 * R, Qf = 3.0 * I;
  const auto plain = ctrl::finite_horizon_lqr(20, A, B, I, Rh, Qf);
  REQUIRE(expression.ok());
  REQUIRE(plain.ok());
  for (Eigen::Index t = 0; t < 20; ++t)
    CHECK((expression->K(t).array() == plain->K(t).array()).all());
}

TEST_CASE("time-varying recursion with cross terms matches eqs. 3.25-3.26", "[finite_horizon]") {
  std::mt19937 rng(2);
  const int N = 12;
  using Stage = ctrl::LinearQuadraticStage<double, ctrl::Dynamic, ctrl::Dynamic>;
  std::vector<Stage> stages;
  for (int t = 0; t < N; ++t) {
    Stage s;
    s.A = random_dynamic_matrix(rng, 3, 3, 0.7);
    s.B = random_dynamic_matrix(rng, 3, 2);
    // A convex stage: [[Q, S], [Sᵀ, R]] = LLᵀ + margin on u.
    const MatrixXd L = random_dynamic_matrix(rng, 5, 5);
    MatrixXd W = mul(L, tr(L)) / 5.0;
    W.bottomRightCorner(2, 2) += MatrixXd::Identity(2, 2);
    s.Q = W.topLeftCorner(3, 3);
    s.S = W.topRightCorner(3, 2);
    s.R = W.bottomRightCorner(2, 2);
    stages.push_back(s);
  }
  const MatrixXd Qf = random_dynamic_spd(rng, 3, 0.2);
  const auto designed = ctrl::time_varying_lqr(
      N, [&](Eigen::Index t) -> const Stage& { return stages[std::size_t(t)]; }, Qf);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic>& rec = designed.value();
  MatrixXd P = Qf;
  for (int t = N - 1; t >= 0; --t) {
    const Stage& s = stages[std::size_t(t)];
    const MatrixXd M = s.R + mul(tr(s.B), P, s.B);
    const MatrixXd G = mul(tr(s.B), P, s.A) + tr(s.S);
    const MatrixXd K = mul(inverse2(M), G);                       // (3.25)
    P = s.Q + mul(tr(s.A), P, s.A) - mul(tr(G), inverse2(M), G);  // (3.26)
    CHECK(max_abs(rec.K(t) - K) < 1e-10 * std::max(1.0, max_abs(K)));
    CHECK(max_abs(rec.P(t) - P) < 1e-10 * std::max(1.0, max_abs(P)));
  }
}

TEST_CASE("finite-horizon LQR failure statuses", "[finite_horizon][failure]") {
  const MatrixXd A = mat(2, 2, {1.0, 0.1, 0.0, 1.0});
  const MatrixXd B = mat(2, 1, {0.0, 0.1});
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  const MatrixXd R = MatrixXd::Identity(1, 1);

  SECTION("non-finite data") {
    MatrixXd Abad = A;
    Abad(1, 0) = std::numeric_limits<double>::quiet_NaN();
    const auto out = ctrl::finite_horizon_lqr(10, Abad, B, Q, R, Q);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "A has a non-finite entry");
  }
  SECTION("non-symmetric weight") {
    MatrixXd Qbad = Q;
    Qbad(0, 1) = 0.5;
    const auto out = ctrl::finite_horizon_lqr(10, A, B, Qbad, R, Q);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "Q is not symmetric");
  }
  SECTION("no stage") {
    CHECK(ctrl::finite_horizon_lqr(0, A, B, Q, R, Q).status() == ctrl::Status::InvalidInput);
  }
  SECTION("Huu not positive definite") {
    const MatrixXd Rneg = -R;
    const MatrixXd Qf = MatrixXd::Zero(2, 2);
    const auto out = ctrl::finite_horizon_lqr(10, A, B, Q, Rneg, Qf);
    CHECK(out.status() == ctrl::Status::NotConvex);
    CHECK(out->failed_stage() == 9);
    CHECK(out->policy(0.1).status() == ctrl::Status::InvalidInput);
  }
  SECTION("dynamic sizes that do not fit") {
    const MatrixXd Bwrong = MatrixXd::Zero(3, 1);
    const auto out = ctrl::finite_horizon_lqr(5, A, Bwrong, Q, R, Q);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "B must have nx rows and nu columns");
    const MatrixXd Swrong = MatrixXd::Zero(2, 2);
    const auto cross = ctrl::finite_horizon_lqr(5, A, B, Q, R, Swrong, Q);
    CHECK(std::string(cross.message()) == "S must have nx rows and nu columns");
  }
}

TEST_CASE("dynamic sizes match fixed ones and fixed sizes do not allocate",
          "[finite_horizon][dynamic][alloc]") {
  std::mt19937 rng(6);
  const Mat<2, 2> A = random_dynamic_matrix(rng, 2, 2, 0.6);
  const Mat<2, 2> B = random_dynamic_matrix(rng, 2, 2);
  const Mat<2, 2> Q = random_dynamic_spd(rng, 2, 0.1);
  const Mat<2, 2> R = random_dynamic_spd(rng, 2, 0.5);
  const auto designed = ctrl::finite_horizon_lqr(40, A, B, Q, R, Q);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 2, 2>& rec = designed.value();
  // The in-place re-solve and the policy's evaluation allocate nothing with fixed sizes.
  ctrl::RiccatiRecursion<double, 2, 2> again(40);
  auto stage = ctrl::AffineQuadraticStage<double, 2, 2>::zero();
  stage.A = A;
  stage.B = B;
  stage.Q = Q;
  stage.R = R;
  const auto policy = rec.policy(0.1);
  REQUIRE(policy.ok());
  ctrl::Outcome out;
  Mat<2, 1> sum = Mat<2, 1>::Zero();
  const long allocations = ctrl_test::count_allocations([&] {
    out = again.solve(
        [&](Eigen::Index) -> const auto& { return stage; }, Q, Mat<2, 1>::Zero().eval(), 0.0);
    for (int i = 0; i < 40; ++i)
      sum += policy.value()(0.1 * i, A.col(i % 2));
  });
  CHECK(allocations == 0);
  REQUIRE(out.ok());
  CHECK(sum.allFinite());
  for (Eigen::Index t = 0; t < 40; ++t)
    CHECK((again.K(t).array() == rec.K(t).array()).all());
  const MatrixXd Ad = A, Bd = B, Qd = Q, Rd = R;
  const auto dynamic = ctrl::finite_horizon_lqr(40, Ad, Bd, Qd, Rd, Qd);
  REQUIRE(dynamic.ok());
  const ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic>& drec = dynamic.value();
  for (Eigen::Index t = 0; t < 40; ++t)
    CHECK(max_abs(MatrixXd(rec.K(t)) - drec.K(t)) < 1e-12 * max_abs(drec.K(t)));
}
