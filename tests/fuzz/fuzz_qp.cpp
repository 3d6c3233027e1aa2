// DenseQpSolver (cold, then warm on perturbed data, then cold from a given start; each with the
// row values computed and updated) and solve_box_qp on fuzzed problems of up to 5 variables and
// 4 rows. An `Ok` must satisfy the KKT conditions of dense_qp.hpp (finite z, y, w; stationarity;
// feasibility measured along unit row normals; multiplier signs and complementarity); an
// `Infeasible` must carry a valid Farkas certificate; a box QP `Ok` must lie in the box with a
// projected gradient near zero.
#include <algorithm>
#include <cmath>

#include "ctrl/qp/box_qp.hpp"
#include "ctrl/qp/dense_qp.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

constexpr const char* kTarget = "fuzz_qp";
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Solver = ctrl::DenseQpSolver<double, ctrl::Dynamic, ctrl::Dynamic>;

VectorXd bounds(ctrl_fuzz::FuzzInput& in, Eigen::Index n, double infinity) {
  VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i)
    b(i) = in.flag() ? infinity : in.scalar();
  return b;
}

/// Distance by which a·z misses [lo, hi] along the unit normal of a (∞ for a zero row that
/// misses), and the allowance that rounding explains: relative to the bound, and to the size
/// of the terms Σ|a_j z_j| that cancel in a·z (z of 1e77 puts a·z within 1e61 of any bound).
bool misses(double az, double norm, double lo, double hi, double terms = 0) {
  if (norm == 0) {  // a zero row: 0 must lie in [lo, hi] up to the same tolerance
    return lo > 1e-6 * std::max(1.0, std::abs(lo)) || hi < -1e-6 * std::max(1.0, std::abs(hi));
  }
  const double over = std::max(az - hi, lo - az) / norm;
  const double bound =
      std::max(std::abs(std::isfinite(hi) ? hi : 0), std::abs(std::isfinite(lo) ? lo : 0));
  return over > 1e-6 * std::max(1.0, bound / norm) + 1e-9 * terms / norm;
}

void check_kkt(const MatrixXd& H, const VectorXd& g, const MatrixXd& C, const VectorXd& l,
               const VectorXd& u, const VectorXd& zl, const VectorXd& zu, const Solver& qp) {
  const VectorXd& z = qp.z();
  const VectorXd& y = qp.y();
  const VectorXd& w = qp.w();
  if (!z.allFinite() || !y.allFinite() || !w.allFinite())
    ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite z, y or w");
  const VectorXd residual = H * z + g + C.transpose() * y + w;
  // Judged against the sizes of the terms, |H||z| and |C|ᵀ|y|, whose rounding is what any
  // evaluation of the residual carries: two nearly parallel rows with a gap between their
  // bounds need multipliers of ±1.5e21 that cancel in Cᵀy to 4.7e11, and their rounding alone
  // (terms of 1.2e22) moves the residual by 1e6.
  const double scale = 1 + (H.cwiseAbs() * z.cwiseAbs()).maxCoeff() + g.cwiseAbs().maxCoeff() +
                       (C.rows() ? (C.cwiseAbs().transpose() * y.cwiseAbs()).maxCoeff() : 0.0) +
                       w.cwiseAbs().maxCoeff();
  if (!(residual.cwiseAbs().maxCoeff() <= 1e-6 * scale))
    ctrl_fuzz::wrong_success(kTarget, "Ok but Hz + g + C'y + w is not zero");
  ctrl_fuzz::Stats::get().measure("dense QP: |Hz + g + C'y + w| / scale",
                                  residual.cwiseAbs().maxCoeff() / scale);
  const VectorXd Cz = C * z;
  const double y_scale = 1e-9 * (1 + (y.size() ? y.cwiseAbs().maxCoeff() : 0.0));
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    const double norm = C.row(i).stableNorm();  // a row of 7.7e-304 squares to 0
    const double terms = C.row(i).cwiseAbs().dot(z.cwiseAbs());
    if (misses(Cz(i), norm, l(i), u(i), terms))
      ctrl_fuzz::wrong_success(kTarget, "Ok but a row is violated");
    if (y(i) > y_scale && misses(Cz(i), norm, u(i), u(i), terms))
      ctrl_fuzz::wrong_success(kTarget, "Ok with y_i > 0 off the upper bound");
    if (y(i) < -y_scale && misses(Cz(i), norm, l(i), l(i), terms))
      ctrl_fuzz::wrong_success(kTarget, "Ok with y_i < 0 off the lower bound");
  }
  const double w_scale = 1e-9 * (1 + w.cwiseAbs().maxCoeff());
  for (Eigen::Index j = 0; j < z.size(); ++j) {
    if (misses(z(j), 1, zl(j), zu(j)))
      ctrl_fuzz::wrong_success(kTarget, "Ok but a bound is violated");
    if (w(j) > w_scale && misses(z(j), 1, zu(j), zu(j)))
      ctrl_fuzz::wrong_success(kTarget, "Ok with w_j > 0 off the upper bound");
    if (w(j) < -w_scale && misses(z(j), 1, zl(j), zl(j)))
      ctrl_fuzz::wrong_success(kTarget, "Ok with w_j < 0 off the lower bound");
  }
}

