// DenseQpSolver in single precision at run-time sizes: the 40 random QPs of qp_random.txt
// rounded to float, each float solution checked against its KKT conditions evaluated in double,
// against the double solver's solution of the same rounded data and against cvxopt's of the
// unrounded data, and warm starts. test_qp_dense_qp_fixed_float.cpp has the fixed-size,
// allocation-free float solves and the failure statuses (the split keeps each file's peak
// compiler memory under 600 MB).
//
// What float reaches. With the active set fixed, the solution of a QP moves by about κ(H) ε
// relative to 1 + ‖z‖ under relative perturbations ε of its data (the bound of
// test_mpc_linear_mpc_float.cpp); rounding the data to float is one such perturbation, the float
// solver's own rounding (inner products of up to n terms in Jᵀg, Jv and the updates of J = L⁻ᵀQ)
// another of n ε, so the float solution is within n κ(H) ε (1 + ‖z‖) of either reference. The
// KKT residuals of kkt_residuals() (relative to the data's scale) are bounded by: stationarity
// n √κ(H) ε (J carries the rounding of the inverse factor L⁻ᵀ, of relative size κ(L) ε =
// √κ(H) ε, which H's scale turns into a residual); primal feasibility by the solver's own
// acceptance, primal_tolerance = 64 ε along the unit row normal, plus the float rounding of Cz,
// n ε |C||z|; complementarity by the same (only active constraints carry multipliers, each at
// most the multipliers' scale); no multiplier has the wrong sign. Measured on the 40 problems
// (n ≤ 24, κ(H) ≤ 213): stationarity 3.5 ε, primal 9.9 ε, complementarity 3.0 ε, distance to
// the double solution 0.22 κ(H) ε and to cvxopt's 0.32 κ(H) ε (relative to 1 + ‖z‖); a warm
// re-solve takes no step, as in double.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/linalg/symmetric_eigenvalues.hpp>
#include <ctrl/qp/dense_qp.hpp>
#include <limits>
#include <vector>

#include "support/qp_kkt.hpp"
#include "test_qp_data.hpp"

namespace {

using ctrl::QpStart;
using Eigen::MatrixXd;
using Eigen::MatrixXf;
using Eigen::VectorXd;
using Eigen::VectorXf;
using FloatQp = ctrl::DenseQpSolver<float, ctrl::Dynamic, ctrl::Dynamic>;
using DoubleQp = ctrl::DenseQpSolver<double, ctrl::Dynamic, ctrl::Dynamic>;
constexpr double eps = std::numeric_limits<float>::epsilon();

// A problem of qp_random.txt rounded to float, with the rounded data also in double: both solvers
// see the same problem. (The ±∞ bounds stay infinite.)
struct Rounded {
  MatrixXf H, C;
  VectorXf g, l, u, zl, zu;
  ctrl_test::Problem d;  // the same numbers in double (z_ref: cvxopt's, of the unrounded data)
};

Rounded round_to_float(const ctrl_test::Problem& p) {
  Rounded r;
  r.H = p.H.cast<float>(), r.C = p.C.cast<float>(), r.g = p.g.cast<float>();
  r.l = p.l.cast<float>(), r.u = p.u.cast<float>(), r.zl = p.zl.cast<float>();
  r.zu = p.zu.cast<float>();
  r.d = p;
  r.d.H = r.H.cast<double>(), r.d.C = r.C.cast<double>(), r.d.g = r.g.cast<double>();
  r.d.l = r.l.cast<double>(), r.d.u = r.u.cast<double>(), r.d.zl = r.zl.cast<double>();
  r.d.zu = r.zu.cast<double>();
  return r;
}

double condition(const MatrixXd& H) {
  const auto lambda = ctrl::symmetric_eigenvalues(H);
  REQUIRE(lambda.ok());
  return lambda->maxCoeff() / lambda->minCoeff();
}

}  // namespace

