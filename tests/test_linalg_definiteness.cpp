// Symmetry and (semi)definiteness relative to scale, on both paths of the definiteness test (the
// Cholesky certificate and the eigenvalue fallback), against matrices U diag(λ) Uᵀ whose
// eigenvalues λ are known by construction.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/linalg/definiteness.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_matrices.hpp"

using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

TEST_CASE("symmetry is judged relative to the matrix scale", "[linalg]") {
  Matrix3d m = Matrix3d::Identity() * 1e6;
  m(0, 1) = 1e6 * 1e-12;
  CHECK(ctrl::is_symmetric(m));
  m(0, 1) = 1e6 * 1e-8;
  CHECK_FALSE(ctrl::is_symmetric(m));
  CHECK(ctrl::is_symmetric(Matrix3d::Zero()));
  Eigen::MatrixXd rect(2, 3);
  rect.setZero();
  CHECK_FALSE(ctrl::is_symmetric(rect));
  Matrix2d nan = Matrix2d::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(ctrl::is_symmetric(nan));
  CHECK_FALSE(ctrl::is_positive_semidefinite(nan));
}

TEST_CASE("symmetrize and symmetric_part give exactly symmetric matrices", "[linalg]") {
  std::mt19937 rng(3);
  const auto m = ctrl_test::random_matrix<5, 5>(rng);
  Eigen::Matrix<double, 5, 5> a = m, b;
  ctrl::symmetrize(a);
  ctrl::symmetric_part(m, b);
  CHECK((a - a.transpose()).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a - (m + m.transpose()) / 2).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("definiteness verdicts do not change with the scale of the matrix", "[linalg]") {
  Matrix2d s;
  s << 2, 1, 1, 3;
  for (const double scale : {1.0, 1e12, 1e-12}) {
    CHECK(ctrl::is_positive_definite(Matrix2d(scale * s)));
    CHECK(ctrl::is_positive_semidefinite(Matrix2d(scale * s)));
  }
  Matrix2d asym = s;
  asym(0, 1) += 1e-6;
  CHECK_FALSE(ctrl::is_symmetric(asym));
  CHECK_FALSE(ctrl::is_symmetric(Matrix2d(1e12 * asym)));
  Matrix2d tiny_asym = s;
  tiny_asym(0, 1) += 1e-14;
  CHECK(ctrl::is_symmetric(tiny_asym));
  Matrix2d singular;  // rank one: semidefinite, not definite
  singular << 1, 1, 1, 1;
  CHECK(ctrl::is_positive_semidefinite(singular));
  CHECK_FALSE(ctrl::is_positive_definite(singular));
  Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;
  CHECK_FALSE(ctrl::is_positive_semidefinite(indefinite));
  CHECK(ctrl::is_positive_semidefinite(Matrix2d::Zero()));
  CHECK_FALSE(ctrl::is_positive_definite(Matrix2d::Zero()));
  const Eigen::MatrixXd dyn = s;
  CHECK(ctrl::is_positive_definite(dyn));
  CHECK(ctrl::is_positive_semidefinite(Eigen::MatrixXd(0, 0)));
  CHECK_FALSE(ctrl::is_positive_definite(Eigen::MatrixXd(0, 0)));
}

TEST_CASE("definiteness: the Cholesky certificate and the eigenvalue fallback agree", "[linalg]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform;
  const double tol = ctrl::default_check_tolerance<double>();
  for (int trial = 0; trial < 200; ++trial) {
    const Matrix3d U = ctrl_test::random_orthogonal<3>(rng);
    // Eigenvalues spread over 16 decades, with random signs in a third of the trials.
    Vector3d ev;
    for (int i = 0; i < 3; ++i)
      ev(i) = std::pow(10.0, 8 * (2 * uniform(rng) - 1));
    if (trial % 3 == 0) ev(trial % 2) = -ev(trial % 2);
    if (trial % 5 == 0) ev(2) = 0;
    Matrix3d m = U * ev.asDiagonal() * U.transpose();
    ctrl::symmetrize(m);
    const double s = ev.cwiseAbs().maxCoeff();
    // Forming m perturbs its eigenvalues by about ε·s: decide only beyond that.
    const double margin = 1e-13 * s;
    const double lowest = ev.minCoeff();
    if (lowest > tol * s + margin) CHECK(ctrl::is_positive_definite(m));
    if (lowest < tol * s - margin) CHECK_FALSE(ctrl::is_positive_definite(m));
    if (lowest > -tol * s + margin) CHECK(ctrl::is_positive_semidefinite(m));
    if (lowest < -tol * s - margin) CHECK_FALSE(ctrl::is_positive_semidefinite(m));
    Matrix3d factor, inverse;
    if (ctrl::detail::certified_positive_definite(m, tol, factor, inverse))
      CHECK(lowest > tol * s - margin);
  }
  // A singular PSD matrix goes through the fallback and is semidefinite, not definite.
  const Matrix3d singular = Vector3d(1, 2, 3) * Vector3d(1, 2, 3).transpose();
  Matrix3d factor, inverse;
  CHECK_FALSE(ctrl::detail::certified_positive_definite(singular, tol, factor, inverse));
  CHECK(ctrl::is_positive_semidefinite(singular));
  CHECK_FALSE(ctrl::is_positive_definite(singular));
}

TEST_CASE("the definiteness checks allocate nothing with fixed sizes, on both paths", "[linalg]") {
  Eigen::Matrix<double, 6, 6> definite = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 6> singular = Eigen::Matrix<double, 6, 6>::Zero();
  singular(0, 0) = 1;
  bool verdicts[3] = {};
  CHECK(ctrl_test::count_allocations([&] {
          verdicts[0] = ctrl::is_positive_definite(definite);
          verdicts[1] = ctrl::is_positive_semidefinite(singular);
          verdicts[2] = ctrl::is_positive_definite(singular);
        }) == 0);
  CHECK(verdicts[0]);
  CHECK(verdicts[1]);
  CHECK_FALSE(verdicts[2]);
}