/// Farkas: Cᵀy + w = 0 and Σ max(u_i y_i, l_i y_i) + Σ max(zu_j w_j, zl_j w_j) < 0.
void check_certificate(const MatrixXd& C, const VectorXd& l, const VectorXd& u, const VectorXd& zl,
                       const VectorXd& zu, const Solver& qp) {
  const VectorXd& y = qp.certificate_y();
  const VectorXd& w = qp.certificate_w();
  if (!y.allFinite() || !w.allFinite())
    ctrl_fuzz::wrong_success(kTarget, "Infeasible with a non-finite certificate");
  const auto support = [](double lo, double hi, double m) {
    if (m == 0) return 0.0;
    return std::max(hi * m, lo * m);
  };
  double value = 0, magnitude = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    value += support(l(i), u(i), y(i));
    magnitude += std::abs(y(i)) * std::max(std::abs(std::isfinite(l(i)) ? l(i) : 0),
                                           std::abs(std::isfinite(u(i)) ? u(i) : 0));
  }
  for (Eigen::Index j = 0; j < w.size(); ++j) {
    value += support(zl(j), zu(j), w(j));
    magnitude += std::abs(w(j)) * std::max(std::abs(std::isfinite(zl(j)) ? zl(j) : 0),
                                           std::abs(std::isfinite(zu(j)) ? zu(j) : 0));
  }
  const VectorXd normal = C.transpose() * y + w;
  const double size = (C.rows() ? (C.cwiseAbs().transpose() * y.cwiseAbs()).maxCoeff() : 0.0) +
                      w.cwiseAbs().maxCoeff();
  const double total = (y.size() ? y.cwiseAbs().maxCoeff() : 0.0) + w.cwiseAbs().maxCoeff();
  if (!(total > 0)) ctrl_fuzz::wrong_success(kTarget, "Infeasible with a zero certificate");
  if (!(normal.cwiseAbs().maxCoeff() <= 1e-6 * size + std::numeric_limits<double>::min()) ||
      !(value < 1e-9 * magnitude))
    ctrl_fuzz::wrong_success(kTarget, "Infeasible with a certificate that proves nothing");
}

