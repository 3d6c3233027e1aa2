// ConstrainedIlqr in float on the unicycle around two obstacles of
// test_ilqr_constrained_ilqr_unicycle.cpp, against scipy's double optimum: the solve is `Ok`, its
// violation (recomputed here from the obstacles' geometry) within float's constraint tolerance
// √ε_float = 3.5e-4, and its cost within what that tolerance allows.
//
// What float reaches: perturbing the constraints by at most δ moves the optimal cost by about
// Σ λ δ (the multipliers are the cost's sensitivities), so |J_float − J*| ≤ Σ_t Σ_k λ_t,k · tol
// + 4 (N + 1) ε_float |J*| (rounding of the cost itself). Measured: 5 outer and 64 inner
// iterations, violation 6.8e-5, cost within 4.7e-6 of scipy's 1.1840909 (the bound is 3.5e-4).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/constrained_ilqr.hpp>
#include <iomanip>
#include <limits>

#include "support/allocation_counter.hpp"
#include "test_ilqr_unicycle_obstacles.hpp"

namespace {

constexpr int N = ctrl_test::unicycle_horizon;
using Solver = ctrl::ConstrainedIlqr<float, 4, 2, 2>;

}  // namespace

TEST_CASE("float constrained iLQR matches scipy's optimum of the unicycle around two obstacles") {
  const ctrl_test::UnicycleReference ref = ctrl_test::read_unicycle_reference();
  REQUIRE(ref.u.size() == N);
  const auto cost = ctrl_test::unicycle_cost<float>();
  const ctrl::Vector<float, 2> u_max = ctrl_test::unicycle_input_bound<float>();
  Solver solver(N);
  REQUIRE(solver.set_input_bounds(-u_max, u_max).ok());
  const Solver::Inputs guess(N, ctrl::Vector<float, 2>::Zero());
  ctrl::Result<ctrl::ConstrainedIlqrSummary<float>> r(ctrl::Status::InvalidInput, "");
  const long allocations = ctrl_test::count_allocations([&] {
    r = solver.solve(ctrl_test::EulerUnicycle{}, cost, ctrl_test::Obstacles{},
                     ctrl_test::unicycle_start<float>(), guess);
  });
  INFO(ctrl::to_string(r.status()) << " " << r.message() << ", " << r->outer_iterations
                                   << " outer and " << r->iterations << " inner iterations");
  REQUIRE(r.ok());
  CHECK(allocations == 0);
  const double tolerance = solver.options().constraint_tolerance;
  // The violation from the geometry, in double, of the float trajectory.
  double violation = 0, multipliers = 0;
  for (int t = 0; t < N; ++t) {
    const Eigen::Vector4d x = solver.x_bar(t).cast<double>();
    violation = std::max(violation, 0.8 - std::hypot(x(0) - 1.5, x(1) - 1.0));
    violation = std::max(violation, 0.8 - std::hypot(x(0) - 3.5, x(1) - 4.2));
    violation = std::max(violation, (solver.u_bar(t).cwiseAbs() - u_max).cast<double>().maxCoeff());
    multipliers += solver.multipliers().inequality[t].cast<double>().sum();
  }
  const double eps = std::numeric_limits<float>::epsilon();
  const double cost_bound = multipliers * tolerance + 4 * (N + 1) * eps * ref.cost;
  INFO(std::setprecision(9) << "violation " << violation << " (tolerance " << tolerance
                            << "), cost " << r->cost << " against scipy's " << ref.cost
                            << ", bound " << cost_bound);
  CHECK(violation <= tolerance);
  CHECK(std::abs(r->cost - ref.cost) <= cost_bound);
  CHECK(multipliers > 0);  // the obstacles bind
}
