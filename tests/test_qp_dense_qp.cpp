// Dense QP solver with run-time sizes: random problems against cvxopt (tests/data/qp_random.txt
// from make_qp_reference.py), KKT residuals, infeasibility certificates, degenerate constraints,
// warm starts and every failure status.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/qp/dense_qp.hpp>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "support/qp_kkt.hpp"
#include "test_qp_data.hpp"

using ctrl::DenseQpSolver;
using ctrl::QpStart;
using ctrl::Status;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Solver = DenseQpSolver<double, ctrl::Dynamic, ctrl::Dynamic>;
using ctrl_test::load_problems;
using ctrl_test::Problem;

namespace {

const double inf = std::numeric_limits<double>::infinity();

ctrl_test::KktResiduals kkt(const Problem& p, const Solver& s) {
  return ctrl_test::kkt_residuals(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu, s.z(), s.y(), s.w());
}

// Objective value, for comparing with the reference where the minimizer is unique anyway.
double objective(const Problem& p, const VectorXd& z) {
  return 0.5 * z.dot(p.H * z) + p.g.dot(z);
}

}  // namespace

TEST_CASE("random QPs match cvxopt and satisfy KKT to 1e-9") {
  const std::vector<Problem> problems = load_problems();
  REQUIRE(problems.size() == 40);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    INFO("problem " << k << " n=" << p.H.rows() << " m=" << p.C.rows());
    Solver solver;
    REQUIRE(solver.setup(p.H, p.C).ok());
    const ctrl::Outcome out = solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold);
    REQUIRE(out.ok());
    CHECK((solver.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
    CHECK(kkt(p, solver).worst() <= 1e-9);
    CHECK(solver.objective() == Approx(objective(p, p.z_ref)).epsilon(1e-9).margin(1e-9));
    // A variable whose bound is active equals that bound exactly, not to rounding.
    for (Eigen::Index j = 0; j < p.zl.size(); ++j) {
      if (solver.w()(j) < 0) CHECK(solver.z()(j) == p.zl(j));
      if (solver.w()(j) > 0) CHECK(solver.z()(j) == p.zu(j));
    }
    // A warm re-solve of the same problem starts at the answer: no working-set change.
    REQUIRE(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Warm).ok());
    CHECK(solver.iterations() == 0);
    CHECK((solver.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
  }
}

TEST_CASE("the free function solve_qp returns the same minimizer") {
  const Problem p = load_problems().at(3);
  const auto r =
      ctrl::solve_qp<double, ctrl::Dynamic, ctrl::Dynamic>(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu);
  REQUIRE(r.ok());
  CHECK((r.value() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
}

TEST_CASE("a solve does not overwrite the caller's data") {
  const Problem p = load_problems().at(5);
  const Problem copy = p;
  Solver solver;
  REQUIRE(solver.setup(p.H, p.C).ok());
  REQUIRE(solver.solve(p.g, p.l, p.u, p.zl, p.zu).ok());
  CHECK(p.H == copy.H);
  CHECK(p.C == copy.C);
  CHECK(p.g == copy.g);
  CHECK(p.l == copy.l);
  CHECK(p.u == copy.u);
  CHECK(p.zl == copy.zl);
  CHECK(p.zu == copy.zu);
}

TEST_CASE("warm starts from a perturbed problem's working set reach the cold answer") {
  const std::vector<Problem> problems = load_problems();
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    INFO("problem " << k);
    Solver warm, cold;
    REQUIRE(warm.setup(p.H, p.C).ok());
    REQUIRE(cold.setup(p.H, p.C).ok());
    REQUIRE(warm.solve(p.g, p.l, p.u, p.zl, p.zu).ok());
    const VectorXd g2 = p.g + 2.0 * VectorXd::Ones(p.g.size());  // another linear term
    REQUIRE(warm.solve(g2, p.l, p.u, p.zl, p.zu, QpStart::Warm).ok());
    REQUIRE(cold.solve(g2, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
    CHECK((warm.z() - cold.z()).lpNorm<Eigen::Infinity>() <= 1e-9 * (1 + cold.z().norm()));
    Problem q = p;
    q.g = g2;
    CHECK(kkt(q, warm).worst() <= 1e-9);
  }
}

TEST_CASE("a given working set, even a wrong one, is only a starting guess") {
  const Problem p = load_problems().at(7);
  Solver solver;
  REQUIRE(solver.setup(p.H, p.C).ok());
  Solver::WorkingSet all_upper = Solver::WorkingSet::Ones(p.C.rows() + p.H.rows());
  REQUIRE(solver.set_working_set(all_upper).ok());
  REQUIRE(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Warm).ok());
  CHECK((solver.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
  CHECK(kkt(p, solver).worst() <= 1e-9);
  CHECK(solver.set_working_set(Solver::WorkingSet::Zero(3)).status() == Status::InvalidInput);
}

TEST_CASE("a cold start from a given unconstrained minimizer gives the cold answer") {
  const std::vector<Problem> problems = load_problems();
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    INFO("problem " << k);
    const Eigen::Index n = p.H.rows(), m = p.C.rows();
    Solver plain, given;
    REQUIRE(plain.setup(p.H, p.C).ok());
    REQUIRE(given.setup(p.H, p.C).ok());
    VectorXd z0(n), cz0(m);
    REQUIRE(given.unconstrained_minimizer({p.g.data(), n, 1}, {z0.data(), n, 1}, {cz0.data(), m, 1})
                .ok());
    // The stationarity of the unconstrained problem and the rows' values, by plain products.
    CHECK((p.H * z0 + p.g).lpNorm<Eigen::Infinity>() <= 1e-10 * (1 + p.g.norm()));
    CHECK((p.C * z0 - cz0).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + cz0.norm()));
    REQUIRE(plain.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
    REQUIRE(given.solve_cold(p.g, p.l, p.u, p.zl, p.zu, z0, cz0).ok());
    CHECK((given.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
    CHECK(kkt(p, given).worst() <= 1e-9);
    CHECK((given.z() - plain.z()).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + plain.z().norm()));
    CHECK(given.iterations() == plain.iterations());
    CHECK(given.working_set() == plain.working_set());
    CHECK(given.objective() == Approx(plain.objective()).epsilon(1e-12).margin(1e-12));
    // A wrong minimizer, or a non-finite one, only changes where the iteration starts.
    const VectorXd zero_n = VectorXd::Zero(n), zero_m = VectorXd::Zero(m);
    REQUIRE(given.solve_cold(p.g, p.l, p.u, p.zl, p.zu, zero_n, zero_m).ok());
    CHECK((given.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
    CHECK(kkt(p, given).worst() <= 1e-9);
    VectorXd nan_z0 = z0;
    nan_z0(0) = std::numeric_limits<double>::quiet_NaN();
    REQUIRE(given.solve_cold(p.g, p.l, p.u, p.zl, p.zu, nan_z0, cz0).ok());
    CHECK((given.z() - plain.z()).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + plain.z().norm()));
  }
}

TEST_CASE("row values updated through C H^-1 [C^T I] give the computed answers") {
  const std::vector<Problem> problems = load_problems();
  REQUIRE(problems.size() == 40);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    INFO("problem " << k);
    Solver plain, updating;
    updating.set_row_value_updates(true);  // before setup: setup forms G
    REQUIRE(plain.setup(p.H, p.C).ok());
    REQUIRE(updating.setup(p.H, p.C).ok());
    for (const QpStart start : {QpStart::Cold, QpStart::Warm}) {
      // The warm start begins from the working set of a perturbed problem's solution.
      const VectorXd g = start == QpStart::Cold ? p.g : VectorXd(p.g + VectorXd::Ones(p.g.size()));
      if (start == QpStart::Warm) {
        REQUIRE(plain.solve(g, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
        REQUIRE(updating.solve(g, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
      }
      REQUIRE(plain.solve(p.g, p.l, p.u, p.zl, p.zu, start).ok());
      REQUIRE(updating.solve(p.g, p.l, p.u, p.zl, p.zu, start).ok());
      CHECK((updating.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
      CHECK(kkt(p, updating).worst() <= 1e-9);
      CHECK((updating.z() - plain.z()).lpNorm<Eigen::Infinity>() <= 1e-10 * (1 + plain.z().norm()));
      CHECK(updating.working_set() == plain.working_set());
      CHECK(updating.iterations() == plain.iterations());
      CHECK(updating.row_evaluations() <= plain.row_evaluations());
    }
  }
}

TEST_CASE("with few constraints active, only recomputed points need all row values") {
  // 40 variables, H(i, j) = 0.3^|i − j| (positive definite), 20 rows; the upper bounds sit just
  // above the unconstrained minimizer's row values, and four of them below it.
  const Eigen::Index n = 40, m = 20;
  MatrixXd H(n, n), C(m, n);
  VectorXd g(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    g(i) = std::cos(3.0 * i);
    for (Eigen::Index j = 0; j < n; ++j)
      H(i, j) = std::pow(0.3, std::abs(double(i - j)));
  }
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      C(i, j) = std::sin(0.7 * double((i + 1) * (j + 1)));
  Solver plain, updating;
  REQUIRE(plain.setup(H, C).ok());
  REQUIRE(updating.setup(H, C).ok());
  updating.set_row_value_updates(true);  // after setup: G is formed now
  CHECK(updating.row_value_updates());
  CHECK_FALSE(plain.row_value_updates());
  VectorXd z0(n), cz0(m);
  REQUIRE(
      plain.unconstrained_minimizer({g.data(), n, 1}, {z0.data(), n, 1}, {cz0.data(), m, 1}).ok());
  VectorXd u(m);
  for (Eigen::Index i = 0; i < m; ++i)
    u(i) = cz0(i) + (i % 5 == 0 ? -0.5 : 0.01);
  const VectorXd l = VectorXd::Constant(m, -inf);
  const VectorXd zl = VectorXd::Constant(n, -inf), zu = VectorXd::Constant(n, inf);
  REQUIRE(plain.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  REQUIRE(updating.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, updating.z(), updating.y(), updating.w())
            .worst() <= 1e-9);
  CHECK((updating.z() - plain.z()).lpNorm<Eigen::Infinity>() <= 1e-10 * (1 + plain.z().norm()));
  CHECK(updating.iterations() == plain.iterations());
  INFO("iterations " << plain.iterations() << ", active " << plain.active_count()
                     << ", row evaluations " << plain.row_evaluations() << " computing, "
                     << updating.row_evaluations() << " updating");
  CHECK(plain.iterations() >= 3);
  CHECK(2 * (plain.active_count() + 1) <= n);
  CHECK(plain.row_evaluations() >= plain.iterations());
  // C z is computed in full at the unconstrained minimizer (where the four rows join), after
  // the start's point and after the final point; the searches between take updated values. A
  // row proposed by a wrong update would be refused by its own value, at one more evaluation
  // each.
  CHECK(updating.row_evaluations() == 3);
  // Turned off, the solver computes every search's values again.
  updating.set_row_value_updates(false);
  REQUIRE(updating.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(updating.row_evaluations() == plain.row_evaluations());
  CHECK((updating.z() - plain.z()).lpNorm<Eigen::Infinity>() == 0);
}

TEST_CASE("row-value updates without rows leave the solve as it is (fuzz finding)") {
  // No rows and a bound that enters: G is empty, and a step must not read it.
  const Eigen::Matrix2d H = (Eigen::Matrix2d() << 2, 0.5, 0.5, 1).finished();
  const VectorXd g = Eigen::Vector2d(1, -1), none(0);
  const MatrixXd C(0, 2);
  const VectorXd zl = Eigen::Vector2d(0, -inf), zu = VectorXd::Constant(2, inf);
  Solver solver;
  solver.set_row_value_updates(true);
  REQUIRE(solver.setup(MatrixXd(H), C).ok());
  REQUIRE(solver.solve(g, none, none, zl, zu, QpStart::Cold).ok());
  // The bound z_0 ≥ 0 is active; then 0.5·0 + z_1 = 1 gives z_1 = 1.
  CHECK(solver.z()(0) == 0);
  CHECK(solver.z()(1) == Approx(1).epsilon(1e-14));
  Solver plain;
  REQUIRE(plain.setup(MatrixXd(H), C).ok());
  REQUIRE(plain.solve(g, none, none, zl, zu, QpStart::Cold).ok());
  CHECK(solver.z() == plain.z());
  CHECK(solver.iterations() == plain.iterations());
}

TEST_CASE("a given minimizer of a problem with equalities is not the start") {
  // min ½‖z‖² s.t. z0 + z1 = 1, |z0 − z1| <= 0.2: z = (½, ½). The equality is active from the
  // start, so the point given (z = 0) is not used: the same solve as a plain cold one.
  const MatrixXd H = MatrixXd::Identity(2, 2);
  MatrixXd C(2, 2);
  C << 1, 1, 1, -1;
  const VectorXd g = VectorXd::Zero(2), zl = VectorXd::Constant(2, -inf),
                 zu = VectorXd::Constant(2, inf);
  VectorXd l(2), u(2);
  l << 1, -0.2;
  u << 1, 0.2;
  Solver solver, plain;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(plain.setup(H, C).ok());
  const VectorXd z0 = VectorXd::Zero(2), cz0 = VectorXd::Zero(2);
  REQUIRE(solver.solve_cold(g, l, u, zl, zu, z0, cz0).ok());
  REQUIRE(plain.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(solver.z() == plain.z());
  CHECK(solver.iterations() == plain.iterations());
  CHECK(solver.z()(0) == Approx(0.5).margin(1e-14));
  CHECK(solver.z()(1) == Approx(0.5).margin(1e-14));
  CHECK(
      ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, solver.z(), solver.y(), solver.w()).worst() <=
      1e-12);
}

TEST_CASE("a closed-form box-constrained QP") {
  // min ½‖z − c‖² over the box [0, 1]²: z is the projection of c and, from z − c + w = 0,
  // w = c − z.
  MatrixXd H = MatrixXd::Identity(2, 2), C(0, 2);
  VectorXd g(2), l(0), u(0), zl = VectorXd::Zero(2), zu = VectorXd::Ones(2);
  g << -2.0, 0.25;  // c = (2, −0.25) projects to (1, 0)
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu).ok());
  CHECK(solver.z()(0) == Approx(1.0).margin(1e-14));
  CHECK(solver.z()(1) == Approx(0.0).margin(1e-14));
  CHECK(solver.w()(0) == Approx(1.0).margin(1e-14));    // at the upper bound: positive
  CHECK(solver.w()(1) == Approx(-0.25).margin(1e-14));  // at the lower bound: negative
  CHECK(solver.objective() == Approx(0.5 - 2.0).margin(1e-14));
  CHECK(solver.working_set()(0) == 1);
  CHECK(solver.working_set()(1) == -1);
}

TEST_CASE("a cold start's initial rows that the solution leaves inactive are dropped") {
  // min ½‖z − (2, 2)‖² s.t. z₁ ≤ 1.5 and z₁ + z₂ ≤ 2: the unconstrained minimizer (2, 2)
  // violates both rows, so a cold start takes both at once. On both, z = (1.5, 0.5) and
  // z − (2, 2) + y₁e₁ + y₂(1, 1) = 0 give y₂ = 1.5, y₁ = −1 < 0: row 1 must leave. The
  // optimum is the projection onto z₁ + z₂ ≤ 2 alone, z = (1, 1) with y = (0, 1).
  MatrixXd H = MatrixXd::Identity(2, 2), C(2, 2);
  C << 1, 0, 1, 1;
  VectorXd g(2), l = VectorXd::Constant(2, -inf), u(2);
  VectorXd zl = VectorXd::Constant(2, -inf), zu = VectorXd::Constant(2, inf);
  g << -2, -2;
  u << 1.5, 2;
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(solver.z()(0) == Approx(1.0).margin(1e-14));
  CHECK(solver.z()(1) == Approx(1.0).margin(1e-14));
  CHECK(solver.y()(0) == 0.0);
  CHECK(solver.y()(1) == Approx(1.0).margin(1e-14));
  CHECK(solver.working_set()(0) == 0);
  CHECK(solver.working_set()(1) == 1);
  CHECK(solver.iterations() == 1);  // the drop of row 1; row 2 needed no search
}

TEST_CASE("equal bounds act as equalities, also when dependent") {
  // min ½‖z‖² s.t. z0 + z1 = 1 (twice, the second as 2z0 + 2z1 = 2): z = (½, ½).
  MatrixXd H = MatrixXd::Identity(2, 2), C(3, 2);
  C << 1, 1, 2, 2, 1, -1;
  VectorXd g = VectorXd::Zero(2), l(3), u(3), zl = VectorXd::Constant(2, -inf),
           zu = VectorXd::Constant(2, inf);
  l << 1, 2, -inf;
  u << 1, 2, inf;
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu).ok());
  CHECK(solver.z()(0) == Approx(0.5).margin(1e-14));
  CHECK(solver.z()(1) == Approx(0.5).margin(1e-14));
  CHECK(
      ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, solver.z(), solver.y(), solver.w()).worst() <=
      1e-12);
  // Inconsistent copies of the same equality: infeasible, with a certificate.
  l(1) = u(1) = 2.5;
  REQUIRE(solver.solve(g, l, u, zl, zu).status() == Status::Infeasible);
  const auto [residual, sigma] =
      ctrl_test::farkas(C, l, u, zl, zu, solver.certificate_y(), solver.certificate_w());
  CHECK(residual <= 1e-12);
  CHECK(sigma < -1e-3);
}

TEST_CASE("infeasible problems are detected with a Farkas certificate") {
  const std::vector<Problem> problems = load_problems();
  int checked = 0;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    Problem p = problems[k];
    if (p.C.rows() < 2) continue;
    INFO("problem " << k);
    // Row 0 twice with disjoint intervals (the second row a positive multiple of the first).
    MatrixXd C2(p.C.rows() + 1, p.C.cols());
    C2 << p.C, 3.0 * p.C.row(0);
    VectorXd l2(C2.rows()), u2(C2.rows());
    const double top = (p.C.row(0) * p.z_ref)(0);
    l2 << p.l, 3.0 * (top + 5.0);
    u2 << p.u, 3.0 * (top + 6.0);
    l2(0) = -inf;
    u2(0) = top;
    Solver solver;
    REQUIRE(solver.setup(p.H, C2).ok());
    // A feasible solve first, then the infeasible one warm: not reported as optimal.
    REQUIRE(solver.solve(p.g, l2.head(p.C.rows()).eval(), u2.head(p.C.rows()).eval(), p.zl, p.zu)
                .status() == Status::InvalidInput);  // sizes differ from setup
    const ctrl::Outcome out = solver.solve(p.g, l2, u2, p.zl, p.zu, QpStart::Warm);
    REQUIRE(out.status() == Status::Infeasible);
    const auto [residual, sigma] =
        ctrl_test::farkas(C2, l2, u2, p.zl, p.zu, solver.certificate_y(), solver.certificate_w());
    CHECK(residual <= 1e-9);
    CHECK(sigma < 0);
    // Loosening the second interval makes the problem feasible again: the warm start recovers.
    l2(l2.size() - 1) = -inf;
    u2(u2.size() - 1) = inf;
    l2(0) = p.l(0);
    u2(0) = p.u(0);
    const ctrl::Outcome again = solver.solve(p.g, l2, u2, p.zl, p.zu, QpStart::Warm);
    REQUIRE(again.ok());
    CHECK((solver.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
    ++checked;
  }
  CHECK(checked > 20);
}

TEST_CASE("infeasible simple bounds against a row give a certificate") {
  // z0 + z1 ≥ 3 with 0 ≤ z ≤ 1: infeasible; a QP solver must not call it unbounded or optimal.
  MatrixXd H = MatrixXd::Identity(2, 2), C(1, 2);
  C << 1, 1;
  VectorXd g = VectorXd::Zero(2), l(1), u(1), zl = VectorXd::Zero(2), zu = VectorXd::Ones(2);
  l << 3;
  u << inf;
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu).status() == Status::Infeasible);
  const auto [residual, sigma] =
      ctrl_test::farkas(C, l, u, zl, zu, solver.certificate_y(), solver.certificate_w());
  CHECK(residual <= 1e-12);
  CHECK(sigma == Approx(-1.0).margin(1e-12));  // y = −1, w = (1, 1): σ = −3 + 2
  // A zero row whose interval misses 0 is infeasible too.
  MatrixXd Z = MatrixXd::Zero(1, 2);
  REQUIRE(solver.setup(H, Z).ok());
  l << 1;
  CHECK(solver.solve(g, l, u, VectorXd::Constant(2, -inf), VectorXd::Constant(2, inf)).status() ==
        Status::Infeasible);
}

TEST_CASE("degenerate vertices: many constraints active at one point") {
  // min ½‖z − (2, 2, 2)‖² with z_i ≤ 1, Σ z ≤ 3, z0 + z1 ≤ 2, z1 + z2 ≤ 2: all active at
  // (1, 1, 1), the projection; multipliers are not unique, the point is.
  MatrixXd H = MatrixXd::Identity(3, 3), C(6, 3);
  C << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 1, 1, 0, 0, 1, 1;
  VectorXd g = VectorXd::Constant(3, -2.0), l = VectorXd::Constant(6, -inf), u(6);
  u << 1, 1, 1, 3, 2, 2;
  VectorXd zl = VectorXd::Constant(3, -inf), zu = VectorXd::Ones(3);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu).ok());
  CHECK((solver.z() - VectorXd::Ones(3)).norm() <= 1e-13);
  CHECK(
      ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, solver.z(), solver.y(), solver.w()).worst() <=
      1e-12);
}

TEST_CASE("failure statuses") {
  MatrixXd H = MatrixXd::Identity(2, 2), C = MatrixXd::Ones(1, 2);
  VectorXd g = VectorXd::Zero(2), l = VectorXd::Zero(1), u = VectorXd::Ones(1),
           zl = VectorXd::Constant(2, -1), zu = VectorXd::Constant(2, 1);
  Solver solver;
  CHECK(solver.solve(g, l, u, zl, zu).status() == Status::InvalidInput);  // no setup
  MatrixXd indefinite(2, 2);
  indefinite << 1, 2, 2, 1;
  CHECK(solver.setup(indefinite, C).status() == Status::NotConvex);
  CHECK(solver.setup(MatrixXd::Zero(2, 2), C).status() == Status::NotConvex);
  MatrixXd nearly_singular(2, 2);
  nearly_singular << 1, 1, 1, 1 + 1e-14;
  CHECK(solver.setup(nearly_singular, C).status() == Status::NotConvex);
  MatrixXd asym = H;
  asym(0, 1) = 0.5;
  CHECK(solver.setup(asym, C).status() == Status::InvalidInput);
  MatrixXd bad = H;
  bad(1, 1) = std::nan("");
  CHECK(solver.setup(bad, C).status() == Status::InvalidInput);
  CHECK(solver.setup(H, MatrixXd::Ones(1, 3)).status() == Status::InvalidInput);
  CHECK(solver.solve(g, l, u, zl, zu).status() == Status::InvalidInput);  // failed setup
  REQUIRE(solver.setup(H, C).ok());
  VectorXd g_nan = g;
  g_nan(0) = inf;
  CHECK(solver.solve(g_nan, l, u, zl, zu).status() == Status::InvalidInput);
  CHECK(solver.solve(g, u, l, zl, zu).status() == Status::InvalidInput);  // l > u
  CHECK(solver.solve(g, l, u, zu, zl).status() == Status::InvalidInput);  // zl > zu
  VectorXd l_plus_inf = VectorXd::Constant(1, inf), u_inf = VectorXd::Constant(1, inf);
  CHECK(solver.solve(g, l_plus_inf, u_inf, zl, zu).status() == Status::InvalidInput);
  VectorXd l_nan = VectorXd::Constant(1, std::nan(""));
  CHECK(solver.solve(g, l_nan, u, zl, zu).status() == Status::InvalidInput);
  CHECK(solver.solve(g, l, u, zl, zu).ok());
}

TEST_CASE("fuzz findings: tiny rows, overflowing multipliers, denormal Hessians") {
  const double big = std::numeric_limits<double>::max();
  const VectorXd free_lo = VectorXd::Constant(1, -inf), free_hi = VectorXd::Constant(1, inf);
  Solver solver;
  // A row of norm 6.25e-17 with u = 0: z = -0.375 leaves it by 0.375 along its unit normal, so
  // it must be enforced; the optimum on z >= 0 is z = 0 with y = 0.375 / 6.25e-17.
  MatrixXd tiny(1, 1);
  tiny << -6.25e-17;
  REQUIRE(solver.setup(MatrixXd::Identity(1, 1), tiny).ok());
  const VectorXd g = VectorXd::Constant(1, 0.375);
  REQUIRE(solver.solve(g, free_lo, VectorXd::Zero(1), free_lo, free_hi).ok());
  CHECK(std::abs(solver.z()(0)) <= 1e-12);
  CHECK(solver.y()(0) == Approx(0.375 / 6.25e-17).epsilon(1e-12));

  // g = DBL_MAX: the optimum z = -1.25 needs the multiplier -4 (0.375 z + g), which overflows.
  MatrixXd quarter(1, 1);
  quarter << 0.25;
  REQUIRE(solver.setup(MatrixXd::Constant(1, 1, 0.375), quarter).ok());
  const auto huge = solver.solve(VectorXd::Constant(1, big), VectorXd::Constant(1, -0.3125),
                                 VectorXd::Zero(1), free_lo, free_hi);
  CHECK(huge.status() == Status::NumericalFailure);
  // The same with zl = -0.3125: feasible (z in [-0.3125, 0]), but the overflowing dual steps
  // claimed infeasibility; the certificate fails its check, so the claim is not made.
  const auto claimed =
      solver.solve(VectorXd::Constant(1, big), VectorXd::Constant(1, -0.3125), VectorXd::Zero(1),
                   VectorXd::Constant(1, -0.3125), VectorXd::Constant(1, big));
  CHECK(claimed.status() != Status::Infeasible);
  CHECK_FALSE(claimed.ok());

  // Rows of huge norm: z1 + z2 <= 0 scaled by 1e150 against the pull of g = (-1, -1) gives
  // z = 0 and y = 1e-150. Scaled by 1e200 the squared norms overflow (the row norm itself,
  // by stableNorm, does not, so the row is still seen as violated): the solve must then fail,
  // not report the unconstrained point.
  const VectorXd free2_lo = VectorXd::Constant(2, -inf), free2_hi = VectorXd::Constant(2, inf);
  MatrixXd wide(1, 2);
  wide << 1e150, 1e150;
  REQUIRE(solver.setup(MatrixXd::Identity(2, 2), wide).ok());
  REQUIRE(
      solver.solve(VectorXd::Constant(2, -1), free_lo, VectorXd::Zero(1), free2_lo, free2_hi).ok());
  CHECK(solver.z().cwiseAbs().maxCoeff() <= 1e-12);
  CHECK(solver.y()(0) == Approx(1e-150).epsilon(1e-12));
  wide << 1e200, 1e200;
  REQUIRE(solver.setup(MatrixXd::Identity(2, 2), wide).ok());
  const auto overflowing =
      solver.solve(VectorXd::Constant(2, -1), free_lo, VectorXd::Zero(1), free2_lo, free2_hi);
  CHECK_FALSE(overflowing.ok());

  // A denormal Hessian cannot be factored reliably: refused at setup (1e-300 is still fine).
  const MatrixXd none(0, 1);
  CHECK(solver.setup(MatrixXd::Constant(1, 1, 4.94e-324), none).status() == Status::NotConvex);
  REQUIRE(solver.setup(MatrixXd::Constant(1, 1, 1e-300), none).ok());
  const VectorXd fixed = VectorXd::Constant(1, 7.25);
  REQUIRE(solver.solve(VectorXd::Zero(1), VectorXd(0), VectorXd(0), fixed, fixed).ok());
  CHECK(solver.z()(0) == 7.25);
}

TEST_CASE("a row is met relative to the size of its terms when z is tiny (fuzz finding)") {
  // min ½z² − 1e-67 z s.t. 1e66 z ≤ 0: the unconstrained z = 1e-67 misses the row by 0.1 in
  // its own units but by 1e-67 along its unit normal, below any absolute tolerance. Relative
  // to its terms (1e-67 along the normal) it is missed outright, so the row is enforced: z = 0
  // and, from z + g + 1e66 y = 0, y = 1e-133.
  MatrixXd H = MatrixXd::Identity(1, 1), C = MatrixXd::Constant(1, 1, 1e66);
  VectorXd g = VectorXd::Constant(1, -1e-67), l = VectorXd::Constant(1, -inf);
  VectorXd u = VectorXd::Zero(1), zl = VectorXd::Constant(1, -inf);
  VectorXd zu = VectorXd::Constant(1, inf);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(std::abs(solver.z()(0)) <= 1e-80);
  CHECK(solver.y()(0) == Approx(1e-133).epsilon(1e-12));
  // The same with the bound on z itself: z ≤ 0 against g = −1e-67.
  MatrixXd none(0, 1);
  VectorXd empty(0), upper = VectorXd::Zero(1);
  REQUIRE(solver.setup(H, none).ok());
  REQUIRE(solver.solve(g, empty, empty, zl, upper, QpStart::Cold).ok());
  CHECK(solver.z()(0) == 0.0);
  CHECK(solver.w()(0) == Approx(1e-67).epsilon(1e-12));
}

TEST_CASE("a row of norm 6e78 leaves the working set when its multiplier turns (fuzz finding)") {
  // The row's multiplier and its entry in the dual direction are of order 1e-78, below the
  // absolute ratio-test threshold: the row never blocked a step, its multiplier went negative
  // and was clamped to 0, and Ok came with Hz + g + Cᵀy + w = 1.16 in the row's variable. The
  // ratio test measures entries per unit normal; at the optimum the row is inactive.
  MatrixXd H(3, 3);
  H << 33.009999999999998, 0.25, -11.9375, 0.25, 0.01390625, 0, -11.9375, 0, 19.513906250000002;
  MatrixXd C(1, 3);
  C << 0, 0, 6.0866609252811252e+78;
  const VectorXd g = VectorXd::Ones(3), l = VectorXd::Constant(1, -7.8804012686356134e+115);
  const VectorXd u = VectorXd::Constant(1, -1), zu = VectorXd::Constant(3, inf);
  VectorXd zl(3);
  zl << -1, -2.25, -inf;
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  const auto kkt =
      ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, solver.z(), solver.y(), solver.w());
  CHECK(kkt.stationarity <= 1e-12);
  CHECK(kkt.primal <= 1e-12);
  CHECK(kkt.complementarity <= 1e-12);
  CHECK(kkt.dual_sign <= 1e-12);
  CHECK(solver.y()(0) == 0.0);  // the row is inactive: Cz = -4.6e77 is inside [-7.9e115, -1]
}

TEST_CASE("a multiplier is judged per unit normal when it turns negative (fuzz finding)") {
  // Row 4 forces z₂ + z₃ ≲ −1.7e122 through coefficients of −1.7e-122, with a multiplier of
  // 1.6e245. Row 1 entered the working set on the way and its multiplier turned to −4.5e121:
  // next to 1.6e245 it looked like rounding and was clamped to 0, and Ok came with a
  // stationarity residual of 1.8e122 against terms of 2.7e123. Per unit normal the two are
  // forces of 4.7e123 and −1.8e122, so row 1 leaves. The optimum: only row 4 active, from its KKT
  // system solved in exact rational arithmetic (multiplier 1.559994981004408e+245, every other
  // row's slack positive).
  const double a = -1.7132422564468183e-122;
  MatrixXd H(3, 3), C(4, 3);
  H << 31.654531250000002, 33, 12.2578125, 33, 47.513906249999998, 11.50390625, 12.2578125,
      11.50390625, 16.295156250000002;
  C << -4, a, a, -1.75, a, a, -1.7132422564468173e-122, a, a, a, a, a;
  VectorXd g(3), l(4), zu(3);
  g << a, 7.7485989433795977e-304, -3.9375;
  l << 67.999878411181257, 0, 0, 2.9375;
  zu << inf, std::numeric_limits<double>::max(), inf;
  const VectorXd u = VectorXd::Constant(4, inf), zl = VectorXd::Constant(3, -inf);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, l, u, zl, zu, QpStart::Cold).ok());
  CHECK(solver.z()(0) == Approx(-2.389485565769404e+121).epsilon(1e-9));
  CHECK(solver.z()(1) == Approx(-5.180794256140087e+120).epsilon(1e-9));
  CHECK(solver.z()(2) == Approx(-1.4238288077243513e+122).epsilon(1e-9));
  CHECK(solver.y()(0) == 0.0);
  CHECK(-solver.y()(3) == Approx(1.559994981004408e+245).epsilon(1e-9));
  const auto kkt =
      ctrl_test::kkt_residuals(H, g, C, l, u, zl, zu, solver.z(), solver.y(), solver.w());
  CHECK(kkt.stationarity <= 1e-12);
  CHECK(kkt.primal <= 1e-12);
}