TEST_CASE("float DenseQpSolver meets the KKT conditions and follows the double solution") {
  const std::vector<ctrl_test::Problem> problems = ctrl_test::load_problems();
  REQUIRE(problems.size() == 40);
  double worst_stationarity = 0, worst_primal = 0, worst_error = 0, worst_cvxopt = 0;
  int active_rows = 0;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Rounded r = round_to_float(problems[k]);
    const ctrl_test::Problem& p = r.d;
    const double n = double(p.H.rows()), kappa = condition(p.H);
    INFO("problem " << k << " n=" << p.H.rows() << " m=" << p.C.rows() << " κ(H)=" << kappa);
    FloatQp qp;
    DoubleQp reference;
    REQUIRE(qp.setup(r.H, r.C).ok());
    REQUIRE(reference.setup(p.H, p.C).ok());
    const ctrl::Outcome out = qp.solve(r.g, r.l, r.u, r.zl, r.zu, QpStart::Cold);
    INFO(out.message());
    REQUIRE(out.ok());
    REQUIRE(reference.solve(p.g, p.l, p.u, p.zl, p.zu, QpStart::Cold).ok());
    const VectorXd z = qp.z().cast<double>(), y = qp.y().cast<double>(), w = qp.w().cast<double>();
    const auto kkt = ctrl_test::kkt_residuals(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu, z, y, w);
    // The bounds of the file comment.
    double row_norm = 1, terms = 0;
    for (Eigen::Index i = 0; i < p.C.rows(); ++i) {
      row_norm = std::max(row_norm, p.C.row(i).norm());
      terms = std::max(terms, (p.C.row(i).cwiseAbs() * z.cwiseAbs())(0));
    }
    // The documented default primal_tolerance, 64 ε (not read from the solver).
    const double primal_bound = 64 * eps * row_norm + n * eps * terms;
    CHECK(kkt.stationarity <= n * std::sqrt(kappa) * eps);
    CHECK(kkt.primal <= primal_bound);
    CHECK(kkt.complementarity <= primal_bound);
    CHECK(kkt.dual_sign == 0.0);
    const VectorXd& zd = reference.z();
    const double error = (z - zd).norm() / (1 + zd.norm());
    const double cvxopt = (z - p.z_ref).norm() / (1 + p.z_ref.norm());
    CHECK(error <= n * kappa * eps);
    CHECK(cvxopt <= n * kappa * eps);
    // An active bound on z holds exactly in float too.
    for (Eigen::Index j = 0; j < z.size(); ++j) {
      if (w(j) < 0) CHECK(z(j) == p.zl(j));
      if (w(j) > 0) CHECK(z(j) == p.zu(j));
    }
    for (Eigen::Index i = 0; i < y.size(); ++i)
      if (y(i) != 0) ++active_rows;
    worst_stationarity = std::max(worst_stationarity, kkt.stationarity / eps);
    worst_primal = std::max(worst_primal, kkt.primal / eps);
    worst_error = std::max(worst_error, error / (kappa * eps));
    worst_cvxopt = std::max(worst_cvxopt, cvxopt / (kappa * eps));

    // A warm re-solve of the same problem starts at the answer; a warm solve of another linear
    // term reaches the cold solve's answer (both within n κ(H) ε of the exact one).
    REQUIRE(qp.solve(r.g, r.l, r.u, r.zl, r.zu, QpStart::Warm).ok());
    CHECK(qp.iterations() == 0);
    const VectorXf g2 = r.g + VectorXf::Constant(r.g.size(), 2.0f);
    REQUIRE(qp.solve(g2, r.l, r.u, r.zl, r.zu, QpStart::Warm).ok());
    const VectorXd warm = qp.z().cast<double>();
    REQUIRE(qp.solve(g2, r.l, r.u, r.zl, r.zu, QpStart::Cold).ok());
    const VectorXd cold = qp.z().cast<double>();
    CHECK((warm - cold).norm() <= 2 * n * kappa * eps * (1 + cold.norm()));
  }
  INFO("worst: stationarity " << worst_stationarity << " ε, primal " << worst_primal
                              << " ε, to double " << worst_error << " κ(H) ε, to cvxopt "
                              << worst_cvxopt << " κ(H) ε");
  CHECK(active_rows > 100);  // the rows shape the solutions
}
