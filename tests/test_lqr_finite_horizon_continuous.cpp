// The continuous differential Riccati equation (eqs. 3.15–3.16): against scipy's DOP853 solution
// stored in tests/data (make_dre_reference.py), convergence to care as tf grows, and its statuses.

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "ctrl/lqr/finite_horizon.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_data.hpp"

namespace {

using M3 = ctrl::Matrix<double, 3, 3>;
using M32 = ctrl::Matrix<double, 3, 2>;
using M2 = ctrl::Matrix<double, 2, 2>;

// The data of make_dre_reference.py.
struct Data {
  M3 A = (M3() << 0.5, 1.0, 0.0, 0.0, -0.3, 1.0, 0.2, 0.0, -1.0).finished();
  M32 B = (M32() << 0.0, 0.0, 1.0, 0.0, 0.0, 1.0).finished();
  M3 Q = (M3() << 1.0, 0.1, 0.0, 0.1, 2.0, 0.0, 0.0, 0.0, 0.5).finished();
  M2 R = (M2() << 1.0, 0.2, 0.2, 0.5).finished();
  M3 Qf = M3(ctrl::Vector<double, 3>(3.0, 1.0, 2.0).asDiagonal());
};

M3 row_major(const Eigen::MatrixXd& rows, Eigen::Index r, Eigen::Index first_col) {
  M3 P;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      P(i, j) = rows(r, first_col + 3 * i + j);
  return P;
}

double max_abs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("DRE matches the stored DOP853 reference at every time", "[dre]") {
  const Data d;
  const Eigen::MatrixXd ref = ctrl_test::read_matrix("dre_reference.csv");
  REQUIRE(ref.rows() == 21);
  REQUIRE(ref.cols() == 10);
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 2.0, 2000);
  REQUIRE(sol.ok());
  double worst = 0;
  for (Eigen::Index r = 0; r < ref.rows(); ++r) {
    const M3 Pref = row_major(ref, r, 1);
    const M3 P = sol->P(ref(r, 0));
    worst = std::max(worst, max_abs(P - Pref) / max_abs(Pref));
    CHECK(max_abs(P - P.transpose()) == 0);
  }
  CHECK(worst < 1e-11);
  // Between the grid nodes the Hermite interpolant keeps RK4's order: a coarse grid whose nodes
  // miss the reference times is still close.
  const auto coarse = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 2.0, 37);
  REQUIRE(coarse.ok());
  double coarse_worst = 0;
  for (Eigen::Index r = 0; r < ref.rows(); ++r)
    coarse_worst = std::max(coarse_worst, max_abs(coarse->P(ref(r, 0)) - row_major(ref, r, 1)));
  CHECK(coarse_worst < 1e-4);
  CHECK(coarse_worst > worst);
  // K(t) = R⁻¹BᵀP(t) (eq. 3.16) and the policy is u = −K(t)x.
  const double t = 0.73;
  const ctrl::Matrix<double, 2, 3> K = d.R.inverse() * d.B.transpose() * sol->P(t);
  CHECK(max_abs(sol->K(t) - K) < 1e-12 * max_abs(K));
  const ctrl::Vector<double, 3> x(1.0, -2.0, 0.5);
  CHECK((sol->operator()(t, x) + K * x).norm() < 1e-12 * (K * x).norm());
  CHECK(max_abs(sol->P(2.0) - d.Qf) < 1e-14);
}

TEST_CASE("DRE over a long horizon reaches scipy's CARE solution", "[dre][care]") {
  const Data d;
  const Eigen::MatrixXd scipy_care = ctrl_test::read_matrix("care_reference.csv");
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 25.0, 5000);
  REQUIRE(sol.ok());
  CHECK(max_abs(sol->P(0.0) - scipy_care) < 1e-10 * max_abs(scipy_care));
  CHECK(max_abs(sol->P(20.0) - scipy_care) > 1e-4);
}

