// LinearMpc on exercise 4: the closed loop against cvxopt's uncondensed MPC
// (tests/data/mpc_exercise.txt from make_mpc_reference.py), for Qf = Q, Qf = P and the terminal
// constraint x_N = 0 at horizons 2 … 10, at run-time horizons.

#include <catch2/catch.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>
#include <vector>

#include "support/test_data.hpp"
#include "test_mpc_systems.hpp"

using ctrl::Status;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using namespace ctrl_test;

namespace {

const double inf = std::numeric_limits<double>::infinity();

struct ExerciseCase {
  int n;
  double r_n;
  int qf_kind;
  bool feasible;
  double cost;
  std::vector<double> inputs;
};

std::vector<ExerciseCase> exercise_cases() {
  const Eigen::MatrixXd m = ctrl_test::read_matrix("mpc_exercise.txt");
  std::vector<ExerciseCase> out;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    ExerciseCase c{
        static_cast<int>(m(i, 1)), m(i, 2), static_cast<int>(m(i, 3)), m(i, 4) > 0.5, m(i, 5), {}};
    for (Eigen::Index k = 6; k < m.cols(); ++k)
      c.inputs.push_back(m(i, k));
    out.push_back(c);
  }
  return out;
}

// Runs the exercise closed loop on mpc, set up with p; returns false when some step fails.
bool run_exercise(DynamicMpc& mpc, const DynamicMpc::Problem& p, double& cost,
                  std::vector<double>& inputs) {
  if (!mpc.setup(p).ok()) return false;
  Vector2d x(-5.5, 3.0);
  cost = 0;
  inputs.clear();
  for (int t = 0; t < 20; ++t) {
    const ctrl::Outcome plan_step = mpc.solve(x);
    const auto& plan = mpc.plan();
    if (plan_step.status() != Status::Ok) return false;
    const double u = plan.u0()(0);
    cost += x.squaredNorm() + 10 * u * u;
    inputs.push_back(u);
    x = mpc.problem().A * x + mpc.problem().B * u;
  }
  return true;
}

// Checks the closed loop of problem p against the reference case c.
void check_exercise_case(const ExerciseCase& c, const DynamicMpc::Problem& p) {
  DynamicMpc mpc;
  double cost = 0;
  std::vector<double> inputs;
  const bool ok = run_exercise(mpc, p, cost, inputs);
  REQUIRE(ok == c.feasible);
  if (!ok) return;
  CHECK(cost == Approx(c.cost).epsilon(1e-7));
  for (std::size_t t = 0; t < inputs.size(); ++t)
    CHECK(inputs[t] == Approx(c.inputs[t]).margin(1e-6));
}

}  // namespace

TEST_CASE("exercise 4 closed loop matches cvxopt's uncondensed MPC") {
  Matrix2d A, Q = Matrix2d::Identity();
  A << 1, 1, 0, 1;
  const Matrix2d P = dare_by_iteration(A, Vector2d(0, 1), Q, 10.0);
  const std::vector<ExerciseCase> cases = exercise_cases();
  REQUIRE(cases.size() == 11);
  for (const ExerciseCase& c : cases) {
    // N = 3 with Qf = Q and Qf = P, and x_N = 0 with N = 2 … 10 (infeasible up to N = 4), on
    // one controller with a run-time horizon (test_mpc_linear_mpc checks fixed horizons against
    // it).
    INFO("N=" << c.n << " r_N=" << c.r_n << " qf=" << c.qf_kind);
    DynamicMpc::Problem p =
        to_dynamic(exercise<3>(c.qf_kind ? P : Matrix2d::Identity(), c.r_n < 0 ? inf : c.r_n));
    p.horizon = c.n;
    check_exercise_case(c, p);
  }
  CHECK(cases[1].cost < cases[0].cost);  // the DARE terminal cost gives the lower closed-loop cost
}
