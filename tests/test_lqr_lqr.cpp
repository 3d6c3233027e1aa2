// lqr and dlqr: closed forms, optimality of K against perturbed gains (costs from Lyapunov
// equations solved here by Kronecker products), the cross weight, statuses and allocations.

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <random>
#include <string>

#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/lu.hpp"
#include "ctrl/linalg/symmetric_eigenvalues.hpp"
#include "ctrl/lqr/lqr.hpp"
#include "ctrl/lqr/pbh.hpp"
#include "support/allocation_counter.hpp"
#include "support/lqr_reference.hpp"

namespace {

using ctrl::Matrix;
using ctrl::SquareMatrix;
using ctrl::Status;
using ctrl_test::mul;
using ctrl_test::tr;
using Eigen::MatrixXd;
using M2 = SquareMatrix<double, 2>;

// A 2 × 2 matrix from its entries row by row.
M2 m2(double a, double b, double c, double d) {
  M2 m;
  m << a, b, c, d;
  return m;
}

// Cost matrix X of u = −Kx for the stage cost xᵀQx + 2xᵀNu + uᵀRu: the closed loop's Lyapunov
// equation A_cᵀX + XA_c + M = 0 (continuous) or X = A_cᵀXA_c + M (discrete), with
// M = Q − NK − KᵀSᵀ + KᵀRK, solved as one n²×n² linear system (by ctrl's partial-pivoting LU
// on run-time sizes, tested in test_linalg_factorizations.cpp, which the Riccati solvers' own
// certificates do not use).
MatrixXd cost_of_gain(bool discrete, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                      const MatrixXd& R, const MatrixXd& S, const MatrixXd& K) {
  const Eigen::Index n = A.rows();
  const MatrixXd Ac = A - mul(B, K);
  const MatrixXd SK = mul(S, K);
  const MatrixXd M = Q - SK - tr(SK) + mul(tr(K), R, K);
  MatrixXd L = MatrixXd::Zero(n * n, n * n);
  // vec(AcᵀX) = (I ⊗ Acᵀ) vec X, vec(XAc) = (Acᵀ ⊗ I) vec X, vec(AcᵀXAc) = (Acᵀ ⊗ Acᵀ) vec X.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < n; ++k)
        for (Eigen::Index l = 0; l < n; ++l) {
          // Row (i, j) of X's equation, column (k, l) of X, column-major vec index.
          const Eigen::Index row = i + j * n, col = k + l * n;
          double v = 0;
          if (discrete) {
            v = (row == col ? 1.0 : 0.0) - Ac(k, i) * Ac(l, j);
          } else {
            if (l == j) v += Ac(k, i);
            if (k == i) v += Ac(l, j);
          }
          L(row, col) = v;
        }
  MatrixXd x = Eigen::Map<const MatrixXd>(M.data(), n * n, 1);
  if (!discrete) x = -x;
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1> pivots(n * n);
  REQUIRE(ctrl::lu_in_place(L, pivots));
  ctrl::lu_solve_in_place(L, pivots, x);
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return (X + tr(X)) / 2;
}

}  // namespace

// Fixed sizes are tested at 2 × 2 below (as many inputs as states: every matrix of the solvers
// then has one type, which makes the fixed size much cheaper to compile); the other tests use
// dynamic sizes, so that this file compiles two instantiations of the solvers, not one per size.
TEST_CASE("lqr of the double integrator: K = [1, sqrt 3], eigenvalues (-sqrt 3 ± i)/2", "[lqr]") {
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  const MatrixXd B = Eigen::Vector2d(0, 1);
  const auto res = ctrl::lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Constant(1, 1, 1));
  REQUIRE(res.ok());
  CHECK(res->K(0, 0) == Approx(1).epsilon(1e-13));
  CHECK(res->K(0, 1) == Approx(std::sqrt(3.0)).epsilon(1e-13));
  for (int i = 0; i < 2; ++i) {
    CHECK(res->eigenvalues(i).real() == Approx(-std::sqrt(3.0) / 2).epsilon(1e-12));
    CHECK(std::abs(res->eigenvalues(i).imag()) == Approx(0.5).epsilon(1e-12));
  }
  CHECK(res->eigenvalues(0).imag() == Approx(-res->eigenvalues(1).imag()).epsilon(1e-12));
}