TEST_CASE("evaluating K(t) allocates nothing with fixed sizes", "[dre][alloc]") {
  const Data d;
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 1.0, 100);
  REQUIRE(sol.ok());
  ctrl::Vector<double, 2> u = ctrl::Vector<double, 2>::Zero();
  const ctrl::Vector<double, 3> x(0.1, 0.2, 0.3);
  const long allocations = ctrl_test::count_allocations([&] {
    for (int i = 0; i <= 100; ++i)
      u += sol.value()(0.01 * i, x);
  });
  CHECK(allocations == 0);
  CHECK(u.allFinite());
}

TEST_CASE("DRE with dynamic sizes matches fixed sizes", "[dre][dynamic]") {
  const Data d;
  const Eigen::MatrixXd A = d.A, B = d.B, Q = d.Q, R = d.R, Qf = d.Qf;
  const auto fixed = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 2.0, 100);
  const auto dynamic = ctrl::continuous_finite_horizon_lqr(A, B, Q, R, Qf, 2.0, 100);
  REQUIRE(fixed.ok());
  REQUIRE(dynamic.ok());
  CHECK(max_abs(dynamic->K(0.3) - fixed->K(0.3)) < 1e-13 * max_abs(fixed->K(0.3)));
  const auto wrong = ctrl::continuous_finite_horizon_lqr(A, B.topRows(2), Q, R, Qf, 2.0);
  CHECK(wrong.status() == ctrl::Status::InvalidInput);
  CHECK(std::string(wrong.message()) == "B must have nx rows and nu columns");
  // Eigen expressions are accepted as they are.
  const auto expression = ctrl::continuous_finite_horizon_lqr(
      A, B, Q, 2.0 * R, Eigen::MatrixXd::Identity(3, 3), 2.0, 100);
  const Eigen::MatrixXd R2 = 2.0 * R, I = Eigen::MatrixXd::Identity(3, 3);
  const auto plain = ctrl::continuous_finite_horizon_lqr(A, B, Q, R2, I, 2.0, 100);
  REQUIRE(expression.ok());
  REQUIRE(plain.ok());
  CHECK(expression->K(0.3) == plain->K(0.3));
}

TEST_CASE("DRE failure statuses", "[dre][failure]") {
  const Data d;
  SECTION("non-finite entry") {
    M3 Q = d.Q;
    Q(2, 2) = std::numeric_limits<double>::infinity();
    CHECK(ctrl::continuous_finite_horizon_lqr(d.A, d.B, Q, d.R, d.Qf, 1.0).status() ==
          ctrl::Status::InvalidInput);
  }
  SECTION("non-symmetric R") {
    M2 R = d.R;
    R(0, 1) = 0.3;
    const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, R, d.Qf, 1.0);
    CHECK(sol.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(sol.message()) == "R is not symmetric");
  }
  SECTION("R not positive definite") {
    const M2 R = (M2() << 1.0, 0.0, 0.0, -1e-3).finished();
    CHECK(ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, R, d.Qf, 1.0).status() ==
          ctrl::Status::NotConvex);
  }
  SECTION("bad horizon or grid") {
    CHECK(ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 0.0).status() ==
          ctrl::Status::InvalidInput);
    CHECK(ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 1.0, 0).status() ==
          ctrl::Status::InvalidInput);
  }
  SECTION("finite escape time of an indefinite terminal weight") {
    // Scalar case ẋ = u, Q = 0, R = 1: −ṗ = −p², so p(t) = qf / (1 + qf (t − tf)), which for
    // qf = −1 blows up at tf − t = 1. The integration reports it instead of returning garbage.
    const ctrl::Matrix<double, 1, 1> z = ctrl::Matrix<double, 1, 1>::Zero();
    const ctrl::Matrix<double, 1, 1> one = ctrl::Matrix<double, 1, 1>::Identity();
    const auto sol = ctrl::continuous_finite_horizon_lqr(z, one, z, one, -one, 3.0, 3000);
    CHECK(sol.status() == ctrl::Status::NumericalFailure);
    // The same equation with qf = +1 has the closed form p(0) = 1 / (1 + tf).
    const auto ok = ctrl::continuous_finite_horizon_lqr(z, one, z, one, one, 3.0, 300);
    REQUIRE(ok.ok());
    CHECK(std::abs(ok->P(0.0)(0, 0) - 0.25) < 1e-9);
  }
}