TEST_CASE("steps that overflow end in NumericalFailure, not in Ok (fuzz finding)") {
  // g₃ = DBL_MAX drives the first steps to z = (NaN, −∞, NaN), whose NaN misses no bound. The
  // polish then recomputed multipliers of −3e307 on rows of norm 64, whose forces overflowed to
  // −∞, so the threshold −√ε·∞ dropped nothing and clamping gave Ok with y = 0 and
  // Hz + g = DBL_MAX.
  MatrixXd H(3, 3), C(4, 3);
  H << 32.513906249999998, 19.6875, 35.50390625, 19.6875, 31.017812500000002, 31.5, 35.50390625,
      31.5, 47.513906249999998;
  C << -4, -3.9375, 64.000121593475328, 2.1425796964904289, -3.9375, 0, -4, -3.9375, 0, -3.9375,
      -3.875, 2;
  VectorXd g(3), l(4), u(4), zu(3);
  g << 1, 1.5022100517668606e-307, std::numeric_limits<double>::max();
  l << -inf, -inf, -2, -inf;
  u << 0, -0.1875, 1, inf;
  zu << 64.000121593475328, 0, 0;
  const VectorXd zl = VectorXd::Constant(3, -inf);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  for (const QpStart start : {QpStart::Cold, QpStart::Warm}) {
    const ctrl::Outcome out = solver.solve(g, l, u, zl, zu, start);
    CHECK(out.status() == Status::NumericalFailure);
  }
}