TEST_CASE("scalar dlqr: K = abp/(r + b²p) from the closed-form p", "[lqr]") {
  const double a = 1.5, b = 0.7, q = 2, r = 0.3;
  const double c = r - q * b * b - a * a * r;
  const double p = (-c + std::sqrt(c * c + 4 * b * b * q * r)) / (2 * b * b);
  const auto one = [](double v) { return MatrixXd::Constant(1, 1, v); };
  const auto res = ctrl::dlqr(one(a), one(b), one(q), one(r));
  REQUIRE(res.ok());
  CHECK(res->P(0) == Approx(p).epsilon(1e-13));
  CHECK(res->K(0) == Approx(a * b * p / (r + b * b * p)).epsilon(1e-13));
  CHECK(res->eigenvalues(0).real() == Approx(a - b * res->K(0)).epsilon(1e-13));
  CHECK(std::abs(res->eigenvalues(0)) < 1);
  // The ½-weighted cost ½Σ q x² + r u² of the closed loop from x0 is the cost-to-go ½p x0².
  const double x0 = 0.8;
  double x = x0, J = 0;
  for (int t = 0; t < 2000; ++t) {
    const double u = -res->K(0) * x;
    J += 0.5 * (q * x * x + r * u * u);
    x = a * x + b * u;
  }
  CHECK(J == Approx(0.5 * p * x0 * x0).epsilon(1e-12));
}

TEST_CASE("lqr and dlqr use the symmetric part of R, as the Riccati solvers do", "[lqr]") {
  MatrixXd A(2, 2);
  A << 1, 0.1, 0, 1;
  const MatrixXd B = 0.1 * MatrixXd::Identity(2, 2), Q = MatrixXd::Identity(2, 2);
  MatrixXd R(2, 2), symmetric(2, 2), lower(2, 2);
  const double d = std::ldexp(1.0, -40);  // asymmetry inside the check tolerance (1e-10 · 2)
  R << 2, 1 + d, 1, 1;
  symmetric << 2, 1 + d / 2, 1 + d / 2, 1;
  lower << 2, 1, 1, 1;
  for (const bool discrete : {false, true}) {
    const auto design = [&](const MatrixXd& weight) {
      return discrete ? ctrl::dlqr(A, B, Q, weight) : ctrl::lqr(A, B, Q, weight);
    };
    const auto given = design(R), sym = design(symmetric), low = design(lower);
    REQUIRE(given.ok());
    REQUIRE(sym.ok());
    REQUIRE(low.ok());
    CHECK(given->P == sym->P);
    CHECK(given->K == sym->K);
    CHECK(low->K != sym->K);  // the two readings differ, so the equalities can fail
  }
}

TEST_CASE("dlqr and lqr take Eigen expressions and name a wrong size", "[lqr]") {
  MatrixXd A(2, 2);
  A << 1, 0.1, 0, 1;
  const MatrixXd B = Eigen::Vector2d(0, 0.1);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Constant(1, 1, 2.0);
  const MatrixXd R01 = 0.1 * R;
  const auto plain = ctrl::dlqr(A, B, Q, R01);
  const auto expression = ctrl::dlqr(A, B, Q, 0.1 * R);
  REQUIRE(plain.ok());
  REQUIRE(expression.ok());
  CHECK(expression->K == plain->K);
  const auto continuous = ctrl::lqr(A, B, 2.0 * Q, R, MatrixXd::Zero(2, 1));
  REQUIRE(continuous.ok());
  const auto wrong = ctrl::dlqr(A, B, Q, MatrixXd::Identity(2, 2));
  CHECK(wrong.status() == Status::InvalidInput);
  CHECK(std::string(wrong.message()) == "R must have nu rows and nu columns");
}

