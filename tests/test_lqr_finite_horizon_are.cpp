// Long horizons against the discrete algebraic Riccati equation: the recursion (3.19) and its
// fixed-point iteration converge to dare (3.22). (The differential Riccati equation's convergence
// to the CARE solution is in test_lqr_finite_horizon_continuous.cpp, care's accuracy on that
// problem in test_lqr_are.cpp.)

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/finite_horizon.hpp"
#include "support/lqr_random_matrices.hpp"
#include "support/lqr_reference.hpp"

// Every solve of this file has run-time sizes: the DARE solutions are its references, and the
// finite-horizon designs converge to them whatever the sizes, so one instantiation of each solver
// serves every problem (fixed sizes are tested in test_lqr_lqr and test_lqr_finite_horizon),
// which keeps this file quick to compile.

namespace {

using ctrl_test::inverse2;
using ctrl_test::max_abs;
using ctrl_test::mul;
using ctrl_test::random_dynamic_matrix;
using ctrl_test::random_dynamic_spd;
using ctrl_test::tr;
using Eigen::MatrixXd;

}  // namespace

TEST_CASE("a long time-invariant horizon converges to dare", "[finite_horizon][dare]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const MatrixXd A = random_dynamic_matrix(rng, 4, 4, 0.8);  // usually open-loop unstable
    const MatrixXd B = random_dynamic_matrix(rng, 4, 2);
    const MatrixXd Q = random_dynamic_spd(rng, 4, 0.1);
    const MatrixXd R = random_dynamic_spd(rng, 2, 0.5);
    const MatrixXd zero = MatrixXd::Zero(4, 4);
    const auto are = ctrl::dare(A, B, Q, R);
    REQUIRE(are.ok());
    const MatrixXd Pinf = are.value();
    const auto designed = ctrl::finite_horizon_lqr(400, A, B, Q, R, zero);
    REQUIRE(designed.ok());
    const ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic>& rec = designed.value();
    CHECK(max_abs(rec.P(0) - Pinf) < 1e-9 * max_abs(Pinf));
    const MatrixXd Kinf = mul(inverse2(R + mul(tr(B), Pinf, B)), tr(B), Pinf, A);
    CHECK(max_abs(rec.K(0) - Kinf) < 1e-8 * max_abs(Kinf));
    // Near the end of the horizon the gains are still far from stationary (P_N = 0).
    CHECK(max_abs(rec.P(399) - Pinf) > 1e-3 * max_abs(Pinf));

    // With a cross weight the recursion converges to dare with S.
    const MatrixXd S = 0.1 * random_dynamic_matrix(rng, 4, 2);
    const auto are_s = ctrl::dare(A, B, Q, R, S);
    REQUIRE(are_s.ok());
    const auto cross = ctrl::finite_horizon_lqr(400, A, B, Q, R, S, zero);
    REQUIRE(cross.ok());
    CHECK(max_abs(cross->P(0) - are_s.value()) < 1e-9 * max_abs(are_s.value()));
  }
}

TEST_CASE("iterating the recursion from P = 0 reaches dare", "[finite_horizon][iterate]") {
  // Exercise 2's stopping rule: max |P_k − P_{k−1}| < tol.
  std::mt19937 rng(4);
  const MatrixXd A = random_dynamic_matrix(rng, 3, 3, 0.7);
  const MatrixXd B = random_dynamic_matrix(rng, 3, 1);
  const MatrixXd Q = MatrixXd::Identity(3, 3);
  const MatrixXd R = MatrixXd::Identity(1, 1);
  const MatrixXd zero = MatrixXd::Zero(3, 3);
  const auto are = ctrl::dare(A, B, Q, R);
  REQUIRE(are.ok());
  const auto it = ctrl::iterate_riccati(A, B, Q, R, zero, 1e-12);
  REQUIRE(it.ok());
  CHECK(it.value().iterations > 1);
  CHECK(max_abs(it.value().P - are.value()) < 1e-9 * max_abs(are.value()));

  const auto capped = ctrl::iterate_riccati(A, B, Q, R, zero, 1e-12, 2);
  CHECK(capped.status() == ctrl::Status::MaxIterations);
  CHECK(capped.value().iterations == 2);
  CHECK(ctrl::iterate_riccati(A, B, Q, R, zero, 0.0).status() == ctrl::Status::InvalidInput);
}
