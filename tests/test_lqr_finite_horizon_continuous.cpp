// The continuous differential Riccati equation (eqs. 3.15–3.16): against scipy's DOP853 solution
// stored in tests/data (make_dre_reference.py), convergence to scipy's care solution as tf grows,
// and its statuses. The reference problem is solved with run-time sizes; the allocation test and
// the comparison of fixed with run-time sizes use the fixed size 3 × 3 (the reference problem with
// a third input that reaches nothing: as many states as inputs give every matrix one type, which
// makes the fixed size much cheaper to compile).

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "ctrl/lqr/finite_horizon.hpp"
#include "support/allocation_counter.hpp"
#include "support/lqr_reference.hpp"
#include "support/test_data.hpp"

namespace {

using ctrl_test::inverse2;
using ctrl_test::mat;
using ctrl_test::max_abs;
using ctrl_test::mul;
using ctrl_test::tr;
using Eigen::MatrixXd;
using M3 = ctrl::Matrix<double, 3, 3>;

// The data of make_dre_reference.py.
struct Data {
  MatrixXd A = mat(3, 3, {0.5, 1.0, 0.0, 0.0, -0.3, 1.0, 0.2, 0.0, -1.0});
  MatrixXd B = mat(3, 2, {0.0, 0.0, 1.0, 0.0, 0.0, 1.0});
  MatrixXd Q = mat(3, 3, {1.0, 0.1, 0.0, 0.1, 2.0, 0.0, 0.0, 0.0, 0.5});
  MatrixXd R = mat(2, 2, {1.0, 0.2, 0.2, 0.5});
  MatrixXd Qf = mat(3, 3, {3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0});
};

// The same problem at the fixed size 3 × 3: a third input whose column of B is zero, with unit
// weight, changes nothing in P(t).
struct FixedData {
  M3 A, B, Q, R, Qf;
  FixedData() {
    const Data d;
    A = d.A, Q = d.Q, Qf = d.Qf;
    B.setZero();
    B.leftCols(2) = d.B;
    R.setIdentity();
    R.topLeftCorner(2, 2) = d.R;
  }
};

MatrixXd row_major(const MatrixXd& rows, Eigen::Index r, Eigen::Index first_col) {
  MatrixXd P(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      P(i, j) = rows(r, first_col + 3 * i + j);
  return P;
}

}  // namespace

TEST_CASE("DRE matches the stored DOP853 reference at every time", "[dre]") {
  const Data d;
  const MatrixXd ref = ctrl_test::read_matrix("dre_reference.csv");
  REQUIRE(ref.rows() == 21);
  REQUIRE(ref.cols() == 10);
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 2.0, 2000);
  REQUIRE(sol.ok());
  double worst = 0;
  for (Eigen::Index r = 0; r < ref.rows(); ++r) {
    const MatrixXd Pref = row_major(ref, r, 1);
    const MatrixXd P = sol->P(ref(r, 0));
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
  const MatrixXd K = mul(inverse2(d.R), tr(d.B), sol->P(t));
  CHECK(max_abs(sol->K(t) - K) < 1e-12 * max_abs(K));
  const MatrixXd x = mat(3, 1, {1.0, -2.0, 0.5});
  const MatrixXd Kx = mul(K, x);
  CHECK((MatrixXd(sol->operator()(t, Eigen::VectorXd(x))) + Kx).norm() < 1e-12 * Kx.norm());
  CHECK(max_abs(sol->P(2.0) - d.Qf) < 1e-14);
}

TEST_CASE("DRE over a long horizon reaches scipy's CARE solution", "[dre][care]") {
  const Data d;
  const MatrixXd scipy_care = ctrl_test::read_matrix("care_reference.csv");
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 25.0, 5000);
  REQUIRE(sol.ok());
  CHECK(max_abs(sol->P(0.0) - scipy_care) < 1e-10 * max_abs(scipy_care));
  CHECK(max_abs(sol->P(20.0) - scipy_care) > 1e-4);
}

TEST_CASE("DRE converges to scipy's CARE solution as tf grows", "[dre][care]") {
  const Data d;
  const MatrixXd scipy_care = ctrl_test::read_matrix("care_reference.csv");
  double previous = std::numeric_limits<double>::infinity();
  for (double tf : {2.0, 5.0, 10.0, 20.0}) {
    const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, tf,
                                                         static_cast<Eigen::Index>(200 * tf));
    REQUIRE(sol.ok());
    const double gap = max_abs(sol->P(0.0) - scipy_care);
    CHECK(gap < previous);
    previous = gap;
  }
  CHECK(previous < 1e-10 * max_abs(scipy_care));
}

