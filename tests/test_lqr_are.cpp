// care and dare against closed forms (and care against scipy's solution of the problem of
// make_dre_reference.py), every failure status, the wrong sizes of run-time-sized data, and the
// checks switched off. Every solve here has run-time sizes, so that this file compiles one
// instantiation of each solver; fixed sizes, their allocation test and their agreement with
// run-time sizes are in test_lqr_lqr.cpp.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "support/lqr_reference.hpp"
#include "support/test_data.hpp"

namespace {

using ctrl::Status;
using ctrl_test::mat;
using Eigen::MatrixXd;

MatrixXd scalar(double v) {
  return MatrixXd::Constant(1, 1, v);
}

MatrixXd col(double a, double b) {
  return mat(2, 1, {a, b});
}

MatrixXd eye(Eigen::Index n) {
  return MatrixXd::Identity(n, n);
}

MatrixXd zeros(Eigen::Index n) {
  return MatrixXd::Zero(n, n);
}

// Stabilizing root of 2ap − p²b²/r + q = 0.
double scalar_care(double a, double b, double q, double r) {
  return r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
}

// Positive root of b²p² + (r − qb² − a²r)p − qr = 0, the scalar DARE.
double scalar_dare(double a, double b, double q, double r) {
  const double c = r - q * b * b - a * a * r;
  return (-c + std::sqrt(c * c + 4 * b * b * q * r)) / (2 * b * b);
}

// ‖AᵀP + PA − PBR⁻¹BᵀP + Q‖₁ over the sum of its terms' 1-norms (the split the CARE's
// contract names), in long double with plain loops; R is a scalar here.
long double care_relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                   double r, const MatrixXd& P) {
  const Eigen::Index n = A.rows();
  long double worst = 0, terms = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    long double column = 0, column_terms = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      long double pa_ij = 0, pa_ji = 0, f_i = 0, f_j = 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        pa_ij += static_cast<long double>(P(i, k)) * A(k, j);
        pa_ji += static_cast<long double>(P(j, k)) * A(k, i);
        f_i += static_cast<long double>(P(i, k)) * B(k, 0);
        f_j += static_cast<long double>(P(j, k)) * B(k, 0);
      }
      const long double feedback = f_i * f_j / r;
      column += std::fabs(pa_ij + pa_ji - feedback + Q(i, j));
      column_terms +=
          std::fabs(pa_ij) + std::fabs(pa_ji) + std::fabs(feedback) + std::fabs(Q(i, j));
    }
    worst = std::max(worst, column), terms = std::max(terms, column_terms);
  }
  return worst / terms;
}

// ‖AᵀPA − P − FᵀH⁻¹F + Q‖₁ over the sum of its terms' 1-norms, F = BᵀPA + Sᵀ, H = R + BᵀPB, in
// long double with plain loops (Gaussian elimination with partial pivoting for H⁻¹F).
long double dare_relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                   const MatrixXd& R, const MatrixXd& S, const MatrixXd& P) {
  using Long = std::vector<std::vector<long double>>;
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols());
  const auto product = [](const Long& x, const Long& y, bool transpose_x) {
    const std::size_t rows = transpose_x ? x[0].size() : x.size(), inner = y.size();
    Long out(rows, std::vector<long double>(y[0].size(), 0.0L));
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t k = 0; k < inner; ++k)
        for (std::size_t j = 0; j < y[0].size(); ++j)
          out[i][j] += (transpose_x ? x[k][i] : x[i][k]) * y[k][j];
    return out;
  };
  const auto wide = [](const MatrixXd& x) {
    Long out(x.rows(), std::vector<long double>(x.cols()));
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      for (Eigen::Index j = 0; j < x.cols(); ++j)
        out[i][j] = x(i, j);
    return out;
  };
  const Long a = wide(A), b = wide(B), p = wide(P), pa = product(p, a, false);
  const Long pb = product(p, b, false), apa = product(a, pa, true);
  Long h = product(b, pb, true), f = product(pb, a, true);  // BᵀPB, BᵀPA
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j)
      h[i][j] += R(i, j);
    for (int j = 0; j < n; ++j)
      f[i][j] += S(j, i);
  }
  Long x = f;  // H⁻¹F
  for (int k = 0; k < m; ++k) {
    int pivot = k;
    for (int i = k + 1; i < m; ++i)
      if (std::fabs(h[i][k]) > std::fabs(h[pivot][k])) pivot = i;
    std::swap(h[k], h[pivot]), std::swap(x[k], x[pivot]);
    for (int i = 0; i < m; ++i) {
      if (i == k) continue;
      const long double factor = h[i][k] / h[k][k];
      for (int j = 0; j < m; ++j)
        h[i][j] -= factor * h[k][j];
      for (int j = 0; j < n; ++j)
        x[i][j] -= factor * x[k][j];
    }
  }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      x[i][j] /= h[i][i];
  const Long fx = product(f, x, true);
  long double residual = 0, terms = 0;
  for (int j = 0; j < n; ++j) {
    long double column = 0, column_terms = 0;
    for (int i = 0; i < n; ++i) {
      column += std::fabs(apa[i][j] - p[i][j] - fx[i][j] + Q(i, j));
      column_terms +=
          std::fabs(apa[i][j]) + std::fabs(p[i][j]) + std::fabs(fx[i][j]) + std::fabs(Q(i, j));
    }
    residual = std::max(residual, column), terms = std::max(terms, column_terms);
  }
  return residual / terms;
}

}  // namespace

