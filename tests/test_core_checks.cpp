// The input checks: finiteness (Eigen's allFinite and the branch-free all_finite agree), symmetry
// and (semi)definiteness relative to scale, on both paths of the definiteness test (the Cholesky
// certificate and the eigenvalue fallback).
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/core/checks.hpp"

using Eigen::Matrix3d;
using Eigen::Vector3d;

TEST_CASE("all_finite finds a NaN or an infinity anywhere, in matrices and scalars", "[core]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double big = std::numeric_limits<double>::max();
  // Entries near the overflow threshold: 0·x stays 0, unlike a plain sum.
  Matrix3d m = Matrix3d::Constant(big);
  CHECK(ctrl::all_finite(m));
  CHECK(ctrl::all_finite(m, Vector3d::Zero(), 1.0, 2.0f));
  for (int i = 0; i < 9; ++i)
    for (const double bad : {nan, inf, -inf}) {
      Matrix3d b = m;
      b(i) = bad;
      CHECK_FALSE(ctrl::all_finite(b));
      CHECK_FALSE(ctrl::all_finite(Vector3d::Zero(), b));
      CHECK(ctrl::all_finite(b) == b.allFinite());
    }
  CHECK_FALSE(ctrl::all_finite(m, nan));
  CHECK_FALSE(ctrl::all_finite(inf, m));
  CHECK_FALSE(ctrl::all_finite(m, std::numeric_limits<float>::infinity()));
  CHECK(ctrl::all_finite());
}

TEST_CASE("symmetry is judged relative to the matrix scale", "[core]") {
  Matrix3d m = Matrix3d::Identity() * 1e6;
  m(0, 1) = 1e6 * 1e-12;
  CHECK(ctrl::is_symmetric(m));
  m(0, 1) = 1e6 * 1e-8;
  CHECK_FALSE(ctrl::is_symmetric(m));
  CHECK(ctrl::is_symmetric(Matrix3d::Zero()));
}

TEST_CASE("definiteness: the Cholesky certificate and the eigenvalue fallback agree", "[core]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const double tol = ctrl::default_check_tolerance<double>();
  for (int trial = 0; trial < 200; ++trial) {
    Matrix3d V;
    for (int i = 0; i < 9; ++i)
      V(i) = normal(rng);
    const Eigen::HouseholderQR<Matrix3d> qr(V);
    const Matrix3d U = qr.householderQ();
    // Eigenvalues spread over 16 decades, with random signs in a third of the trials.
    Vector3d ev;
    for (int i = 0; i < 3; ++i)
      ev(i) = std::pow(10.0, 8 * (2 * std::uniform_real_distribution<double>()(rng) - 1));
    if (trial % 3 == 0) ev(trial % 2) = -ev(trial % 2);
    if (trial % 5 == 0) ev(2) = 0;
    Matrix3d m = U * ev.asDiagonal() * U.transpose();
    m = (m + m.transpose()).eval() / 2;
    const double s = ev.cwiseAbs().maxCoeff();
    const auto exact = Eigen::SelfAdjointEigenSolver<Matrix3d>(m).eigenvalues();
    // Decide only where rounding of the eigenvalues cannot flip the answer.
    const double margin = 1e-13 * s;
    if (exact.minCoeff() > tol * s + margin) CHECK(ctrl::is_positive_definite(m));
    if (exact.minCoeff() < tol * s - margin) CHECK_FALSE(ctrl::is_positive_definite(m));
    if (exact.minCoeff() > -tol * s + margin) CHECK(ctrl::is_positive_semidefinite(m));
    if (exact.minCoeff() < -tol * s - margin) CHECK_FALSE(ctrl::is_positive_semidefinite(m));
    if (ctrl::detail::certified_positive_definite(m, tol)) CHECK(exact.minCoeff() > tol * s);
  }
  // A singular PSD matrix goes through the fallback and is semidefinite, not definite.
  const Matrix3d singular = Vector3d(1, 2, 3) * Vector3d(1, 2, 3).transpose();
  CHECK_FALSE(ctrl::detail::certified_positive_definite(singular, tol));
  CHECK(ctrl::is_positive_semidefinite(singular));
  CHECK_FALSE(ctrl::is_positive_definite(singular));
}