TEST_CASE("evaluating K(t) allocates nothing with fixed sizes", "[dre][alloc]") {
  const FixedData d;
  const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, d.R, d.Qf, 1.0, 100);
  REQUIRE(sol.ok());
  ctrl::Vector<double, 3> u = ctrl::Vector<double, 3>::Zero();
  const ctrl::Vector<double, 3> x(0.1, 0.2, 0.3);
  const long allocations = ctrl_test::count_allocations([&] {
    for (int i = 0; i <= 100; ++i)
      u += sol.value()(0.01 * i, x);
  });
  CHECK(allocations == 0);
  CHECK(u.allFinite());
}

TEST_CASE("DRE with dynamic sizes matches fixed sizes", "[dre][dynamic]") {
  const FixedData f;
  const MatrixXd Af = f.A, Bf = f.B, Qf3 = f.Q, Rf = f.R, Qff = f.Qf;
  const auto fixed = ctrl::continuous_finite_horizon_lqr(f.A, f.B, f.Q, f.R, f.Qf, 2.0, 100);
  const auto embedded = ctrl::continuous_finite_horizon_lqr(Af, Bf, Qf3, Rf, Qff, 2.0, 100);
  REQUIRE(fixed.ok());
  REQUIRE(embedded.ok());
  CHECK(max_abs(embedded->K(0.3) - MatrixXd(fixed->K(0.3))) < 1e-13 * max_abs(fixed->K(0.3)));
  const Data d;
  const MatrixXd A = d.A, B = d.B, Q = d.Q, R = d.R, Qf = d.Qf;
  // The embedding changes nothing in P(t).
  const auto dynamic = ctrl::continuous_finite_horizon_lqr(A, B, Q, R, Qf, 2.0, 100);
  REQUIRE(dynamic.ok());
  CHECK(max_abs(dynamic->P(0.3) - MatrixXd(fixed->P(0.3))) < 1e-13 * max_abs(dynamic->P(0.3)));
  const MatrixXd B2 = B.topRows(2);
  const auto wrong = ctrl::continuous_finite_horizon_lqr(A, B2, Q, R, Qf, 2.0);
  CHECK(wrong.status() == ctrl::Status::InvalidInput);
  CHECK(std::string(wrong.message()) == "B must have nx rows and nu columns");
  // Eigen expressions are accepted as they are.
  const auto expression =
      ctrl::continuous_finite_horizon_lqr(A, B, Q, 2.0 * R, MatrixXd::Identity(3, 3), 2.0, 100);
  const MatrixXd R2 = 2.0 * R, I = MatrixXd::Identity(3, 3);
  const auto plain = ctrl::continuous_finite_horizon_lqr(A, B, Q, R2, I, 2.0, 100);
  REQUIRE(expression.ok());
  REQUIRE(plain.ok());
  CHECK((expression->K(0.3).array() == plain->K(0.3).array()).all());
}

TEST_CASE("DRE failure statuses", "[dre][failure]") {
  const Data d;
  SECTION("non-finite entry") {
    MatrixXd Q = d.Q;
    Q(2, 2) = std::numeric_limits<double>::infinity();
    CHECK(ctrl::continuous_finite_horizon_lqr(d.A, d.B, Q, d.R, d.Qf, 1.0).status() ==
          ctrl::Status::InvalidInput);
  }
  SECTION("non-symmetric R") {
    MatrixXd R = d.R;
    R(0, 1) = 0.3;
    const auto sol = ctrl::continuous_finite_horizon_lqr(d.A, d.B, d.Q, R, d.Qf, 1.0);
    CHECK(sol.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(sol.message()) == "R is not symmetric");
  }
  SECTION("R not positive definite") {
    const MatrixXd R = mat(2, 2, {1.0, 0.0, 0.0, -1e-3});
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
    const MatrixXd z = MatrixXd::Zero(1, 1);
    const MatrixXd one = MatrixXd::Identity(1, 1);
    const MatrixXd minus_one = -one;
    const auto sol = ctrl::continuous_finite_horizon_lqr(z, one, z, one, minus_one, 3.0, 3000);
    CHECK(sol.status() == ctrl::Status::NumericalFailure);
    // The same equation with qf = +1 has the closed form p(0) = 1 / (1 + tf).
    const auto ok = ctrl::continuous_finite_horizon_lqr(z, one, z, one, one, 3.0, 300);
    REQUIRE(ok.ok());
    CHECK(std::abs(ok->P(0.0)(0, 0) - 0.25) < 1e-9);
  }
}
