// Accuracy on the CAREX and DAREX benchmark collections (Benner, Laub and Mehrmann 1995; Abels
// and Benner 1999): for every example that meets the preconditions, the residual of our P is no
// larger than the residual of scipy's solution, both evaluated here by the same code in long
// double (so the comparison is not blurred by the rounding of the evaluation itself), or below
// the rounding floor 4ε·(sum of the norms of the residual's terms). The cases and scipy's
// solutions come from tests/data/make_are_benchmarks.py; test_lqr_are_float.cpp runs them in float.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "support/are_collections.hpp"

namespace {

using ctrl_test::care_residual;
using ctrl_test::Case;
using ctrl_test::dare_residual;
using ctrl_test::read_cases;
using ctrl_test::Residual;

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
    CHECK((res.value().array() == res.value().transpose().array()).all());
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
