// BoxQp in single precision: random strictly convex box QPs with condition numbers from 10 to 1e4,
// each float solution checked against its own KKT conditions evaluated in double and against the
// double solution of the same (float-rounded) data; the failure statuses of the double tests in
// float; a fixed-size float solve allocates nothing.
//
// What float reaches: at the solution the projected Newton method has taken a Newton step on the
// free set, H_ff x_f = −(g_f + H_fc x_c) by a float Cholesky factor, whose residual is that of a
// backward-stable solve: about n ε of the gradient's scale 1 + ‖Hx‖ + ‖g‖ (Cholesky's backward
// error γ_{n+1}|L||Lᵀ|, plus the rounding of the right-hand side and of the step), so the
// stationarity residual is bounded by 2n ε. Its error is then that residual through H_ff⁻¹, and
// κ(H_ff) ≤ κ(H) by interlacing: ‖x_float − x_double‖ ≤ 2n κ(H) ε (‖x‖ + ‖g‖ / λ_max(H)).
// Measured over 100 problems with κ(H) from 2.2 to 3.0e3 (n = 6): stationarity 0.51 ε (bound
// 12 ε), error 0.16 κ(H) ε (bound 12 κ(H) ε); the box and the clamped bounds hold exactly.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/linalg/symmetric_eigenvalues.hpp>
#include <ctrl/qp/box_qp.hpp>
#include <limits>
#include <random>

#include "support/allocation_counter.hpp"
#include "support/qp_kkt.hpp"

namespace {

constexpr int n = 6;
using ctrl::Status;
using Hf = ctrl::Matrix<float, n, n>;
using Vf = ctrl::Vector<float, n>;
using Hd = ctrl::Matrix<double, n, n>;
using Vd = ctrl::Vector<double, n>;
constexpr double eps = std::numeric_limits<float>::epsilon();

// A random problem in float: H = L Lᵀ / n + shift I (eigenvalues at least shift, so κ(H) grows
// as the shift falls), g Gaussian of scale 3, bounds [−|a|, |b|] with one coordinate in four
// unbounded on one side.
struct Problem {
  Hf H;
  Vf g, lower, upper;
};

Problem random_problem(std::mt19937& rng, double shift) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  Hd L;
  for (int i = 0; i < n * n; ++i)
    L(i) = normal(rng);
  const Hd H = L * L.transpose() / double(n) + shift * Hd::Identity();
  Problem p;
  p.H = H.cast<float>();  // symmetric: rounding keeps it so
  const float inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < n; ++i) {
    p.g(i) = float(3 * normal(rng));
    p.lower(i) = float(-std::abs(normal(rng)));
    p.upper(i) = float(std::abs(normal(rng)));
    const double r = uniform(rng);
    if (r < 0.125) p.lower(i) = -inf;
    if (r > 0.875) p.upper(i) = inf;
  }
  return p;
}

// The box KKT conditions as those of a dense QP without rows: multipliers w = −(Hx + g) on the
// coordinates the solver clamped, 0 on the free ones (Hx + g + w = 0 then tests the free
// gradient; a clamped coordinate whose gradient points into the box gets a multiplier of the
// wrong sign for its bound, which the complementarity residual measures).
ctrl_test::KktResiduals box_kkt(const Hd& H, const Vd& g, const Vd& lower, const Vd& upper,
                                const Vd& x, const Vd& free) {
  const Vd grad = H * x + g;
  const Eigen::VectorXd w = -grad.cwiseProduct(Vd::Ones() - free);
  const Eigen::MatrixXd none(0, n);
  const Eigen::VectorXd empty(0);
  return ctrl_test::kkt_residuals(H, g, none, empty, empty, lower, upper, x, empty, w);
}

// The largest (upper − lower) / (1 + |bound|) over the coordinates with both bounds finite: the
// relative gap that kkt_residuals gives a multiplier of the wrong sign.
double box_width(const Vd& lower, const Vd& upper) {
  double width = 1;
  for (int i = 0; i < n; ++i)
    if (std::isfinite(lower(i)) && std::isfinite(upper(i)))
      width = std::max(
          width, (upper(i) - lower(i)) / (1 + std::min(std::abs(lower(i)), std::abs(upper(i)))));
  return width;
}

}  // namespace

