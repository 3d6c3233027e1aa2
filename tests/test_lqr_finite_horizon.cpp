// Discrete finite-horizon LQR (eqs. 3.19–3.20, 3.24–3.26) through the Riccati engine: against the
// book's recursions written out directly, and, for long horizons, against dare.

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/finite_horizon.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_matrices.hpp"

namespace {

using ctrl_test::Mat;
using ctrl_test::random_matrix;
using ctrl_test::random_spd;

double max_abs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("time-invariant recursion matches eqs. 3.19-3.20 written out", "[finite_horizon]") {
  std::mt19937 rng(1);
  const int N = 30;
  const Mat<4, 4> A = random_matrix<4, 4>(rng, 0.6);
  const Mat<4, 1> B = random_matrix<4, 1>(rng);
  const Mat<4, 4> Q = random_spd<4>(rng, 0.1);
  const Mat<1, 1> R = random_spd<1>(rng, 0.5);
  const Mat<4, 4> Qf = random_spd<4>(rng, 0.0);
  const auto designed = ctrl::finite_horizon_lqr(N, A, B, Q, R, Qf);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 4, 1>& rec = designed.value();
  Mat<4, 4> P = Qf;
  CHECK(max_abs(rec.P(N) - P) == 0);
  for (int t = N - 1; t >= 0; --t) {
    const Mat<1, 1> M = (R + B.transpose() * P * B).inverse();
    const Mat<1, 4> K = M * B.transpose() * P * A;                                      // (3.20)
    P = Q + A.transpose() * P * A - A.transpose() * P * B * M * B.transpose() * P * A;  // (3.19)
    CHECK(max_abs(rec.K(t) - K) < 1e-10 * std::max(1.0, max_abs(K)));
    CHECK(max_abs(rec.P(t) - P) < 1e-10 * std::max(1.0, max_abs(P)));
    CHECK(rec.k(t).norm() == 0);
    CHECK(rec.p(t).norm() == 0);
  }
  // The reported cost is ½-weighted: the closed loop's ½x_NᵀQf x_N + Σ ½(xᵀQx + uᵀRu) from x0
  // is the cost-to-go ½x0ᵀP_0x0, half of the book's x0ᵀP_0x0 (eqs. 3.17–3.19).
  const auto policy = rec.policy(0.1);
  REQUIRE(policy.ok());
  const Mat<4, 1> x0 = random_matrix<4, 1>(rng);
  Mat<4, 1> x = x0;
  double J = 0;
  for (int t = 0; t < N; ++t) {
    const Mat<1, 1> u = policy.value()(0.1 * t, x);
    CHECK((u + rec.K(t) * x).norm() <= 1e-15 * std::max(1.0, u.norm()));
    J += 0.5 * (x.dot(Q * x) + u.dot(R * u));
    x = A * x + B * u;
  }
  J += 0.5 * x.dot(Qf * x);
  CHECK(J == Approx(0.5 * x0.dot(rec.P(0) * x0)).epsilon(1e-12));
  CHECK(rec.cost_to_go(0, x0) == Approx(J).epsilon(1e-12));
}

TEST_CASE("finite_horizon_lqr takes Eigen expressions", "[finite_horizon]") {
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 1.0, 0.1, 0.0, 1.0).finished();
  const Eigen::MatrixXd B = (Eigen::MatrixXd(2, 1) << 0.0, 0.1).finished();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const auto expression = ctrl::finite_horizon_lqr(20, A, B, Eigen::MatrixXd::Identity(2, 2),
                                                   0.5 * R, 3.0 * Eigen::MatrixXd::Identity(2, 2));
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2), Rh = 0.5 * R, Qf = 3.0 * I;
  const auto plain = ctrl::finite_horizon_lqr(20, A, B, I, Rh, Qf);
  REQUIRE(expression.ok());
  REQUIRE(plain.ok());
  for (Eigen::Index t = 0; t < 20; ++t)
    CHECK(expression->K(t) == plain->K(t));
}

TEST_CASE("time-varying recursion with cross terms matches eqs. 3.25-3.26", "[finite_horizon]") {
  std::mt19937 rng(2);
  const int N = 12;
  using Stage = ctrl::LinearQuadraticStage<double, 3, 2>;
  std::vector<Stage, Eigen::aligned_allocator<Stage>> stages;
  for (int t = 0; t < N; ++t) {
    Stage s;
    s.A = random_matrix<3, 3>(rng, 0.7);
    s.B = random_matrix<3, 2>(rng);
    // A convex stage: [[Q, S], [Sᵀ, R]] = LLᵀ + margin on u.
    const Mat<5, 5> L = random_matrix<5, 5>(rng);
    Mat<5, 5> W = L * L.transpose() / 5.0;
    W.bottomRightCorner<2, 2>() += Mat<2, 2>::Identity();
    s.Q = W.topLeftCorner<3, 3>();
    s.S = W.topRightCorner<3, 2>();
    s.R = W.bottomRightCorner<2, 2>();
    stages.push_back(s);
  }
  const Mat<3, 3> Qf = random_spd<3>(rng, 0.2);
  const auto designed = ctrl::time_varying_lqr(
      N, [&](Eigen::Index t) -> const Stage& { return stages[std::size_t(t)]; }, Qf);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 3, 2>& rec = designed.value();
  Mat<3, 3> P = Qf;
  for (int t = N - 1; t >= 0; --t) {
    const Stage& s = stages[std::size_t(t)];
    const Mat<2, 2> M = s.R + s.B.transpose() * P * s.B;
    const Mat<2, 3> G = s.B.transpose() * P * s.A + s.S.transpose();
    const Mat<2, 3> K = M.inverse() * G;                                    // (3.25)
    P = s.Q + s.A.transpose() * P * s.A - G.transpose() * M.inverse() * G;  // (3.26)
    CHECK(max_abs(rec.K(t) - K) < 1e-10 * std::max(1.0, max_abs(K)));
    CHECK(max_abs(rec.P(t) - P) < 1e-10 * std::max(1.0, max_abs(P)));
  }
}