TEST_CASE("a minimizer beyond the overflow threshold is a NumericalFailure (fuzz finding)") {
  // g₃ = DBL_MAX drives z₃ toward −4.5e307, where the objective and the multipliers overflow.
  // The polish recomputed the multipliers as −inf and −DBL_MAX, and clamping them to 0 gave Ok
  // at z₃ = −0.375 with a stationarity residual of DBL_MAX.
  const double big = std::numeric_limits<double>::max();
  const MatrixXd H = Eigen::Vector3d(1, 2, 3).asDiagonal();
  MatrixXd C(4, 3);
  C << 1, -4, -4, 1, -4, -4, 1, -4, -4, 0.3125, -4, -4;
  VectorXd g(3), l(4), u(4), zl(3), zu(3);
  g << -0.3125, -4, big;
  l << -inf, -inf, -inf, 0.375;
  u << inf, big, inf, inf;
  zl << -4.9092972309216576e+252, 3.1499926577930409e-303, -inf;
  zu << inf, inf, -0.375;
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  CHECK(solver.solve(g, l, u, zl, zu, QpStart::Cold).status() == Status::NumericalFailure);
}

TEST_CASE("an equality row holds after the active bounds are set exactly (fuzz finding)") {
  // z₃ sits at its bound 2.3e77, whose rounding reaches z₁ and z₂ through H; z₁ + z₂ = 0 held
  // only with z₁ = −2.6e61 off its active bound 1, and setting z₁ = 1 exactly broke the row by
  // 2.6e61. The rows are refined with the bounds set, so z = (1, −1, 2.3e77).
  MatrixXd H(3, 3);
  H << 1, 0.25, 0, 0.25, 2, -2, 0, -2, 3.0625;
  MatrixXd C(1, 3);
  C << 1, 1, 0;
  VectorXd g(3), zl(3);
  g << -1.9375, 0, 0;
  zl << 1, -inf, 2.3160184721593688e+77;
  const VectorXd zero = VectorXd::Zero(1), zu = VectorXd::Constant(3, inf);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  REQUIRE(solver.solve(g, zero, zero, zl, zu, QpStart::Cold).ok());
  CHECK(solver.z()(0) == 1.0);
  CHECK(solver.z()(1) == Approx(-1).epsilon(1e-12));
  CHECK(solver.z()(2) == 2.3160184721593688e+77);
}

