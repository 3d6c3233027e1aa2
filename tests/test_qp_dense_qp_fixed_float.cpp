// DenseQpSolver in single precision at a fixed size (16 variables, 31 rows: problem 1 of
// qp_random.txt rounded to float): cold, warm and infeasible solves that allocate nothing, the
// float solution against its KKT conditions evaluated in double and against cvxopt's solution,
// the Farkas certificate of the infeasible solve checked in double, and the failure statuses of
// the double tests in float. test_qp_dense_qp_float.cpp compares float with the double solver on
// all 40 problems at run-time sizes; this file compiles one solver type.
//
// What float reaches (the bounds are those of test_qp_dense_qp_float.cpp): the solution within
// n κ(H) ε (1 + ‖z‖) of cvxopt's, stationarity within n √κ(H) ε, primal feasibility and
// complementarity within the solver's acceptance 64 ε along the row normals plus the float
// rounding of Cz; the certificate meets Cᵀy + w = 0 to the solver's own check, √ε of its size.
// Measured (κ(H) = 97, 10 constraints active): stationarity 2.9 ε, primal 3.9 ε, complementarity
// 1.6 ε, distance to cvxopt 0.06 κ(H) ε, certificate 3.6 ε.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/linalg/symmetric_eigenvalues.hpp>
#include <ctrl/qp/dense_qp.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "support/qp_kkt.hpp"
#include "test_qp_data.hpp"

namespace {

using ctrl::QpStart;
using ctrl::Status;
using Solver = ctrl::DenseQpSolver<float, 16, 31>;
constexpr double eps = std::numeric_limits<float>::epsilon();
constexpr double n = 16;

// Problem 1 rounded to float, with the rounded data also in double (z_ref stays cvxopt's, of the
// unrounded data).
struct Fixture {
  ctrl_test::Problem d = ctrl_test::load_problems().at(1);
  Solver::HessianMatrix H;
  Solver::ConstraintMatrix C;
  Solver::PrimalVector g, zl, zu;
  Solver::ConstraintVector l, u;
  double kappa = 0;
  Fixture() {
    REQUIRE(d.H.rows() == 16);
    REQUIRE(d.C.rows() == 31);
    H = d.H.cast<float>(), C = d.C.cast<float>(), g = d.g.cast<float>();
    l = d.l.cast<float>(), u = d.u.cast<float>(), zl = d.zl.cast<float>(), zu = d.zu.cast<float>();
    d.H = H.cast<double>(), d.C = C.cast<double>(), d.g = g.cast<double>();
    d.l = l.cast<double>(), d.u = u.cast<double>(), d.zl = zl.cast<double>();
    d.zu = zu.cast<double>();
    const auto lambda = ctrl::symmetric_eigenvalues(d.H);
    REQUIRE(lambda.ok());
    kappa = lambda->maxCoeff() / lambda->minCoeff();
  }
};

}  // namespace

