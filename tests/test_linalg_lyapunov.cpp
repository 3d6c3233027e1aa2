// Smith's doubling for the Stein equation X = AᵀXA + Q and the continuous Lyapunov equation
// AᵀX + XA + Q = 0: the residual of the returned X, its symmetry, the scalar closed forms, and
// the failure on an unstable A.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/linalg/lyapunov.hpp"
#include "support/random_matrices.hpp"

using ctrl_test::Mat;

namespace {
constexpr double eps = std::numeric_limits<double>::epsilon();
}

TEST_CASE("smith_stein solves X = AᵀXA + Q for a Schur-stable A", "[linalg]") {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    Mat<4, 4> A = ctrl_test::random_matrix<4, 4>(rng);
    A *= 0.9 / A.cwiseAbs().colwise().sum().maxCoeff();  // ‖A‖₁ = 0.9 < 1
    const Mat<4, 4> Q = ctrl_test::random_spd<4>(rng, 0.5);
    Mat<4, 4> U = A, X = Q;
    REQUIRE(ctrl::smith_stein(U, X, 64, 4 * eps) > 0);
    CHECK((A.transpose() * X * A + Q - X).cwiseAbs().maxCoeff() < 1e-13 * X.norm());
    CHECK((X - X.transpose()).cwiseAbs().maxCoeff() == 0.0);
  }
  // Scalar: x = a²x + q, x = q / (1 − a²).
  Mat<1, 1> U = Mat<1, 1>::Constant(0.5), X = Mat<1, 1>::Constant(3);
  REQUIRE(ctrl::smith_stein(U, X, 64, 4 * eps) > 0);
  CHECK(X(0) == Approx(4.0).epsilon(1e-15));
  // |a| > 1: the series diverges.
  U(0) = 1.5;
  X(0) = 1;
  CHECK(ctrl::smith_stein(U, X, 64, 4 * eps) < 0);
}

TEST_CASE("smith_lyapunov solves AᵀX + XA + Q = 0 for a Hurwitz A", "[linalg]") {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 10; ++trial) {
    Mat<5, 5> A = ctrl_test::random_matrix<5, 5>(rng);
    A.diagonal().array() -= 5.0;  // Gershgorin: every eigenvalue has Re λ < 0
    const Mat<5, 5> Q = ctrl_test::random_spd<5>(rng, 0.5);
    Mat<5, 5> X;
    const double gamma = A.norm();
    REQUIRE(ctrl::smith_lyapunov(A, Q, gamma, X, 64, 4 * eps) > 0);
    CHECK((A.transpose() * X + X * A + Q).cwiseAbs().maxCoeff() < 1e-12 * X.norm() * A.norm());
  }
  // Scalar: 2ax + q = 0, x = −q / 2a.
  const Mat<1, 1> stable = Mat<1, 1>::Constant(-2.0), unstable = Mat<1, 1>::Constant(2.0);
  const Mat<1, 1> q = Mat<1, 1>::Constant(3.0);
  Mat<1, 1> X;
  REQUIRE(ctrl::smith_lyapunov(stable, q, 1.0, X, 64, 4 * eps) > 0);
  CHECK(X(0) == Approx(0.75).epsilon(1e-14));
  CHECK(ctrl::smith_lyapunov(unstable, q, 1.0, X, 64, 4 * eps) < 0);
}