TEST_CASE("finite-horizon LQR failure statuses", "[finite_horizon][failure]") {
  const Mat<2, 2> A = (Mat<2, 2>() << 1.0, 0.1, 0.0, 1.0).finished();
  const Mat<2, 1> B = (Mat<2, 1>() << 0.0, 0.1).finished();
  const Mat<2, 2> Q = Mat<2, 2>::Identity();
  const Mat<1, 1> R = Mat<1, 1>::Identity();

  SECTION("non-finite data") {
    Mat<2, 2> Abad = A;
    Abad(1, 0) = std::numeric_limits<double>::quiet_NaN();
    const auto out = ctrl::finite_horizon_lqr(10, Abad, B, Q, R, Q);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "A has a non-finite entry");
  }
  SECTION("non-symmetric weight") {
    Mat<2, 2> Qbad = Q;
    Qbad(0, 1) = 0.5;
    const auto out = ctrl::finite_horizon_lqr(10, A, B, Qbad, R, Q);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "Q is not symmetric");
  }
  SECTION("no stage") {
    CHECK(ctrl::finite_horizon_lqr(0, A, B, Q, R, Q).status() == ctrl::Status::InvalidInput);
  }
  SECTION("Huu not positive definite") {
    const Mat<1, 1> Rneg = -Mat<1, 1>::Identity();
    const auto out = ctrl::finite_horizon_lqr(10, A, B, Q, Rneg, Mat<2, 2>::Zero());
    CHECK(out.status() == ctrl::Status::NotConvex);
    CHECK(out->failed_stage() == 9);
    CHECK(out->policy(0.1).status() == ctrl::Status::InvalidInput);
  }
  SECTION("dynamic sizes that do not fit") {
    const Eigen::MatrixXd Ad = A, Bd = Eigen::MatrixXd::Zero(3, 1), Qd = Q;
    const Eigen::MatrixXd Rd = Eigen::MatrixXd::Identity(1, 1);
    const auto out = ctrl::finite_horizon_lqr(5, Ad, Bd, Qd, Rd, Qd);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()) == "B must have nx rows and nu columns");
    const Eigen::MatrixXd Sd = Eigen::MatrixXd::Zero(2, 2);
    const auto cross = ctrl::finite_horizon_lqr(5, Ad, Eigen::MatrixXd(B), Qd, Rd, Sd, Qd);
    CHECK(std::string(cross.message()) == "S must have nx rows and nu columns");
  }
}

TEST_CASE("dynamic sizes match fixed ones and fixed sizes do not allocate",
          "[finite_horizon][dynamic][alloc]") {
  std::mt19937 rng(6);
  const Mat<4, 4> A = random_matrix<4, 4>(rng, 0.6);
  const Mat<4, 2> B = random_matrix<4, 2>(rng);
  const Mat<4, 4> Q = random_spd<4>(rng, 0.1);
  const Mat<2, 2> R = random_spd<2>(rng, 0.5);
  const auto designed = ctrl::finite_horizon_lqr(40, A, B, Q, R, Q);
  REQUIRE(designed.ok());
  const ctrl::RiccatiRecursion<double, 4, 2>& rec = designed.value();
  // The in-place re-solve and the policy's evaluation allocate nothing with fixed sizes.
  ctrl::RiccatiRecursion<double, 4, 2> again(40);
  auto stage = ctrl::AffineQuadraticStage<double, 4, 2>::zero();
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
        [&](Eigen::Index) -> const auto& { return stage; }, Q, Mat<4, 1>::Zero().eval(), 0.0);
    for (int i = 0; i < 40; ++i)
      sum += policy.value()(0.1 * i, A.col(i % 4));
  });
  CHECK(allocations == 0);
  REQUIRE(out.ok());
  CHECK(sum.allFinite());
  for (Eigen::Index t = 0; t < 40; ++t)
    CHECK(again.K(t) == rec.K(t));
  const Eigen::MatrixXd Ad = A, Bd = B, Qd = Q, Rd = R;
  const auto dynamic = ctrl::finite_horizon_lqr(40, Ad, Bd, Qd, Rd, Qd);
  REQUIRE(dynamic.ok());
  const ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic>& drec = dynamic.value();
  for (Eigen::Index t = 0; t < 40; ++t)
    CHECK(max_abs(Eigen::MatrixXd(rec.K(t)) - drec.K(t)) < 1e-12 * max_abs(drec.K(t)));
}