TEST_CASE("fixed-size float solves allocate nothing and meet the KKT conditions in double") {
  const Fixture f;
  const ctrl_test::Problem& p = f.d;
  Solver::ConstraintVector l_bad = f.l, u_bad = f.u;
  l_bad(0) = u_bad(0) = 1e3f;  // row 0 pinned far away while z is pinned at z_ref: infeasible
  const Solver::PrimalVector z_pin = p.z_ref.cast<float>();
  const Solver::PrimalVector g2 = f.g + Solver::PrimalVector::Constant(0.5f);
  Solver solver;
  REQUIRE(solver.setup(f.H, f.C).ok());
  long allocations = 0;
  Status status = Status::InvalidInput;
  const auto counted = [&](auto&& solve) {
    allocations += ctrl_test::count_allocations([&] { status = solve().status(); });
    return status;
  };
  CHECK(counted([&] { return solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Cold); }) ==
        Status::Ok);
  CHECK(counted([&] { return solver.solve(g2, f.l, f.u, f.zl, f.zu, QpStart::Warm); }) ==
        Status::Ok);
  REQUIRE(counted([&] { return solver.solve(f.g, l_bad, u_bad, z_pin, z_pin, QpStart::Warm); }) ==
          Status::Infeasible);
  const auto [residual, sigma] = ctrl_test::farkas(
      p.C, l_bad.cast<double>(), u_bad.cast<double>(), z_pin.cast<double>(), z_pin.cast<double>(),
      solver.certificate_y().cast<double>(), solver.certificate_w().cast<double>());
  CHECK(residual <= std::sqrt(eps));
  CHECK(sigma < 0);
  REQUIRE(counted([&] { return solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Warm); }) ==
          Status::Ok);
  CHECK(allocations == 0);

  const Eigen::VectorXd z = solver.z().cast<double>(), y = solver.y().cast<double>(),
                        w = solver.w().cast<double>();
  const auto kkt = ctrl_test::kkt_residuals(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu, z, y, w);
  double row_norm = 1, terms = 0;
  for (Eigen::Index i = 0; i < p.C.rows(); ++i) {
    row_norm = std::max(row_norm, p.C.row(i).norm());
    terms = std::max(terms, (p.C.row(i).cwiseAbs() * z.cwiseAbs())(0));
  }
  const double primal_bound =
      64 * eps * row_norm + n * eps * terms;  // the documented default primal_tolerance, 64 ε
  INFO("κ(H) = " << f.kappa << "; stationarity " << kkt.stationarity / eps << " ε, primal "
                 << kkt.primal / eps << " ε, certificate " << residual / eps << " ε");
  CHECK(kkt.stationarity <= n * std::sqrt(f.kappa) * eps);
  CHECK(kkt.primal <= primal_bound);
  CHECK(kkt.complementarity <= primal_bound);
  CHECK(kkt.dual_sign == 0.0);
  const double error = (z - p.z_ref).norm() / (1 + p.z_ref.norm());
  INFO("distance to cvxopt " << error / (f.kappa * eps) << " κ(H) ε");
  CHECK(error <= n * f.kappa * eps);
  CHECK(solver.active_count() > 0);  // the constraints shape the solution
}

TEST_CASE("fixed-size float failure statuses are those of double") {
  const Fixture f;
  Solver solver;
  CHECK(solver.solve(f.g, f.l, f.u, f.zl, f.zu).status() == Status::InvalidInput);  // no setup
  Solver::HessianMatrix bad = f.H;
  bad(0, 0) = -1;  // a negative diagonal entry: indefinite
  CHECK(solver.setup(bad, f.C).status() == Status::NotConvex);
  CHECK(solver.setup(Solver::HessianMatrix::Zero(), f.C).status() == Status::NotConvex);
  // Definiteness is judged relative to float's check tolerance (1e-4): 11ᵀ + 1e-5 I has the
  // eigenvalue 1e-5 beside 16, numerically singular in float.
  const Solver::HessianMatrix nearly_singular =
      Solver::HessianMatrix::Ones() + 1e-5f * Solver::HessianMatrix::Identity();
  CHECK(solver.setup(nearly_singular, f.C).status() == Status::NotConvex);
  bad = f.H;
  bad(0, 1) += 0.5f;
  CHECK(solver.setup(bad, f.C).status() == Status::InvalidInput);  // not symmetric
  bad = f.H;
  bad(1, 1) = std::numeric_limits<float>::quiet_NaN();
  CHECK(solver.setup(bad, f.C).status() == Status::InvalidInput);
  CHECK(solver.solve(f.g, f.l, f.u, f.zl, f.zu).status() == Status::InvalidInput);  // failed setup
  REQUIRE(solver.setup(f.H, f.C).ok());
  Solver::PrimalVector g_inf = f.g;
  g_inf(0) = std::numeric_limits<float>::infinity();
  CHECK(solver.solve(g_inf, f.l, f.u, f.zl, f.zu).status() == Status::InvalidInput);
  Solver::ConstraintVector crossed = f.l;
  crossed(3) = f.u(3) + 1;  // l > u in row 3
  CHECK(solver.solve(f.g, crossed, f.u, f.zl, f.zu).status() == Status::InvalidInput);
  // The iteration cap and the time budget.
  REQUIRE(solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Cold).ok());
  const ctrl::Index needed = solver.iterations();
  REQUIRE(needed >= 2);
  solver.options().max_iterations = needed - 1;
  CHECK(solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Cold).status() == Status::MaxIterations);
  CHECK(solver.iterations() == needed - 1);
  solver.options().max_iterations = 1000;
  solver.options().time_limit = 1e-12f;
  CHECK(solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Cold).status() == Status::TimeLimit);
  solver.options().time_limit = 0;
  CHECK(solver.solve(f.g, f.l, f.u, f.zl, f.zu, QpStart::Warm).ok());
}