TEST_CASE("is_stabilizable and is_detectable take the time domain as a template argument",
          "[lqr][pbh]") {
  using ctrl::TimeDomain;
  // The mode 0.5 is neither controllable from B nor observable from C: unstable in continuous
  // time, stable in discrete time. The mode 2 is controllable and observable.
  MatrixXd A(2, 2);
  A << 0.5, 0, 0, 2;
  const MatrixXd B = Eigen::Vector2d(0, 1);
  const MatrixXd C = Eigen::RowVector2d(0, 1);
  CHECK_FALSE(ctrl::is_stabilizable<TimeDomain::Continuous>(A, B));
  CHECK(ctrl::is_stabilizable<TimeDomain::Discrete>(A, B));
  CHECK_FALSE(ctrl::is_detectable<TimeDomain::Continuous>(A, C));
  CHECK(ctrl::is_detectable<TimeDomain::Discrete>(A, C));
  CHECK(ctrl::is_stabilizable<TimeDomain::Continuous>(A, MatrixXd::Identity(2, 2)));
  CHECK_FALSE(ctrl::is_stabilizable<TimeDomain::Discrete>(A, MatrixXd::Ones(3, 1)));
}

TEST_CASE("K minimizes the cost among perturbed gains, with and without S", "[lqr]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  const auto random = [&](Eigen::Index r, Eigen::Index c) {
    MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i)
      m(i) = gauss(rng);
    return m;
  };
  for (int trial = 0; trial < 6; ++trial) {
    const bool discrete = trial % 2 == 1;
    const bool cross = trial >= 2;
    const Eigen::Index n = 3, m = 2;
    const MatrixXd A = random(n, n) * (discrete ? 0.6 : 1.0);
    const MatrixXd B = random(n, m);
    const MatrixXd Cq = random(n, n);
    const MatrixXd R = MatrixXd::Identity(m, m) + 0.2 * MatrixXd::Ones(m, m);
    const MatrixXd S = cross ? MatrixXd(0.2 * random(n, m)) : MatrixXd::Zero(n, m);
    // Q = CᵀC + S R⁻¹ Sᵀ makes Q − S R⁻¹ Sᵀ = CᵀC > 0.
    MatrixXd factor = R, RinvSt = S.transpose();
    REQUIRE(ctrl::cholesky_in_place(factor));
    ctrl::cholesky_solve_in_place(factor, RinvSt);
    const MatrixXd Q = mul(tr(Cq), Cq) + mul(S, RinvSt);
    const auto res = cross ? (discrete ? ctrl::dlqr(A, B, Q, R, S) : ctrl::lqr(A, B, Q, R, S))
                           : (discrete ? ctrl::dlqr(A, B, Q, R) : ctrl::lqr(A, B, Q, R));
    INFO("trial " << trial);
    REQUIRE(res.ok());
    const MatrixXd X = cost_of_gain(discrete, A, B, Q, R, S, res->K);
    CHECK((X - res->P).cwiseAbs().maxCoeff() < 1e-9 * (1 + res->P.cwiseAbs().maxCoeff()));
    for (int k = 0; k < 5; ++k) {
      const MatrixXd K2 = res->K + 1e-3 * random(m, n);
      const MatrixXd X2 = cost_of_gain(discrete, A, B, Q, R, S, K2);
      const MatrixXd difference = X2 - X;
      const auto gap = ctrl::symmetric_eigenvalues(difference);
      REQUIRE(gap.ok());
      CHECK(gap->minCoeff() > -1e-10);
      CHECK(gap->maxCoeff() > 0);
    }
  }
}

TEST_CASE("lqr passes on the Riccati solver's failure", "[lqr]") {
  MatrixXd A(2, 2);
  A << 2, 0, 0, -0.5;
  const MatrixXd B = Eigen::Vector2d(0, 1);
  const auto c = ctrl::lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Constant(1, 1, 1));
  CHECK(c.status() == Status::NotStabilizable);
  CHECK(std::string(c.message()) == "(A, B) is not stabilizable");
  const auto d = ctrl::dlqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Constant(1, 1, -1));
  CHECK(d.status() == Status::NotConvex);
  const auto wrong =
      ctrl::dlqr(A, MatrixXd::Ones(3, 1), MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  CHECK(wrong.status() == Status::InvalidInput);
  CHECK(std::string(wrong.message()) == "B must have nx rows and nu >= 1 columns");
}