void check_box(const MatrixXd& H, const VectorXd& g, const VectorXd& lo, const VectorXd& hi,
               const VectorXd& x) {
  if (!x.allFinite()) ctrl_fuzz::wrong_success(kTarget, "box QP: Ok with a non-finite x");
  const VectorXd gradient = H * x + g;
  const double scale = 1 + (H * x).cwiseAbs().maxCoeff() + g.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (x(j) < lo(j) || x(j) > hi(j))
      ctrl_fuzz::wrong_success(kTarget, "box QP: Ok outside the box");
    // Within rounding of a bound counts as at it (a bound of 2e-300 and x = 0 are one point).
    const double near = 1e-12 * std::max(1.0, std::max(std::abs(x(j)), 0.0));
    const bool at_lower = x(j) <= lo(j) + near, at_upper = x(j) >= hi(j) - near;
    const double d = gradient(j);
    const double projected = at_lower && at_upper ? 0.0
                             : at_lower           ? std::min(d, 0.0)
                             : at_upper           ? std::max(d, 0.0)
                                                  : d;
    if (!(std::abs(projected) <= 1e-4 * scale))
      ctrl_fuzz::wrong_success(kTarget, "box QP: Ok with a large projected gradient");
    ctrl_fuzz::Stats::get().measure("box QP: |projected gradient| / scale",
                                    std::abs(projected) / scale);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  const Eigen::Index n = in.integer(1, 5), m = in.integer(0, 4);
  MatrixXd H = in.weight(n, 1e-2);
  H = (H + H.transpose()).eval() / 2;
  const MatrixXd C = in.matrix(m, n);
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Every solve runs twice: with the row values computed, and updated through C H⁻¹ [Cᵀ I]
  // (DenseQpSolver::set_row_value_updates); both must pass the same certificates.
  Solver qp, updating;
  updating.set_row_value_updates(true);
  if (!qp.setup(H, C).ok()) return 0;
  if (!updating.setup(H, C).ok()) ctrl_fuzz::wrong_success(kTarget, "setup differs by option");
  Solver* const solvers[2] = {&qp, &updating};
  const char* const rounds[2][3] = {
      {"dense QP, cold", "dense QP, warm", "dense QP, cold from a given start"},
      {"dense QP, cold, updated rows", "dense QP, warm, updated rows",
       "dense QP, cold from a given start, updated rows"}};
  const auto judge = [&](int solver, int round, const ctrl::Outcome& out, const VectorXd& g,
                         const VectorXd& l, const VectorXd& u, const VectorXd& zl,
                         const VectorXd& zu) {
    ctrl_fuzz::Stats::get().outcome(rounds[solver][round], ctrl::to_string(out.status()));
    if (out.ok()) check_kkt(H, g, C, l, u, zl, zu, *solvers[solver]);
    if (out.status() == ctrl::Status::Infeasible)
      check_certificate(C, l, u, zl, zu, *solvers[solver]);
  };
  for (int round = 0; round < 2; ++round) {
    const VectorXd g = in.matrix(n, 1);
    const VectorXd l = bounds(in, m, -inf), u = bounds(in, m, inf);
    const VectorXd zl = bounds(in, n, -inf), zu = bounds(in, n, inf);
    const auto start = round == 0 ? ctrl::QpStart::Cold : ctrl::QpStart::Warm;
    for (int solver = 0; solver < 2; ++solver)
      judge(solver, round, solvers[solver]->solve(g, l, u, zl, zu, start), g, l, u, zl, zu);
    if (round == 0) {
      const VectorXd lo = bounds(in, n, -inf), hi = bounds(in, n, inf);
      const auto box = ctrl::solve_box_qp(H, g, lo, hi, VectorXd::Zero(n));
      ctrl_fuzz::Stats::get().outcome("box QP", ctrl::to_string(box.status()));
      if (box.ok()) check_box(H, g, lo, hi, box.value());
    }
  }
  // A cold start from a given point, the unconstrained minimizer or any other (non-finite ones
  // included): it only chooses the start, so the same certificates must hold.
  const VectorXd g = in.matrix(n, 1);
  const VectorXd l = bounds(in, m, -inf), u = bounds(in, m, inf);
  const VectorXd zl = bounds(in, n, -inf), zu = bounds(in, n, inf);
  VectorXd z0 = in.matrix(n, 1), cz0 = C * z0;
  if (in.flag())
    qp.unconstrained_minimizer({g.data(), n, 1}, {z0.data(), n, 1}, {cz0.data(), m, 1});
  for (int solver = 0; solver < 2; ++solver)
    judge(solver, 2, solvers[solver]->solve_cold(g, l, u, zl, zu, z0, cz0), g, l, u, zl, zu);
  return 0;
}
