// Long horizons against the algebraic Riccati equations: the discrete recursion (3.19) and its
// fixed-point iteration converge to dare (3.22), the differential Riccati equation (3.15–3.16)
// to care (3.13).

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/finite_horizon.hpp"
#include "support/random_matrices.hpp"
#include "support/test_data.hpp"

namespace {

using ctrl_test::Mat;
using ctrl_test::random_matrix;
using ctrl_test::random_spd;

double max_abs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

// The algebraic Riccati solutions are the references of this file; they are solved with dynamic
// sizes, one instantiation of the solver for all of them (fixed sizes are tested in
// test_lqr_are and test_lqr_lqr), which keeps this file quick to compile. The copy is entry by
// entry: GCC 12 takes Eigen's vectorized copy of a 1 × 1 matrix for an out-of-bounds read.
template <class M>
Eigen::MatrixXd dyn(const M& m) {
  Eigen::MatrixXd d(m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      d(i, j) = m(i, j);
  return d;
}

}  // namespace

TEST_CASE("a long time-invariant horizon converges to dare", "[finite_horizon][dare]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Mat<4, 4> A = random_matrix<4, 4>(rng, 0.8);  // usually open-loop unstable
    const Mat<4, 2> B = random_matrix<4, 2>(rng);
    const Mat<4, 4> Q = random_spd<4>(rng, 0.1);
    const Mat<2, 2> R = random_spd<2>(rng, 0.5);
    const auto are = ctrl::dare(dyn(A), dyn(B), dyn(Q), dyn(R));
    REQUIRE(are.ok());
    const Mat<4, 4> Pinf = are.value();
    const auto designed = ctrl::finite_horizon_lqr(400, A, B, Q, R, Mat<4, 4>::Zero());
    REQUIRE(designed.ok());
    const ctrl::RiccatiRecursion<double, 4, 2>& rec = designed.value();
    CHECK(max_abs(rec.P(0) - Pinf) < 1e-9 * max_abs(Pinf));
    const Mat<2, 4> Kinf = (R + B.transpose() * Pinf * B).inverse() * B.transpose() * Pinf * A;
    CHECK(max_abs(rec.K(0) - Kinf) < 1e-8 * max_abs(Kinf));
    // Near the end of the horizon the gains are still far from stationary (P_N = 0).
    CHECK(max_abs(rec.P(399) - Pinf) > 1e-3 * max_abs(Pinf));

    // With a cross weight the recursion converges to dare with S.
    const Mat<4, 2> S = 0.1 * random_matrix<4, 2>(rng);
    const auto are_s = ctrl::dare(dyn(A), dyn(B), dyn(Q), dyn(R), dyn(S));
    REQUIRE(are_s.ok());
    const auto cross = ctrl::finite_horizon_lqr(400, A, B, Q, R, S, Mat<4, 4>::Zero());
    REQUIRE(cross.ok());
    CHECK(max_abs(cross->P(0) - are_s.value()) < 1e-9 * max_abs(are_s.value()));
  }
}

TEST_CASE("iterating the recursion from P = 0 reaches dare", "[finite_horizon][iterate]") {
  // Exercise 2's stopping rule: max |P_k − P_{k−1}| < tol.
  std::mt19937 rng(4);
  const Mat<3, 3> A = random_matrix<3, 3>(rng, 0.7);
  const Mat<3, 1> B = random_matrix<3, 1>(rng);
  const Mat<3, 3> Q = Mat<3, 3>::Identity();
  const Mat<1, 1> R = Mat<1, 1>::Identity();
  const auto are = ctrl::dare(dyn(A), dyn(B), dyn(Q), dyn(R));
  REQUIRE(are.ok());
  const auto it = ctrl::iterate_riccati(A, B, Q, R, Mat<3, 3>::Zero().eval(), 1e-12);
  REQUIRE(it.ok());
  CHECK(it.value().iterations > 1);
  CHECK(max_abs(it.value().P - are.value()) < 1e-9 * max_abs(are.value()));

  const auto capped = ctrl::iterate_riccati(A, B, Q, R, Mat<3, 3>::Zero().eval(), 1e-12, 2);
  CHECK(capped.status() == ctrl::Status::MaxIterations);
  CHECK(capped.value().iterations == 2);
  CHECK(ctrl::iterate_riccati(A, B, Q, R, Mat<3, 3>::Zero().eval(), 0.0).status() ==
        ctrl::Status::InvalidInput);
}

namespace {
using M3 = ctrl::Matrix<double, 3, 3>;
// The data of tests/data/make_dre_reference.py.
const M3 kA = (M3() << 0.5, 1.0, 0.0, 0.0, -0.3, 1.0, 0.2, 0.0, -1.0).finished();
const Mat<3, 2> kB = (Mat<3, 2>() << 0.0, 0.0, 1.0, 0.0, 0.0, 1.0).finished();
const M3 kQ = (M3() << 1.0, 0.1, 0.0, 0.1, 2.0, 0.0, 0.0, 0.0, 0.5).finished();
const Mat<2, 2> kR = (Mat<2, 2>() << 1.0, 0.2, 0.2, 0.5).finished();
const M3 kQf = M3(ctrl::Vector<double, 3>(3.0, 1.0, 2.0).asDiagonal());
}  // namespace

TEST_CASE("DRE converges to care as tf grows", "[dre][care]") {
  const auto care = ctrl::care(dyn(kA), dyn(kB), dyn(kQ), dyn(kR));
  REQUIRE(care.ok());
  const Eigen::MatrixXd scipy_care = ctrl_test::read_matrix("care_reference.csv");
  CHECK(max_abs(care.value() - scipy_care) < 1e-10 * max_abs(scipy_care));
  double previous = std::numeric_limits<double>::infinity();
  for (double tf : {2.0, 5.0, 10.0, 20.0}) {
    const auto sol = ctrl::continuous_finite_horizon_lqr(kA, kB, kQ, kR, kQf, tf,
                                                         static_cast<Eigen::Index>(200 * tf));
    REQUIRE(sol.ok());
    const double gap = max_abs(sol->P(0.0) - care.value());
    CHECK(gap < previous);
    previous = gap;
  }
  CHECK(previous < 1e-10 * max_abs(care.value()));
}
