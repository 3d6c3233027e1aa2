// The CAREX and DAREX collections in float at run-time sizes: every case that float solves passes
// the float certificate evaluated independently (residual in long double, closed loop by
// eigenvalues), and every other case is reported by a failure status, never a poor answer.
//
// What float reaches: 8 of 12 CAREX and 7 of 8 DAREX cases solved, with residuals at most 1e-6 of
// their terms (the certificate allows ε^(1/3) = 4.9e-3) and within 2e-6 of scipy's double
// solution, except DAREX 2.1 (1.1e-3: its P is ill-conditioned, and rounding the data to float
// alone moves it that far). The others fail as NotConvex (CAREX 2.2, R = 1e-6 below float's
// definiteness tolerance), NotStabilizable (CAREX 2.7 and 2.8, nearly uncontrollable modes) or
// NumericalFailure (CAREX 4.1, DAREX 2.5: no stabilizing closed loop certified in float).
// test_lqr_lqr_float.cpp tests the fixed sizes.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/lqr/are.hpp"
#include "support/are_collections.hpp"
#include "support/lqr_reference.hpp"

namespace {

using ctrl_test::care_residual;
using ctrl_test::Case;
using ctrl_test::dare_residual;
using ctrl_test::read_cases;
using ctrl_test::Residual;
using Eigen::MatrixXd;

// The same case with its data rounded to float and widened back: the problem a float solve
// actually sees, so that its residual measures the solver and not the rounding of the data.
Case rounded_to_float(const Case& k) {
  Case f = k;
  f.A = k.A.cast<float>().cast<double>();
  f.B = k.B.cast<float>().cast<double>();
  f.Q = k.Q.cast<float>().cast<double>();
  f.R = k.R.cast<float>().cast<double>();
  f.N = k.N.cast<float>().cast<double>();
  return f;
}

// The largest real part (continuous) or modulus (discrete) of the eigenvalues of A − BK, by
// ctrl's Hessenberg QR in double; the solver's own certificate uses norms of powers instead.
double closed_loop_abscissa(bool discrete, const MatrixXd& A, const MatrixXd& B,
                            const MatrixXd& K) {
  const auto values = ctrl::eigenvalues(MatrixXd(A - B * K));
  REQUIRE(values.ok());
  double worst = -std::numeric_limits<double>::infinity();
  for (const auto& v : values.value())
    worst = std::max(worst, discrete ? std::abs(v) : v.real());
  return worst;
}

// What a float solve of a collection reaches: every `Ok` result passes the float certificate
// here, evaluated independently (residual in long double within residual_tolerance of the
// sum of its terms, as AreOptions<float> documents; a stabilizing gain by eigenvalues), and
// every other result is a failure status with a message, never a poor answer reported as
// solved. At least min_solved cases must be solved (the counts of docs/lqr.md, "Float on CAREX
// and DAREX"); run with -s to see every case's residual and distance to scipy's solution.
template <class Solve, class ResidualFn>
void check_collection_in_float(const std::string& file, bool discrete, Solve solve,
                               ResidualFn residual, std::size_t min_solved) {
  const std::vector<Case> cases = read_cases(file);
  REQUIRE(cases.size() >= 8);
  const float tolerance = ctrl::AreOptions<float>{}.residual_tolerance;
  std::size_t solved = 0;
  for (const Case& k : cases) {
    const Case f = rounded_to_float(k);
    const auto res = solve(f);
    INFO(file << " example " << k.group << "." << k.number << " (n = " << k.A.rows()
              << "): " << ctrl::to_string(res.status()) << " " << res.message());
    if (!res.ok()) {
      CHECK(res.status() != ctrl::Status::InvalidInput);
      CHECK(res.message()[0] != 0);
      continue;
    }
    ++solved;
    const MatrixXd P = res.value().template cast<double>();
    REQUIRE(P.allFinite());
    const Residual r = residual(f, P);
    INFO("float residual " << r.norm / r.terms << " of its terms, distance to scipy's solution "
                           << (P - k.X).cwiseAbs().maxCoeff() / k.X.cwiseAbs().maxCoeff());
    CHECK(r.norm <= double(tolerance) * r.terms);
    const MatrixXd H = discrete ? MatrixXd(f.R + f.B.transpose() * P * f.B) : f.R;
    const MatrixXd F = discrete ? MatrixXd(f.B.transpose() * P * f.A + f.N.transpose())
                                : MatrixXd(f.B.transpose() * P + f.N.transpose());
    const MatrixXd K = ctrl_test::solve_dense(H, F);
    CHECK(closed_loop_abscissa(discrete, f.A, f.B, K) < (discrete ? 1.0 : 0.0));
  }
  CHECK(solved >= min_solved);
}

}  // namespace

TEST_CASE("CAREX in float: every solved case passes its certificate", "[are][float]") {
  check_collection_in_float(
      "carex_cases.txt", false,
      [](const Case& k) {
        return ctrl::care(k.A.cast<float>(), k.B.cast<float>(), k.Q.cast<float>(),
                          k.R.cast<float>(), k.N.cast<float>());
      },
      care_residual, 8);
}

TEST_CASE("DAREX in float: every solved case passes its certificate", "[are][float]") {
  check_collection_in_float(
      "darex_cases.txt", true,
      [](const Case& k) {
        return ctrl::dare(k.A.cast<float>(), k.B.cast<float>(), k.Q.cast<float>(),
                          k.R.cast<float>(), k.N.cast<float>());
      },
      dare_residual, 7);
}