TEST_CASE("fixed-size care, dare, lqr and dlqr do not allocate and match dynamic sizes",
          "[lqr][are]") {
  const M2 A = m2(1, 0.1, 0.05, 1);
  const M2 B = m2(0.005, 0, 0.1, 0.05);
  const M2 S = m2(0.01, 0, 0, 0.02);
  const M2 Q = M2::Identity();
  const M2 R = m2(1, 0.2, 0.2, 0.5);
  ctrl::AreOptions<double> off;
  off.check_preconditions = false;
  bool all_ok = true;
  ctrl::LqrSolution<double, 2, 2> s1, s2;
  M2 p_on, p_off, p_care_s;
  const long allocations = ctrl_test::count_allocations([&] {
    const auto d = ctrl::dlqr(A, B, Q, R, S);
    const auto c = ctrl::lqr(A, B, Q, R);
    const auto on = ctrl::dare(A, B, Q, R);
    const auto off_d = ctrl::dare(A, B, Q, R, off);
    const auto off_c = ctrl::care(A, B, Q, R, S, off);
    all_ok = d.ok() && c.ok() && on.ok() && off_d.ok() && off_c.ok();
    s1 = d.value();
    s2 = c.value();
    p_on = on.value();
    p_off = off_d.value();
    p_care_s = off_c.value();
  });
  CHECK(all_ok);
  CHECK(allocations == 0);
  // Skipping the checks does not change the answer.
  CHECK((p_on.array() == p_off.array()).all());
  const MatrixXd Ad = A, Bd = B, Qd = Q, Rd = R, Sd = S;
  const auto dd = ctrl::dlqr(Ad, Bd, Qd, Rd, Sd);
  const auto cd = ctrl::lqr(Ad, Bd, Qd, Rd);
  const auto care_s = ctrl::care(Ad, Bd, Qd, Rd, Sd);
  REQUIRE((dd.ok() && cd.ok() && care_s.ok()));
  // Fixed sizes invert by Gauss–Jordan with lazy products, dynamic sizes solve with LU and
  // blocked products: the same iteration with different rounding.
  CHECK((dd->K - s1.K).norm() < 1e-12 * s1.K.norm());
  CHECK((cd->K - s2.K).norm() < 1e-12 * s2.K.norm());
  // The Riccati solutions themselves, with the cross weight in both domains (dare through dlqr).
  const auto gap = [](const MatrixXd& a, const MatrixXd& b) {
    return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
  };
  CHECK(gap(dd->P, s1.P) < 1e-13);
  CHECK(gap(cd->P, s2.P) < 1e-13);
  CHECK(gap(care_s.value(), p_care_s) < 1e-13);
}

TEST_CASE("the precondition checks of fixed sizes do not allocate when they run the PBH tests",
          "[lqr][are]") {
  // Q = e₁e₁ᵀ is only semidefinite, so the checks compute the eigenvalues of A and run the PBH
  // rank tests before solving; a mode that B does not reach makes them fail.
  const M2 A = m2(1, 0.1, 0.05, 1);
  const M2 B = m2(0.005, 0, 0.1, 0.05);
  const M2 Q = m2(1, 0, 0, 0);
  const M2 R = m2(1, 0.2, 0.2, 0.5);
  // The unstable mode e₁ of Au is not reached by Bu.
  const M2 Au = m2(2, 0, 0, 0.5);
  const M2 Bu = m2(0, 0, 1, 1);
  Status dare_status{}, care_status{}, unreached{};
  const long allocations = ctrl_test::count_allocations([&] {
    dare_status = ctrl::dare(A, B, Q, R).status();
    care_status = ctrl::care(A, B, Q, R).status();
    unreached = ctrl::dare(Au, Bu, Q, R).status();
  });
  CHECK(dare_status == Status::Ok);
  CHECK(care_status == Status::Ok);
  CHECK(unreached == Status::NotStabilizable);
  CHECK(allocations == 0);
}
