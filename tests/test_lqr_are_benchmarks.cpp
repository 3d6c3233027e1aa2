// Accuracy on the CAREX and DAREX benchmark collections (Benner, Laub and Mehrmann 1995; Abels
// and Benner 1999): for every example that meets the preconditions, the residual of our P is no
// larger than the residual of scipy's solution, both evaluated here by the same code in long
// double (so the comparison is not blurred by the rounding of the evaluation itself), or below
// the rounding floor 4ε·(sum of the norms of the residual's terms). The cases and scipy's
// solutions come from tests/data/make_are_benchmarks.py.

#include <Eigen/Cholesky>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "support/test_data.hpp"

namespace {

using Eigen::MatrixXd;

struct Case {
  int group = 0, number = 0;
  MatrixXd A, B, Q, R, N, X;
  double scipy_residual = 0;
};

// Parses the flat number stream written by make_are_benchmarks.py.
std::vector<Case> read_cases(const std::string& file) {
  const std::vector<double> v = ctrl_test::read_numbers(file);
  std::vector<Case> cases;
  if (v.empty()) return cases;
  std::size_t at = 0;
  const auto next = [&] { return at < v.size() ? v[at++] : 0.0; };
  const auto matrix = [&](Eigen::Index rows, Eigen::Index cols) {
    MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        m(i, j) = next();
    return m;
  };
  const int count = static_cast<int>(next());
  for (int c = 0; c < count; ++c) {
    Case k;
    k.group = static_cast<int>(next());
    k.number = static_cast<int>(next());
    const auto n = static_cast<Eigen::Index>(next());
    const auto m = static_cast<Eigen::Index>(next());
    const bool has_n = next() != 0;
    k.A = matrix(n, n);
    k.B = matrix(n, m);
    k.Q = matrix(n, n);
    k.R = matrix(m, m);
    k.N = has_n ? matrix(n, m) : MatrixXd::Zero(n, m);
    k.X = matrix(n, n);
    k.scipy_residual = next();
    cases.push_back(k);
  }
  return cases;
}

using MatrixXl = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

struct Residual {
  double norm;   // ‖residual‖_F, evaluated in long double
  double terms;  // sum of the Frobenius norms of its terms
};

// ‖AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q‖_F.
Residual care_residual(const Case& k, const MatrixXd& Xd) {
  const MatrixXl A = k.A.cast<long double>(), B = k.B.cast<long double>();
  const MatrixXl Q = k.Q.cast<long double>(), R = k.R.cast<long double>();
  const MatrixXl X = Xd.cast<long double>();
  const MatrixXl F = X * B + k.N.cast<long double>();
  const MatrixXl AX = A.transpose() * X;
  const MatrixXl FRF = F * R.llt().solve(F.transpose());
  const MatrixXl res = AX + AX.transpose() - FRF + Q;
  return {double(res.norm()), double(2 * AX.norm() + FRF.norm() + Q.norm())};
}

// ‖AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q‖_F.
Residual dare_residual(const Case& k, const MatrixXd& Xd) {
  const MatrixXl A = k.A.cast<long double>(), B = k.B.cast<long double>();
  const MatrixXl Q = k.Q.cast<long double>(), R = k.R.cast<long double>();
  const MatrixXl X = Xd.cast<long double>();
  const MatrixXl F = A.transpose() * X * B + k.N.cast<long double>();
  const MatrixXl H = R + B.transpose() * X * B;
  const MatrixXl AXA = A.transpose() * X * A;
  const MatrixXl FHF = F * H.llt().solve(F.transpose());
  const MatrixXl res = AXA - X - FHF + Q;
  return {double(res.norm()), double(AXA.norm() + X.norm() + FHF.norm() + Q.norm())};
}

template <class Solve, class ResidualFn>
void check_collection(const std::string& file, Solve solve, ResidualFn residual) {
  const std::vector<Case> cases = read_cases(file);
  REQUIRE(cases.size() >= 8);
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const Case& k = cases[c];
    const auto res = solve(k);
    INFO(file << " example " << k.group << "." << k.number << " (n = " << k.A.rows() << ", m = "
              << k.B.cols() << "): " << ctrl::to_string(res.status()) << " " << res.message());
    REQUIRE(res.ok());
    // Every iterate is symmetrized, so P is exactly symmetric.
    CHECK(res.value() == res.value().transpose());
    const Residual ours = residual(k, res.value());
    const Residual theirs = residual(k, k.X);
    INFO("our residual " << ours.norm << ", scipy's " << theirs.norm << " (scipy reported "
                         << k.scipy_residual << "), rounding floor " << 4 * eps * theirs.terms);
    CHECK(ours.norm <= std::max(theirs.norm, 4 * eps * theirs.terms));
  }
}

}  // namespace

TEST_CASE("CAREX: residuals no larger than scipy's", "[are][benchmark]") {
  check_collection(
      "carex_cases.txt", [](const Case& k) { return ctrl::care(k.A, k.B, k.Q, k.R, k.N); },
      care_residual);
}

TEST_CASE("DAREX: residuals no larger than scipy's", "[are][benchmark]") {
  check_collection(
      "darex_cases.txt", [](const Case& k) { return ctrl::dare(k.A, k.B, k.Q, k.R, k.N); },
      dare_residual);
}