TEST_CASE("float BoxQp meets its KKT conditions in double and follows the double solution") {
  std::mt19937 rng(11);
  ctrl::BoxQp<float, n> qp;
  ctrl::BoxQp<double, n> reference;
  const double shifts[] = {1.0, 0.1, 0.01, 1e-3};
  double worst_kkt = 0, worst_error = 0, kappa_min = 1e300, kappa_max = 0;
  int clamped = 0;
  for (const double shift : shifts)
    for (int trial = 0; trial < 25; ++trial) {
      const Problem p = random_problem(rng, shift);
      const Hd H = p.H.cast<double>();
      const Vd g = p.g.cast<double>(), lower = p.lower.cast<double>(),
               upper = p.upper.cast<double>();
      const auto lambda = ctrl::symmetric_eigenvalues(H);
      REQUIRE(lambda.ok());
      const double kappa = lambda->maxCoeff() / lambda->minCoeff();
      kappa_min = std::min(kappa_min, kappa), kappa_max = std::max(kappa_max, kappa);
      INFO("shift " << shift << ", trial " << trial << ", κ(H) = " << kappa);
      const ctrl::Outcome out = qp.solve(p.H, p.g, p.lower, p.upper, Vf::Zero());
      INFO(out.message());
      REQUIRE(out.ok());
      REQUIRE(reference.solve(H, g, lower, upper, Vd::Zero()).ok());
      const Vd x = qp.solution().cast<double>(), xd = reference.solution();
      // The box holds exactly, and a clamped coordinate sits on its bound exactly.
      CHECK((x.array() >= lower.array()).all());
      CHECK((x.array() <= upper.array()).all());
      for (int i = 0; i < n; ++i)
        if (qp.free_mask()(i) == 0.0f) {
          CHECK((x(i) == lower(i) || x(i) == upper(i)));
          ++clamped;
        }
      const auto kkt = box_kkt(H, g, lower, upper, x, qp.free_mask().cast<double>());
      const double error = (x - xd).norm() / (xd.norm() + g.norm() / lambda->maxCoeff());
      worst_kkt = std::max(worst_kkt, kkt.stationarity / eps);
      worst_error = std::max(worst_error, error / (kappa * eps));
      // Stationarity on the free set: the backward-stable Newton step (file comment).
      CHECK(kkt.stationarity <= 2 * n * eps);
      // A clamped coordinate sits exactly on its bound, so a multiplier of the right sign has no
      // complementarity gap; one of the wrong sign can only come from a gradient within the
      // rounding above of zero (the float and double signs differ), against a gap of at most
      // the box's relative width.
      CHECK(kkt.complementarity <= 2 * n * eps * box_width(lower, upper));
      CHECK(kkt.dual_sign == 0.0);  // clamped coordinates are on finite bounds
      CHECK(kkt.primal == 0.0);     // the box holds exactly
      CHECK(error <= 2 * n * kappa * eps);
    }
  INFO("κ(H) " << kappa_min << " … " << kappa_max << "; worst stationarity / ε = " << worst_kkt
               << ", worst error / (κ(H) ε) = " << worst_error);
  CHECK(clamped > 100);    // the bounds shape the solutions
  CHECK(kappa_max > 1e3);  // and the conditioning spans three decades
}

TEST_CASE("float BoxQp failure statuses are those of double") {
  const float inf = std::numeric_limits<float>::infinity();
  ctrl::BoxQp<float, n> qp;
  const Hf I = Hf::Identity();
  const Vf lo = Vf::Constant(-1), hi = Vf::Constant(1), zero = Vf::Zero();
  CHECK(qp.solve(I, Vf::Ones(), hi, lo, zero).status() == Status::InvalidInput);  // crossed
  Vf nan = Vf::Ones();
  nan(2) = std::numeric_limits<float>::quiet_NaN();
  CHECK(qp.solve(I, nan, lo, hi, zero).status() == Status::InvalidInput);
  Hf indefinite = I;
  indefinite(1, 1) = -1;  // indefinite on the free set
  Vf g = Vf::Constant(0.01f);
  g(0) = 0.5f;
  CHECK(qp.solve(indefinite, g, lo, hi, zero).status() == Status::NotConvex);
  ctrl::BoxQpOptions<float> one;
  one.max_iterations = 1;
  Hf coupled = I;
  coupled(0, 1) = coupled(1, 0) = 0.9f;
  Vf pull = Vf::Zero();
  pull(0) = -5, pull(1) = 4;
  CHECK(qp.solve(coupled, pull, lo, hi, zero, one).status() == Status::MaxIterations);
  // float's overflow threshold: g = FLT_MAX on an unbounded coordinate drives it to −∞, and
  // H = 2e-38 (a normal float) with g = −4 puts the minimizer at 2e38, where the objective
  // (−4e38) overflows. Neither is a success. H = 1e-30, g = −1e-3 (x = 1e27) is representable.
  const Hf tiny = 2e-38f * I, small = 1e-30f * I;
  const Vf unbounded = Vf::Constant(inf);
  CHECK(qp.solve(0.375f * I, Vf::Constant(std::numeric_limits<float>::max()), -unbounded, unbounded,
                 zero)
            .status() == Status::NumericalFailure);
  CHECK(qp.solve(tiny, Vf::Constant(-4), Vf::Constant(-1.75f), unbounded, zero).status() ==
        Status::NumericalFailure);
  REQUIRE(qp.solve(small, Vf::Constant(-1e-3f), Vf::Constant(-1.75f), unbounded, zero).ok());
  // The minimizer 1e-3 / 1e-30 in double; a Newton step in float is good to a few ε.
  CHECK((qp.solution().cast<double>() / 1e27 - Vd::Ones()).cwiseAbs().maxCoeff() <= 2 * n * eps);
}

TEST_CASE("a fixed-size float BoxQp solve allocates nothing") {
  std::mt19937 rng(5);
  const Problem p = random_problem(rng, 0.1);
  ctrl::BoxQp<float, n> qp;
  ctrl::Matrix<float, n, 2> B = ctrl::Matrix<float, n, 2>::Ones();
  bool ok = false;
  const long allocations = ctrl_test::count_allocations([&] {
    ok = qp.solve(p.H, p.g, p.lower, p.upper, Vf::Zero()).ok();
    qp.solve_free(B);
  });
  CHECK(ok);
  CHECK(allocations == 0);
}