TEST_CASE("an infeasibility certificate whose sums overflow proves nothing (fuzz finding)") {
  // Every bound is an equality and C has an entry of DBL_MAX: the problem is infeasible, but
  // the certificate the dual steps built has weights up to 4.6e307, whose terms in Cᵀy overflow
  // (and whose second column is 1.5e292 off zero). It was reported as Infeasible; a
  // certificate is only a proof when its sums are finite.
  const double big = std::numeric_limits<double>::max();
  MatrixXd H(2, 2), C(3, 2);
  H << 16, 1.25, 1.25, 16.09765625;
  C << -4, -3.9375, big, -4, -3.9375, 2.3902831354581345e-310;
  const VectorXd g = VectorXd::Constant(2, -4), l = VectorXd::Constant(3, -4);
  const VectorXd zl = VectorXd::Constant(2, -4);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  const ctrl::Outcome out = solver.solve(g, l, l, zl, zl, QpStart::Cold);
  REQUIRE(out.status() != Status::Ok);
  if (out.status() == Status::Infeasible) {
    const auto [normal, sigma] =
        ctrl_test::farkas(C, l, l, zl, zl, solver.certificate_y(), solver.certificate_w());
    CHECK(normal <= 1e-8);  // false for NaN
    CHECK(sigma < 0);
  } else {
    CHECK(out.status() == Status::NumericalFailure);
  }
}

