// RiccatiMpc in float on exercise 4 (Qf = Q and Qf = P, N = 3, the input bound active over the
// first steps): the closed loop against cvxopt's double closed loop (tests/data/mpc_exercise.txt
// from make_mpc_reference.py), and allocation-free steps.
//
// What float reaches: the interior point stops when every complementarity product s·λ is at most
// complementarity_tolerance · scale · (1 + ‖x‖∞), ε^(3/4) = 6.5e-6 in float, which leaves an
// input near an active bound off by about the square root of that product, a few 1e-3 here at
// worst. Measured: the applied inputs within 1.1e-4 of cvxopt's (Qf = P; 3.8e-5 for Qf = Q) and
// the closed-loop cost within 6.3e-6 relative. The bounds, 1e-3 and 3e-5, leave about ten times
// the measured error and are far below what tells the two cases apart (their inputs differ by
// 1.8e-2, their costs by 1 %). LinearMpc in float reaches 2e-7 on exercise 4 (docs/embedded.md):
// an active-set solution is exact up to rounding, an interior point only up to its stopping rule.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/mpc/riccati_mpc.hpp>
#include <limits>
#include <vector>

#include "support/allocation_counter.hpp"
#include "support/test_data.hpp"
#include "test_mpc_exercise.hpp"

namespace {

using FloatRiccati = ctrl::RiccatiMpc<float, 2, 1, 3>;

}  // namespace

TEST_CASE("float RiccatiMpc follows cvxopt's exercise-4 closed loop") {
  const Eigen::MatrixXd cases = ctrl_test::read_matrix("mpc_exercise.txt");
  const Eigen::Matrix2d P =
      ctrl_test::dare_by_iteration((Eigen::Matrix2d() << 1, 1, 0, 1).finished(),
                                   Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(), 10);
  int compared = 0;
  for (Eigen::Index i = 0; i < cases.rows(); ++i) {
    // Horizon 3 without a terminal constraint (RiccatiMpc takes no terminal equality).
    if (cases(i, 1) != 3 || cases(i, 2) >= 0) continue;
    const bool dare_qf = cases(i, 3) > 0.5;
    INFO("Qf = " << (dare_qf ? "P" : "Q"));
    REQUIRE(cases(i, 4) > 0.5);  // feasible
    FloatRiccati mpc;
    REQUIRE(mpc.setup(ctrl_test::exercise_problem<FloatRiccati::Problem>(
                          dare_qf ? P : Eigen::Matrix2d::Identity(),
                          std::numeric_limits<double>::infinity()))
                .ok());
    Eigen::Vector2f x(-5.5f, 3.0f);
    double cost = 0, worst = 0;
    long allocations = 0;
    for (int t = 0; t < 20; ++t) {
      ctrl::Outcome step;
      allocations += ctrl_test::count_allocations([&] { step = mpc.solve(x); });
      INFO("step " << t << ": " << step.message());
      REQUIRE(step.ok());
      const float u = mpc.plan().u0()(0);
      worst = std::max(worst, std::abs(double(u) - cases(i, 6 + t)));
      cost += double(x.squaredNorm()) + 10.0 * u * u;
      x = mpc.problem().A * x + mpc.problem().B * Eigen::Matrix<float, 1, 1>(u);
    }
    INFO("worst |u_float − u_cvxopt| = " << worst << ", cost " << cost << " against "
                                         << cases(i, 5));
    CHECK(worst <= 1e-3);
    CHECK(std::abs(cost - cases(i, 5)) <= 3e-5 * cases(i, 5));
    CHECK(allocations == 0);
    ++compared;
  }
  CHECK(compared == 2);
}
