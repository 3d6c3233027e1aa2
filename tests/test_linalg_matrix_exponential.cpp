// The matrix exponential against closed forms: diagonal matrices, the nilpotent shift, rotation
// generators (at norms that need scaling and squaring), V diag(λ) V⁻¹, the group property
// exp(A) exp(−A) = I, single precision, and overflow.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/linalg/matrix_exponential.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_matrices.hpp"

using ctrl_test::Mat;

TEST_CASE("exp of diagonal, nilpotent and rotation generators matches the closed forms",
          "[linalg]") {
  // Norms from 10⁻³ (Padé degree 3) to 60 (degree 13 with squarings).
  for (const double t : {1e-3, 0.1, 0.6, 1.5, 4.0, 60.0}) {
    INFO("t = " << t);
    Mat<3, 3> D = Mat<3, 3>::Zero();
    D.diagonal() << -t, 0.5 * t, 0;
    const auto eD = ctrl::matrix_exponential(D);
    REQUIRE(eD.ok());
    const Mat<3, 3> expected = D.diagonal().array().exp().matrix().asDiagonal();
    CHECK((eD.value() - expected).cwiseAbs().maxCoeff() <= 1e-13 * expected.cwiseAbs().maxCoeff());
    Mat<2, 2> N = Mat<2, 2>::Zero();
    N(0, 1) = t;
    const auto eN = ctrl::matrix_exponential(N);
    REQUIRE(eN.ok());
    // Squaring the scaled result s times accumulates about s·ε of rounding.
    CHECK(std::abs(eN.value()(0, 1) - t) <= 1e-14 * t);
    CHECK(std::abs(eN.value()(0, 0) - 1.0) <= 1e-14 * std::max(1.0, t));
    Mat<2, 2> W;
    W << 0, -t, t, 0;
    const auto eW = ctrl::matrix_exponential(W);
    REQUIRE(eW.ok());
    Mat<2, 2> rotation;
    rotation << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    CHECK((eW.value() - rotation).cwiseAbs().maxCoeff() < 1e-13 * std::max(1.0, t));
  }
}

TEST_CASE("exp(V D V⁻¹) = V exp(D) V⁻¹ and exp(A) exp(−A) = I", "[linalg]") {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const auto U = ctrl_test::random_orthogonal<4>(rng);
    Mat<4, 1> lambda;
    lambda << -3.0, -0.2, 0.7, 1.9;
    const Mat<4, 4> A = U * lambda.asDiagonal() * U.transpose();
    const auto eA = ctrl::matrix_exponential(A);
    const auto eminus = ctrl::matrix_exponential(Mat<4, 4>(-A));
    REQUIRE(eA.ok());
    REQUIRE(eminus.ok());
    const Mat<4, 4> expected = U * lambda.array().exp().matrix().asDiagonal() * U.transpose();
    CHECK((eA.value() - expected).cwiseAbs().maxCoeff() < 1e-13 * expected.norm());
    CHECK((eA.value() * eminus.value() - Mat<4, 4>::Identity()).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("matrix_exponential in float, dynamic sizes, bad input and overflow", "[linalg]") {
  Eigen::Matrix2f W;
  W << 0, -2.5f, 2.5f, 0;
  const auto ef = ctrl::matrix_exponential(W);
  REQUIRE(ef.ok());
  CHECK(std::abs(ef.value()(0, 0) - std::cos(2.5f)) < 1e-5f);
  CHECK(std::abs(ef.value()(1, 0) - std::sin(2.5f)) < 1e-5f);
  Eigen::MatrixXd dyn(2, 2);
  dyn << 0, -2.5, 2.5, 0;
  const auto ed = ctrl::matrix_exponential(dyn);
  REQUIRE(ed.ok());
  CHECK(std::abs(ed.value()(0, 1) + std::sin(2.5)) < 1e-15);
  Mat<2, 2> bad = Mat<2, 2>::Zero();
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(ctrl::matrix_exponential(bad).status() == ctrl::Status::InvalidInput);
  CHECK(ctrl::matrix_exponential(Eigen::MatrixXd(2, 3)).status() == ctrl::Status::InvalidInput);
  const Mat<2, 2> huge = 1000 * Mat<2, 2>::Identity();  // e^1000 overflows
  CHECK(ctrl::matrix_exponential(huge).status() == ctrl::Status::NumericalFailure);
  Mat<5, 5> A = Mat<5, 5>::Identity();
  CHECK(ctrl_test::count_allocations([&] { A = ctrl::matrix_exponential(A).value(); }) == 0);
  CHECK(A(0, 0) == Approx(std::exp(1.0)).epsilon(1e-15));
}