TEST_CASE("the iteration cap and the time budget stop a solve") {
  const Problem p = load_problems().at(10);
  Solver solver;
  REQUIRE(solver.setup(p.H, p.C).ok());
  REQUIRE(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
  const ctrl::Index needed = solver.iterations();
  REQUIRE(needed >= 2);
  solver.options().max_iterations = needed - 1;
  CHECK(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold).status() == Status::MaxIterations);
  CHECK(solver.iterations() == needed - 1);
  solver.options().max_iterations = 1000;
  solver.options().time_limit = 1e-12;  // spent before the first step
  CHECK(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold).status() == Status::TimeLimit);
  solver.options().time_limit = 0.0;
  REQUIRE(solver.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Warm).ok());
  CHECK((solver.z() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
}

TEST_CASE("solve_qp and the solver take Eigen expressions (run-time sizes)") {
  // min ½ zᵀHz + gᵀz with H = diag(2, 4, 8), g = 1 and the single row z₀ + z₁ + z₂ ≥ 0: the
  // unconstrained minimizer −H⁻¹g = (−1/2, −1/4, −1/8) violates it, so the row is active:
  // z_i = (λ − 1)/h_i, and 1ᵀz = 0 gives λ = 1, so z = 0.
  const MatrixXd H = Eigen::Vector3d(2, 4, 8).asDiagonal();
  const MatrixXd C = MatrixXd::Ones(1, 3);
  const VectorXd zl = VectorXd::Constant(3, -inf), zu = VectorXd::Constant(3, inf);
  const auto r = ctrl::solve_qp(H, VectorXd::Ones(3), C, VectorXd::Zero(1),
                                VectorXd::Constant(1, inf), zl, zu);
  static_assert(std::is_same_v<std::decay_t<decltype(r.value())>, VectorXd>);
  REQUIRE(r.ok());
  CHECK(r.value().lpNorm<Eigen::Infinity>() <= 1e-14);
  // Without the row: the unconstrained minimizer, with every argument an expression.
  const auto free =
      ctrl::solve_qp(0.5 * (2.0 * H), VectorXd::Ones(3) + VectorXd::Zero(3), MatrixXd::Zero(0, 3),
                     VectorXd::Zero(0), VectorXd::Zero(0), zl.array().matrix(), zu);
  REQUIRE(free.ok());
  CHECK((free.value() - Eigen::Vector3d(-0.5, -0.25, -0.125)).norm() <= 1e-14);
  Solver solver;
  REQUIRE(solver.setup(H.transpose(), C).ok());
  REQUIRE(solver
              .solve(2.0 * VectorXd::Ones(3), VectorXd::Zero(1), VectorXd::Constant(1, inf),
                     zl.head(3), zu.tail(3))
              .ok());
  CHECK(solver.z().lpNorm<Eigen::Infinity>() <= 1e-14);
}

TEST_CASE("a wrong size names the argument") {
  const MatrixXd H = MatrixXd::Identity(3, 3);
  const MatrixXd C = MatrixXd::Ones(2, 3);
  Solver solver;
  const auto message = [](const ctrl::Outcome& o) { return std::string(o.message()); };
  CHECK(message(solver.setup(MatrixXd::Identity(3, 2), C)) == "H must be square and non-empty");
  CHECK(message(solver.setup(H, MatrixXd::Ones(2, 4))) == "C must have nz columns (as many as H)");
  REQUIRE(solver.setup(H, C).ok());
  const VectorXd n3 = VectorXd::Zero(3), n2 = VectorXd::Zero(2), n1 = VectorXd::Zero(1);
  CHECK(message(solver.solve(n2, n2, n2, n3, n3)) == "g must have nz entries");
  CHECK(message(solver.solve(n3, n1, n2, n3, n3)) == "l must have nc entries (one per row of C)");
  CHECK(message(solver.solve(n3, n2, n3, n3, n3)) == "u must have nc entries (one per row of C)");
  CHECK(message(solver.solve(n3, n2, n2, n2, n3)) == "zl must have nz entries");
  CHECK(message(solver.solve(n3, n2, n2, n3, n1)) == "zu must have nz entries");
  CHECK(solver.solve(n3, n2, n2, n3, n3).ok());
  CHECK(message(solver.set_working_set(Solver::WorkingSet::Zero(4))) ==
        "ws must have nc + nz entries");
  CHECK(message(solver.solve_cold(n3, n2, n2, n3, n3, n2, n2)) == "z0 must have nz entries");
  CHECK(message(solver.solve_cold(n3, n2, n2, n3, n3, n3, n3)) == "cz0 must have nc entries");
  CHECK(message(solver.solve_cold(n2, n2, n2, n3, n3, n3, n2)) == "g must have nz entries");
  CHECK(solver.solve_cold(n3, n2, n2, n3, n3, n3, n2).ok());
  VectorXd z(3), cz(2), z_short(2);
  const char* minimizer_size =
      "gradients and minimizers must have nz rows, row_values nc, all as many columns";
  CHECK(message(solver.unconstrained_minimizer({n2.data(), 2, 1}, {z.data(), 3, 1},
                                               {cz.data(), 2, 1})) == minimizer_size);
  CHECK(message(solver.unconstrained_minimizer({n3.data(), 3, 1}, {z_short.data(), 2, 1},
                                               {cz.data(), 2, 1})) == minimizer_size);
  CHECK(message(solver.unconstrained_minimizer({n3.data(), 3, 1}, {z.data(), 3, 1},
                                               {z.data(), 3, 1})) == minimizer_size);
  Solver fresh;
  CHECK(message(fresh.solve_cold(n3, n2, n2, n3, n3, n3, n2)) == "setup has not succeeded");
  CHECK(message(fresh.unconstrained_minimizer({n3.data(), 3, 1}, {z.data(), 3, 1},
                                              {cz.data(), 2, 1})) == "setup has not succeeded");
  const auto fixed = ctrl::solve_qp<double, 3, 2>(H, n3, C, n2, n2, n3, VectorXd::Zero(4));
  CHECK(fixed.status() == Status::InvalidInput);
  CHECK(std::string(fixed.message()) == "zu must have nz entries");
  CHECK(std::string(
            ctrl::solve_qp<double, 3, 2>(H, n3, MatrixXd::Ones(1, 3), n2, n2, n3, n3).message()) ==
        "C must have Nc rows");
}