TEST_CASE("care of the double integrator matches the closed form", "[are]") {
  // ẍ = u, Q = I, R = 1: P = [[√3, 1], [1, √3]] (Algorithm 3.2.1).
  const MatrixXd A = mat(2, 2, {0, 1, 0, 0});
  const auto res = ctrl::care(A, col(0, 1), eye(2), scalar(1));
  REQUIRE(res.ok());
  const MatrixXd expected = mat(2, 2, {std::sqrt(3.0), 1, 1, std::sqrt(3.0)});
  CHECK((res.value() - expected).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("care matches scipy on the problem of make_dre_reference.py", "[are]") {
  const MatrixXd A = mat(3, 3, {0.5, 1.0, 0.0, 0.0, -0.3, 1.0, 0.2, 0.0, -1.0});
  const MatrixXd B = mat(3, 2, {0.0, 0.0, 1.0, 0.0, 0.0, 1.0});
  const MatrixXd Q = mat(3, 3, {1.0, 0.1, 0.0, 0.1, 2.0, 0.0, 0.0, 0.0, 0.5});
  const MatrixXd R = mat(2, 2, {1.0, 0.2, 0.2, 0.5});
  const auto res = ctrl::care(A, B, Q, R);
  REQUIRE(res.ok());
  const MatrixXd scipy_care = ctrl_test::read_matrix("care_reference.csv");
  CHECK((res.value() - scipy_care).cwiseAbs().maxCoeff() <
        1e-10 * scipy_care.cwiseAbs().maxCoeff());
}

TEST_CASE("scalar care and dare match their quadratic roots", "[are]") {
  const double cases[][4] = {{1, 1, 1, 1},    {-2, 0.5, 3, 0.1}, {3, 2, 0.01, 10},  {0, 1, 1, 1},
                             {1e-3, 1, 1, 1}, {-0.5, 1, 0, 1},   {100, 1, 1, 1e-2}, {0.5, 3, 2, 7}};
  for (const auto& c : cases) {
    const auto pc = ctrl::care(scalar(c[0]), scalar(c[1]), scalar(c[2]), scalar(c[3]));
    INFO("a=" << c[0] << " b=" << c[1] << " q=" << c[2] << " r=" << c[3]);
    REQUIRE(pc.ok());
    const double ec = scalar_care(c[0], c[1], c[2], c[3]);
    CHECK(std::abs(pc.value()(0) - ec) <= 1e-13 * std::max(1.0, ec));
    const auto pd = ctrl::dare(scalar(c[0]), scalar(c[1]), scalar(c[2]), scalar(c[3]));
    REQUIRE(pd.ok());
    const double ed = scalar_dare(c[0], c[1], c[2], c[3]);
    CHECK(std::abs(pd.value()(0) - ed) <= 1e-13 * std::max(1.0, ed));
  }
}

TEST_CASE("the scalar cross term shifts a and q as the closed form says", "[are]") {
  // With S: a → a − b s / r, q → q − s² / r in the scalar roots.
  const double a = 0.7, b = 1.3, q = 2.0, r = 0.5, n = 0.4;
  const double ab = a - b * n / r, qb = q - n * n / r;
  const auto pc = ctrl::care(scalar(a), scalar(b), scalar(q), scalar(r), scalar(n));
  REQUIRE(pc.ok());
  CHECK(pc.value()(0) == Approx(scalar_care(ab, b, qb, r)).epsilon(1e-13));
  const auto pd = ctrl::dare(scalar(a), scalar(b), scalar(q), scalar(r), scalar(n));
  REQUIRE(pd.ok());
  CHECK(pd.value()(0) == Approx(scalar_dare(ab, b, qb, r)).epsilon(1e-13));
}

TEST_CASE("an unobservable, uncontrollable stable mode and a singular A are handled", "[are]") {
  // A = diag(0, s) with s = 0.5 (discrete) or −0.5 (continuous) stable, B = e₁, Q = diag(1, 0):
  // the second mode is neither reached nor observed, so P = diag(p, 0) with p the scalar root for
  // (a, b, q, r) = (0, 1, 1, 1). In discrete time A is singular.
  for (const bool discrete : {false, true}) {
    MatrixXd A = zeros(2);
    A(1, 1) = discrete ? 0.5 : -0.5;
    MatrixXd Q = zeros(2);
    Q(0, 0) = 1;
    const auto res =
        discrete ? ctrl::dare(A, col(1, 0), Q, scalar(1)) : ctrl::care(A, col(1, 0), Q, scalar(1));
    INFO((discrete ? "dare" : "care"));
    REQUIRE(res.ok());
    const double p = discrete ? scalar_dare(0, 1, 1, 1) : scalar_care(0, 1, 1, 1);
    CHECK(res.value()(0, 0) == Approx(p).epsilon(1e-13));
    CHECK(std::abs(res.value()(1, 1)) < 1e-15);
    CHECK(std::abs(res.value()(0, 1)) < 1e-15);
  }
}

TEST_CASE("the checks report each violated precondition", "[are]") {
  const MatrixXd A = mat(2, 2, {1, 1, 0, 1});
  const MatrixXd B = col(0, 1);
  const MatrixXd Q = eye(2);
  const MatrixXd R = scalar(1);
  const MatrixXd S = col(0.1, 0.2);
  for (const bool discrete : {false, true}) {
    INFO((discrete ? "dare" : "care"));
    const auto solve = [discrete](const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                                  const MatrixXd& r) {
      return discrete ? ctrl::dare(a, b, q, r) : ctrl::care(a, b, q, r);
    };
    const auto solve_s = [discrete](const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                                    const MatrixXd& r, const MatrixXd& n) {
      return discrete ? ctrl::dare(a, b, q, r, n) : ctrl::care(a, b, q, r, n);
    };
    REQUIRE(solve(A, B, Q, R).ok());
    REQUIRE(solve_s(A, B, Q, R, S).ok());

    MatrixXd bad = A;
    bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK(solve(bad, B, Q, R).status() == Status::InvalidInput);
    CHECK(solve_s(A, B, Q, R, col(0, std::numeric_limits<double>::infinity())).status() ==
          Status::InvalidInput);

    MatrixXd asym = Q;
    asym(0, 1) = 0.5;
    const auto r1 = solve(A, B, asym, R);
    CHECK(r1.status() == Status::InvalidInput);
    CHECK(std::string(r1.message()) == "Q is not symmetric");

    const auto r2 = solve(A, B, Q, scalar(-1));
    CHECK(r2.status() == Status::NotConvex);
    CHECK(std::string(r2.message()) == "R is not positive definite");

    MatrixXd indefinite = Q;
    indefinite(1, 1) = -1;
    const auto r3 = solve(A, B, indefinite, R);
    CHECK(r3.status() == Status::NotConvex);
    CHECK(std::string(r3.message()) == "Q is not positive semidefinite");

    // Q − S R⁻¹ Sᵀ = I − [[1, 1], [1, 1]] is indefinite.
    const auto r4 = solve_s(A, B, Q, R, col(1, 1));
    CHECK(r4.status() == Status::NotConvex);
    CHECK(std::string(r4.message()) == "Q - S R^-1 S^T is not positive semidefinite");

    // An unstable mode (1 or 2, depending on the domain) that B does not reach.
    const MatrixXd Au = mat(2, 2, {2, 0, 0, -0.5});
    const auto r5 = solve(Au, col(0, 1), Q, R);
    CHECK(r5.status() == Status::NotStabilizable);
    CHECK(std::string(r5.message()) == "(A, B) is not stabilizable");

    // The same unstable mode reached by B but unobserved by Q.
    MatrixXd Qo = zeros(2);
    Qo(1, 1) = 1;
    const auto r6 = solve(Au, col(1, 1), Qo, R);
    CHECK(r6.status() == Status::NotDetectable);
    CHECK(std::string(r6.message()) == "(A, Q) is not detectable");
  }
}

TEST_CASE("an asymmetric R is rejected", "[are]") {
  const MatrixXd A = eye(2);
  const MatrixXd R = mat(2, 2, {1, 0.5, 0, 1});
  const auto res = ctrl::dare(A, A, A, R);
  CHECK(res.status() == Status::InvalidInput);
  CHECK(std::string(res.message()) == "R is not symmetric");
}

TEST_CASE("modes on the stability boundary are tested", "[are]") {
  // Double integrator (eigenvalues 0, 0): detectable from the position, not from the velocity
  // alone (the position mode is unobserved and marginal).
  const MatrixXd A = mat(2, 2, {0, 1, 0, 0});
  const MatrixXd B = col(0, 1);
  MatrixXd Qv = zeros(2);
  Qv(1, 1) = 1;
  CHECK(ctrl::care(A, B, Qv, scalar(1)).status() == Status::NotDetectable);
  MatrixXd Qp = zeros(2);
  Qp(0, 0) = 1;
  CHECK(ctrl::care(A, B, Qp, scalar(1)).ok());
  // Discrete: a rotation by 90° has |λ| = 1 and B = 0 cannot reach it.
  const MatrixXd rot = mat(2, 2, {0, -1, 1, 0});
  CHECK(ctrl::dare(rot, col(0, 0), eye(2), scalar(1)).status() == Status::NotStabilizable);
}

TEST_CASE("without the checks, failures surface as MaxIterations or NumericalFailure", "[are]") {
  ctrl::AreOptions<double> off;
  off.check_preconditions = false;
  // An uncontrollable unstable mode: the iterates blow up.
  const auto blow = ctrl::dare(scalar(2), scalar(0), scalar(1), scalar(1), off);
  CHECK(blow.status() == Status::NumericalFailure);
  // An uncontrollable marginal mode with Q = 0: P = 0 is a fixed point but not stabilizing.
  const auto marginal = ctrl::dare(scalar(1), scalar(0), scalar(0), scalar(1), off);
  CHECK(marginal.status() == Status::NumericalFailure);
  CHECK(std::string(marginal.message()) == "the solution does not stabilize the closed loop");
  const auto marginal_c = ctrl::care(scalar(0), scalar(0), scalar(0), scalar(1), off);
  CHECK(marginal_c.status() == Status::NumericalFailure);
  // R must still factor.
  CHECK(ctrl::care(scalar(1), scalar(1), scalar(1), scalar(-1), off).status() == Status::NotConvex);
  // A residual bound of zero rejects any rounded solution.
  ctrl::AreOptions<double> strict;
  strict.residual_tolerance = 0;
  const MatrixXd A = mat(2, 2, {0.3, 1.1, -0.7, 0.9});
  const auto r = ctrl::dare(A, col(0.2, 1), eye(2), scalar(0.3), strict);
  CHECK(r.status() == Status::NumericalFailure);
  CHECK(std::string(r.message()) == "the residual of the solution is too large");
}

TEST_CASE("an uncontrollable mode at exactly 1 is never reported solved (fuzz findings)", "[are]") {
  // A = I with one input: the mode along w = (7.25, -0.5625), wᵀB = 0, stays at 1 under every
  // gain. With Q certified definite the PBH test is skipped; the stability certificate must
  // then have a margin that rounding cannot fake.
  const MatrixXd Q = mat(2, 2, {60.2890625, 19.15625, 19.15625, 36.7890625});
  const auto r = ctrl::dare(eye(2), col(0.5625, 7.25), Q, scalar(53.47265625));
  CHECK_FALSE(r.ok());
  CHECK((r.status() == Status::NotStabilizable || r.status() == Status::NumericalFailure));
  // The same with a cross term, three states.
  const MatrixXd Q3 = mat(3, 3, {7.1875, 0, 0, 0, 4.1875, 0, 0, 0, 6.875});
  const auto r3 = ctrl::dare(eye(3), mat(3, 1, {7.1875, 6.0625, 7.3125}), Q3, scalar(16),
                             mat(3, 1, {-4.9375, -4.9375, 0.703125}));
  CHECK_FALSE(r3.ok());
  CHECK((r3.status() == Status::NotStabilizable || r3.status() == Status::NumericalFailure));
  // A cross term that cancels A in the reduced closed loop: BR⁻¹Sᵀ has entries of 960 next to
  // A's 1, so Ā − BK̄ rounded the closed-loop eigenvalue 1 − 2e-98 of this (indefinite joint
  // weight, Q up to 1e194) problem to 1 − 1e-13, inside the margin. A − BK with the gain the
  // user applies keeps it at 1 and is certified as well.
  const MatrixXd Qc = mat(
      2, 2, {17.41015625, 1.6487149933514523e+97, 1.6487149933514523e+97, 1.9276311609453768e+194});
  const MatrixXd Ac = mat(2, 2, {1, 0.25, 0, 1}), Bc = col(0, -3.75), Sc = col(-4, -4);
  CHECK(ctrl::dare(Ac, Bc, Qc, scalar(0.015625), Sc).status() == Status::NumericalFailure);
  // A genuine closed loop near the boundary is still solved: an integrator with a small state
  // weight has rho(A - BK) = 1 - O(sqrt(q)), here about 1 - 1e-4.
  const auto slow = ctrl::dare(scalar(1), scalar(1), scalar(1e-8), scalar(1));
  REQUIRE(slow.ok());
  const double k = slow.value()(0) / (1 + slow.value()(0));
  CHECK(1 - k == Approx(1 - 1e-4).epsilon(1e-6));
  // The margin is an option, checked like the others.
  ctrl::AreOptions<double> bad;
  bad.stability_margin = 1;
  CHECK(ctrl::dare(scalar(0.5), scalar(1), scalar(1), scalar(1), bad).status() ==
        Status::InvalidInput);
  bad.stability_margin = std::numeric_limits<double>::quiet_NaN();
  CHECK(ctrl::dare(scalar(0.5), scalar(1), scalar(1), scalar(1), bad).status() ==
        Status::InvalidInput);
}

TEST_CASE("a CARE pole that the reduced closed loop puts left of 0 is checked in A - BK (fuzz)",
          "[are]") {
  // (A, B) is nearly uncontrollable at 0 (σ_min[A, B] / σ_max = 1.4e-8). The P the solver
  // reached had a small residual and its reduced closed loop passed the certificate, but
  // A − BK with K = R⁻¹BᵀP has a pole at +3.7e-4 (60-digit arithmetic); scipy's Schur solution
  // has one at +3.3e-4, with a relative residual of 0.04. Certified in A − BK, no P is stable.
  const MatrixXd A = mat(4, 4,
                         {-4, -4, 1e4, 1e4, -4, -4, 1e4, 1e4, -4, -2.7439921770593628e-225, 1e4,
                          1e4, -4, 1e4, -4.6397771948285101e-224, 1e4});
  const MatrixXd B = mat(4, 2, {-1.25, 1e4, -4, 1e4, 1e4, 1e4, 1e4, 1e4});
  MatrixXd Q = MatrixXd::Constant(4, 4, 4e8);
  Q.row(3).setConstant(99961875), Q.col(3).setConstant(99961875);
  Q(3, 3) = 100000016.06640625;
  const MatrixXd R = mat(2, 2, {27.28125, 26.28125, 26.28125, 27.28125});
  const auto r = ctrl::care(A, B, Q, R);
  CHECK(r.status() == Status::NumericalFailure);
}

TEST_CASE("a CARE whose PB cancels is refined on a residual that is not G's rounding (fuzz)",
          "[are]") {
  // B₁P₁₁ + B₃P₁₃ = −2.06 · 1.5e11 + 1000 · 3.1e8 cancels to 1e-6 of its terms. The residual
  // ĀᵀP + PĀ − PGP + Q̄ computed from G = BR⁻¹Bᵀ carries G's rounding times ‖P‖²: it read
  // 3.4e-6 of its terms where the exact value is 6.8e-5 (rational arithmetic), so the defect
  // correction stopped there and the result was outside the ε^⅓ contract. Evaluated from
  // Z = L⁻¹(BᵀP), it refines to 2e-10. Checked here in long double.
  const MatrixXd A = mat(3, 3, {1, 1, 0, -6.2500000000000005e-17, -4, 0, 2.0312507231719921, 1, 1});
  const MatrixXd B = mat(3, 1, {-2.0625, -7.3774315856518119e-200, 1000});
  const MatrixXd Q = mat(3, 3,
                         {3000000.0010000002, 1004187.5, 3812.5, 1004187.5, 1000011.73928125,
                          2814.59375, 3812.5, 2814.59375, 8.4111562499999994});
  const auto r = ctrl::care(A, B, Q, scalar(0.5));
  REQUIRE(r.ok());
  CHECK(care_relative_residual(A, B, Q, 0.5, r.value()) <= 1e-9L);
}

TEST_CASE("a DARE whose residual overflows is a NumericalFailure (fuzz finding)", "[are]") {
  // The mode at −4 is moved only by B₂₁ = −1.6e-180, so the stabilizing P₂₂ is of order
  // q/B₂₁² ≈ 1e357, beyond the overflow threshold. The iteration stopped at P₂₂ = 3.2e304 with
  // P₁₁ = −89 (P indefinite); its residual and the residual's terms both overflowed, and
  // ∞ ≤ ε^⅓ · ∞ passed as Ok. The failed solve is then diagnosed by the PBH test, for which
  // B₂₁ next to ‖B‖ = 4 is an uncontrollable mode at working precision.
  const MatrixXd A = mat(2, 2, {-0.9375, -4, 1.7404303910103265e-307, -4});
  const MatrixXd B = mat(2, 3, {-4, 0, 0, -1.6266692489117523e-180, 0, 0});
  const MatrixXd R = mat(3, 3, {32.015625, 31.5, 31.5, 31.5, 49, 48, 31.5, 48, 49});
  const auto r = ctrl::dare(A, B, 0.001 * eye(2), R);
  CHECK((r.status() == Status::NumericalFailure || r.status() == Status::NotStabilizable));
  ctrl::AreOptions<double> unchecked;
  unchecked.check_preconditions = false;  // no diagnosis: the overflow itself is reported
  CHECK(ctrl::dare(A, B, 0.001 * eye(2), R, unchecked).status() == Status::NumericalFailure);
}

TEST_CASE("a DARE with an ill-conditioned R is refined in the original data (fuzz)", "[are]") {
  // cond(R) = 2e6 with a cross term and two equal columns of B: the residual in the reduced data
  // (Ā = A − BR⁻¹Sᵀ, Q̄ = Q − SR⁻¹Sᵀ) carries cond(R)·ε, and P stopped at 7.9e-6 of the
  // residual's terms in the original data (rational arithmetic; scipy's P 1.2e-12). Refined on
  // the original data's residual in long double, it reaches 5e-9.
  const MatrixXd A = mat(2, 2, {1, 0, -3.5625, 0.25});
  const MatrixXd B = mat(2, 3, {1, 1000, 1000, -7.3774315742254835e-200, 1000, 1000});
  const MatrixXd Q = mat(2, 2, {1000003.0625, 998250, 998250, 2000000});
  const MatrixXd R = mat(3, 3, {3000001, -2000, 1000, -2000, 11, 1, 1000, 1, 2.125});
  const MatrixXd S = MatrixXd::Constant(2, 3, -4);
  const auto r = ctrl::dare(A, B, Q, R, S);
  REQUIRE(r.ok());
  CHECK(dare_relative_residual(A, B, Q, R, S, r.value()) <= 1e-7L);
}

TEST_CASE("a CARE residual is certified with its rounding (fuzz finding)", "[are]") {
  // P reaches 2e22 with P₃₃ ≈ −P₃₄ ≈ P₄₄, so PA cancels from 1.7e23 to terms of 3.5e12, and the
  // rounding of the residual's evaluation in double (about 5e-6 of the terms) is as large as the
  // ε^⅓ = 6.06e-6 contract. The residual evaluated in long double is 6.64e-6: Ok broke the
  // contract. Computed residual plus its rounding bound must meet it, or the residual evaluated
  // in the wider type.
  const double e = -2.7049442424493675e-11;
  const MatrixXd A =
      mat(4, 4, {-3.9375, e, -4, -4, e, e, -4, -4, e, e, -4, e, e, 1.0307327432790676e-309, -4, e});
  const MatrixXd B = mat(4, 1, {e, e, e, -2.7049442424493652e-11});
  const MatrixXd Q =
      mat(4, 4,
          {1, -4, 0.49999999998647532, 0.49999999998647532, -4, 22.81640625, -3.2812499999995,
           -3.03125, 0.49999999998647532, -3.2812499999995, 0.75, 0.75000000000050004,
           0.49999999998647532, -3.03125, 0.75000000000050004, 1});
  const auto r = ctrl::care(A, B, Q, scalar(0.5));
  if (r.ok())
    CHECK(care_relative_residual(A, B, Q, 0.5, r.value()) <= 6.06e-6L);
  else
    CHECK(r.status() == Status::NumericalFailure);
}

TEST_CASE("a closed loop with entries spanning the exponent range is certified (fuzz)", "[are]") {
  // Q = 0 and P = 0 leave A − BK = A, whose eigenvalues are ±1.35e5i; the certificate's
  // rescaling flushed A₂₁ = 3.1e-294 to 0 and passed it as nilpotent.
  const MatrixXd A =
      mat(2, 2, {0, -5.8290068230832785e+303, 3.132204800834629e-294, 2.7292063797921126e-190});
  const auto r =
      ctrl::dare(A, col(2.5, -4.3091033405971299e+214), zeros(2), scalar(2.8576531597161466e+161));
  CHECK(r.status() == Status::NumericalFailure);
}

TEST_CASE("a closed loop that rests on the last digit of the gain is not certified (fuzz)",
          "[are]") {
  // The exact gain of the returned P makes A − BK nearly nilpotent (poles 1.8e-17 and 0, in
  // rational arithmetic), but only with K₂ = 3.3125/3.125 to 68 digits next to A₂₁ = 5.4e67: any
  // gain in double leaves (A − BK)₁₂ of about 1e-16, and poles of about 1e25. The one rounding
  // that cancelled exactly passed the certificate.
  const MatrixXd A = mat(2, 2, {-8.5597459243658644e-26, 3.3125, 5.3919893334303506e+67, 2.3125});
  const MatrixXd Q = mat(2, 2, {9.0390625, 6.7890625, 6.7890625, 7.703125});
  const auto r = ctrl::dare(A, col(3.125, 2.8125), Q, scalar(6.56640625));
  CHECK(r.status() == Status::NumericalFailure);
}

TEST_CASE("a CARE residual near the tolerance is decided in the wider type (fuzz finding)",
          "[are]") {
  // P reaches 3e12 with P₃₃ ≈ −P₃₄ ≈ P₄₄; BᵀP cancels from 1e13 to Z = L⁻¹(BᵀP) of about 100,
  // whose rounding the bound on PA does not cover. Ok came at 6.49e-6 of the terms (long
  // double) against the 6.06e-6 contract; evaluated again in the wider type, the residual is
  // judged as it is.
  const double e = -2.7049442424493675e-11;
  const MatrixXd A =
      mat(4, 4,
          {-3.9375, e, -0.9375, 2.7756357965182487e-300, e, e, -0.9375, -3.875, e,
           -2.7049442424493581e-11, -0.9375, 7.2964673504685109e-304, -2.6382475942450112e-11,
           1.0307327432790676e-309, -0.9375, -2.6393134083486514e-11});
  const MatrixXd B = mat(4, 1, {4.2352841142973863e-305, -4, -0.9375, -0.9375});
  MatrixXd Q = MatrixXd::Constant(4, 4, 3.515625);
  Q.row(1).setConstant(3.57421875), Q.col(1).setConstant(3.57421875);
  Q(1, 1) = 3.63671875;
  const auto r = ctrl::care(A, B, Q, scalar(0.87890625));
  if (r.ok())
    CHECK(care_relative_residual(A, B, Q, 0.87890625, r.value()) <= 6.06e-6L);
  else
    CHECK(r.status() == Status::NumericalFailure);
}

TEST_CASE("Q and R enter through their symmetric parts (fuzz finding)", "[are]") {
  // R is symmetric within the check tolerance (R₁₂ − R₂₁ = −1.4e-6 next to max|R| = 3e4) and
  // cond(R) = 1.4e7, so its two readings are different equations: the solution of the lower
  // triangle's (what a Cholesky factor reads) left 6.1e-5 of the terms, in rational
  // arithmetic, in the equation of ½(R + Rᵀ).
  const MatrixXd A =
      mat(5, 5, {100,   0.8125, 2.3125, 1e8,    2.625,    100,   2.0625, 3.125,  10000,
                 2.625, 100,    3.5,    2.0625, 6.25e-17, 0.001, 100,    0.5625, 3.25,
                 2.625, 2.625,  100,    3.25,   2.5625,   2.625, 2.625});
  const MatrixXd B = mat(5, 3,
                         {2.9375, 100, 100, 512, 3.0625, 272, 100, 1984.2499732971191, 100, 100,
                          100, 100, 100, 100, 100.0115966796875});
  const MatrixXd Q = 40000 * eye(5);
  const MatrixXd R = mat(3, 3,
                         {30000, 19612.5 - 1.430511474609375e-06, 9231.25, 19612.5, 20015.015625,
                          -1156.25, 9231.25, -1156.25, 10029.558828125004});
  const MatrixXd symmetric = (R + R.transpose()) / 2;  // exact here
  MatrixXd lower = R.triangularView<Eigen::Lower>();
  lower.triangularView<Eigen::StrictlyUpper>() =
      R.triangularView<Eigen::StrictlyLower>().transpose();
  const auto given = ctrl::care(A, B, Q, R);
  const auto sym = ctrl::care(A, B, Q, symmetric);
  const auto low = ctrl::care(A, B, Q, lower);
  REQUIRE(given.ok());
  REQUIRE(sym.ok());
  REQUIRE(low.ok());
  CHECK(given.value() == sym.value());
  // The readings differ far beyond rounding, so the equality above tells them apart.
  CHECK((low.value() - sym.value()).norm() > 1e-8 * sym.value().norm());
  // The discrete equation with the same weights, on a stable A.
  const MatrixXd Ad = 0.5 * eye(5);
  const auto dgiven = ctrl::dare(Ad, B, Q, R), dsym = ctrl::dare(Ad, B, Q, symmetric);
  REQUIRE(dgiven.ok());
  REQUIRE(dsym.ok());
  CHECK(dgiven.value() == dsym.value());
  CHECK(dare_relative_residual(Ad, B, Q, symmetric, MatrixXd::Zero(5, 3), dgiven.value()) <=
        1e-12L);
}

TEST_CASE("weights whose symmetric part overflows are invalid input", "[are]") {
  // R is positive definite, but ½(R₁₂ + R₂₁) = ½(2e308) overflows in the sum.
  const double big = std::numeric_limits<double>::max();
  const MatrixXd R = mat(2, 2, {big, 1e308, 1e308, big});
  const auto r = ctrl::dare(mat(2, 2, {0.5, 1, 0, 2}), eye(2), eye(2), R);
  CHECK(r.status() == Status::InvalidInput);
  CHECK(std::string(r.message()) == "the symmetric part of Q or R overflows");
  CHECK(ctrl::care(zeros(2), eye(2), R, eye(2)).status() == Status::InvalidInput);
}

TEST_CASE("a closed loop certified only near the boundary is checked by PBH (fuzz finding)",
          "[are]") {
  // A has an eigenvalue at +7.4e-82 whose left eigenvector w has |wᵀB| = 2.3e-74 |w||B| (80-digit
  // arithmetic): no gain stabilizes it. The rounding of BK (entries of 1) moved that pole of
  // A − BK to −9.4e-14, which the certificate's margin of 64ε passed, and care returned Ok.
  const double e = 1e-8;
  const MatrixXd A = mat(5, 5,
                         {1,
                          1,
                          e,
                          e,
                          e,
                          -6.2500000000000005e-17,
                          -1.9656826079092812e-236,
                          e,
                          e,
                          e,
                          2.0292975981719921,
                          e,
                          e,
                          e,
                          e,
                          1,
                          e,
                          e,
                          e,
                          e,
                          -4,
                          e,
                          e,
                          e,
                          -0.75});
  MatrixXd Q = MatrixXd::Constant(5, 5, 5.0000000000000004e-16);
  Q.diagonal().setConstant(0.0010000000000005001);
  const auto r = ctrl::care(A, MatrixXd::Constant(5, 1, e), Q, scalar(1));
  CHECK(r.status() == Status::NotStabilizable);
}

TEST_CASE("the iteration cap reports MaxIterations with the last iterate", "[are]") {
  ctrl::AreOptions<double> capped;
  capped.max_iterations = 1;
  const MatrixXd A = mat(2, 2, {0.99, 1, 0, 0.98});
  const auto res = ctrl::dare(A, col(0, 1), eye(2), scalar(100), capped);
  CHECK(res.status() == Status::MaxIterations);
  CHECK(res.value().allFinite());
  CHECK(res.value()(0, 0) > 1);
  const auto full = ctrl::dare(A, col(0, 1), eye(2), scalar(100));
  REQUIRE(full.ok());
  CHECK(full.value()(0, 0) > res.value()(0, 0));
}

TEST_CASE("run-time sizes that do not fit are named", "[are]") {
  const MatrixXd A = mat(2, 2, {0.1, 1, 0.4, -0.5});
  const MatrixXd B = col(0.3, 1);
  const MatrixXd Q = eye(2);
  const MatrixXd R = scalar(2);
  const MatrixXd S = col(0.1, -0.2);
  for (const bool discrete : {false, true}) {
    INFO((discrete ? "dare" : "care"));
    REQUIRE((discrete ? ctrl::dare(A, B, Q, R, S) : ctrl::care(A, B, Q, R, S)).ok());
    const MatrixXd Bwrong = MatrixXd::Ones(3, 1);
    const auto wrong = discrete ? ctrl::dare(A, Bwrong, Q, R) : ctrl::care(A, Bwrong, Q, R);
    CHECK(wrong.status() == Status::InvalidInput);
    CHECK(std::string(wrong.message()) == "B must have nx rows and nu >= 1 columns");
    const MatrixXd Swrong = MatrixXd::Ones(2, 2);
    const auto wrong_s = discrete ? ctrl::dare(A, B, Q, R, Swrong) : ctrl::care(A, B, Q, R, Swrong);
    CHECK(wrong_s.status() == Status::InvalidInput);
    CHECK(std::string(wrong_s.message()) == "S must have nx rows and nu columns");
    const MatrixXd empty(0, 0);
    CHECK(ctrl::dare(empty, MatrixXd(0, 1), empty, R).status() == Status::InvalidInput);
  }
}
