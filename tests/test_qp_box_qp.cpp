#include <Eigen/Cholesky>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/qp/box_qp.hpp>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "support/allocation_counter.hpp"

using namespace ctrl;

// The fixed-size tests share one size (2 variables); the others have run-time sizes, so that this
// file compiles two instantiations of the solver. The reference solves use one run-time-sized
// Eigen LDLT.

namespace {

// Reference minimizer by enumerating every assignment of each coordinate to {free, at lower,
// at upper} (3^n KKT systems) and keeping the best feasible point: independent of the
// projected Newton iteration.
Eigen::VectorXd enumerate_box_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int N = static_cast<int>(g.size());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(N);
  double best_value = std::numeric_limits<double>::infinity();
  int total = 1;
  for (int i = 0; i < N; ++i)
    total *= 3;
  for (int code = 0; code < total; ++code) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(N);
    std::vector<int> free;
    for (int i = 0, c = code; i < N; ++i, c /= 3) {
      const int where = c % 3;
      if (where == 0) free.push_back(i);
      x.coeffRef(Index(i)) = where == 1   ? lo.coeff(Index(i))
                             : where == 2 ? hi.coeff(Index(i))
                                          : 0.0;
    }
    const int nf = static_cast<int>(free.size());
    if (nf > 0) {
      Eigen::MatrixXd Hf(nf, nf);
      Eigen::VectorXd rhs(nf);
      for (int a = 0; a < nf; ++a) {
        rhs(a) = -g(free[a]);
        for (int j = 0; j < N; ++j)
          if (std::find(free.begin(), free.end(), j) == free.end()) rhs(a) -= H(free[a], j) * x(j);
        for (int b = 0; b < nf; ++b)
          Hf(a, b) = H(free[a], free[b]);
      }
      const Eigen::VectorXd y = Hf.ldlt().solve(rhs);
      for (int a = 0; a < nf; ++a)
        x(free[a]) = y(a);
    }
    if ((x.array() < lo.array() - 1e-12).any() || (x.array() > hi.array() + 1e-12).any()) continue;
    const double v = 0.5 * x.dot(H * x) + g.dot(x);
    if (v < best_value) {
      best_value = v;
      best = x;
    }
  }
  return best;
}

}  // namespace

TEST_CASE("Box QP matches enumeration of active sets on random problems") {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  BoxQp<double, Dynamic> qp(4);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(4);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::MatrixXd M(4, 4);
    for (int i = 0; i < 16; ++i)
      M(i) = normal(rng);
    const Eigen::MatrixXd Mt = M.transpose();
    Eigen::MatrixXd H = M * Mt;
    H.diagonal().array() += 0.1;
    Eigen::VectorXd g(4), lo(4), hi(4);
    for (int i = 0; i < 4; ++i) {
      g(i) = 3 * normal(rng);
      lo(i) = -std::abs(normal(rng));
      hi(i) = std::abs(normal(rng));
    }
    REQUIRE(qp.solve(H, g, lo, hi, zero).ok());
    const Eigen::VectorXd ref = enumerate_box_qp(H, g, lo, hi);
    CHECK((qp.solution() - ref).norm() < 1e-6 * (1 + ref.norm()));
    CHECK((qp.solution().array() >= lo.array()).all());
    CHECK((qp.solution().array() <= hi.array()).all());
    // KKT: zero gradient on the free set, outward gradient on the clamped set.
    const Eigen::VectorXd grad = H * qp.solution() + g;
    for (int i = 0; i < 4; ++i) {
      if (qp.free_mask()(i) == 1.0)
        CHECK(std::abs(grad(i)) < 1e-6);
      else
        CHECK(((qp.solution()(i) == lo(i) && grad(i) >= 0) ||
               (qp.solution()(i) == hi(i) && grad(i) <= 0)));
    }
  }
}

TEST_CASE("Box QP with an inactive box is the Newton step; free-set solve zeroes clamped rows") {
  Matrix<double, 2, 2> H;
  H << 2, 0.5, 0.5, 1;
  const Vector<double, 2> g(1, -1);
  const Vector<double, 2> inf =
      Vector<double, 2>::Constant(std::numeric_limits<double>::infinity());
  BoxQp<double, 2> qp;
  REQUIRE(qp.solve(H, g, -inf, inf, Vector<double, 2>::Zero()).ok());
  const Eigen::VectorXd newton = Eigen::MatrixXd(H).ldlt().solve(-Eigen::VectorXd(g));
  CHECK((qp.solution() - newton).norm() < 1e-12);

  // Clamp coordinate 0 at 0.1 (its unconstrained optimum is below); coordinate 1 stays free.
  REQUIRE(qp.solve(H, g, Vector<double, 2>(0.1, -10), Vector<double, 2>(10, 10),
                   Vector<double, 2>::Zero())
              .ok());
  CHECK(qp.solution()(0) == 0.1);
  CHECK(qp.free_mask()(0) == 0.0);
  CHECK(qp.solution()(1) == Approx((1 - 0.5 * 0.1) / 1.0).epsilon(1e-12));
  Matrix<double, 2, 3> B;
  B << 1, 2, 3, 4, 5, 6;
  qp.solve_free(B);
  CHECK(B.row(0).norm() == 0.0);
  CHECK((B.row(1) - Matrix<double, 1, 3>(4, 5, 6)).norm() < 1e-14);  // H_ff = 1
}

TEST_CASE("a step that clamps a coordinate does not end the search (fuzz finding)") {
  // An ill-conditioned H (free-block eigenvalues 5e-4 … 238): x₃ reaches its lower bound by
  // small steps, the last of which decreases the objective by less than the relative
  // improvement. The search used to stop there, before the Newton step on x₄ alone, with a
  // gradient of 7.7e-3 on the free x₄ (1.0e-4 of the gradient's scale). It must go on to the
  // minimizer, which enumeration of the active sets gives independently.
  Eigen::MatrixXd H(5, 5);
  H << 49.9453125, 47.5, 54, 53.40625, 53.75,        //
      47.5, 63.50390625, 63.75, 63.25, 63.50390625,  //
      54, 63.75, 80, 79.25, 79.75,                   //
      53.40625, 63.25, 79.25, 78.51171875, 79,       //
      53.75, 63.50390625, 79.75, 79, 79.50390625;
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd g = Eigen::VectorXd::Constant(5, -4.0);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(5, -4.0);
  Eigen::VectorXd hi(5);
  hi << -4, -4, inf, inf, inf;
  const auto x = solve_box_qp(H, g, lo, hi, Eigen::VectorXd::Zero(5));
  REQUIRE(x.ok());
  const Eigen::VectorXd reference = enumerate_box_qp(H, g, lo, hi);
  CHECK((x.value() - reference).cwiseAbs().maxCoeff() < 1e-9);
  const Eigen::VectorXd gradient = H * x.value() + g;
  CHECK(x.value()(3) > lo(3));                 // x₄ is free at the minimizer
  CHECK(std::abs(gradient(3)) < 1e-9 * 75.0);  // and stationary (75 is the gradient's scale)
}

TEST_CASE("Box QP failure paths") {
  Matrix<double, 2, 2> H = Matrix<double, 2, 2>::Identity();
  const Vector<double, 2> g(1, 1);
  BoxQp<double, 2> qp;
  const Vector<double, 2> lo(-1, -1), hi(1, 1);
  CHECK(qp.solve(H, g, hi, lo, Vector<double, 2>::Zero()).status() == Status::InvalidInput);
  CHECK(qp.solve(H, Vector<double, 2>(NAN, 0), lo, hi, Vector<double, 2>::Zero()).status() ==
        Status::InvalidInput);
  H(1, 1) = -1;  // indefinite on the free set
  CHECK(qp.solve(H, Vector<double, 2>(0.5, 0.01), lo, hi, Vector<double, 2>::Zero()).status() ==
        Status::NotConvex);
  BoxQp<double, Dynamic> dyn(3);
  CHECK(dyn.solve(Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2),
                  Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2))
            .status() == Status::InvalidInput);
  BoxQpOptions<double> one;
  one.max_iterations = 1;
  Matrix<double, 2, 2> Hc;
  Hc << 1, 0.9, 0.9, 1;
  CHECK(qp.solve(Hc, Vector<double, 2>(-5, 4), lo, hi, Vector<double, 2>::Zero(), one).status() ==
        Status::MaxIterations);
  // Fuzz finding: g = DBL_MAX on a free coordinate drives x to -inf; that is not a success.
  // (One variable, with run-time sizes.)
  const double inf = std::numeric_limits<double>::infinity();
  const auto entry = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  const Eigen::MatrixXd h = Eigen::MatrixXd::Constant(1, 1, 0.375);
  BoxQp<double, Dynamic> scalar(1);
  const auto huge =
      scalar.solve(h, entry(std::numeric_limits<double>::max()), entry(-inf), entry(inf), entry(0));
  CHECK(huge.status() == Status::NumericalFailure);
  // Fuzz finding: a huge gradient against a near bound. The clamped step is much shorter than
  // the Newton step, so the Armijo test must use the step actually taken (x = 1, not 0).
  const auto near = scalar.solve(h, entry(-3.12995e105), entry(-inf), entry(1.0), entry(0));
  REQUIRE(near.ok());
  CHECK(scalar.solution()(0) == 1.0);
  // Fuzz finding: H = 3.36e-308 and g = −4 put the minimizer at 4 / H ≈ 1.19e308, where the
  // objective (≈ −2.4e308) overflows; the line search stopped at x ≈ 7.1e307 with gradient
  // Hx + g ≈ −1.6, and that was reported Ok. A success must be stationary.
  const auto tiny = scalar.solve(Eigen::MatrixXd::Constant(1, 1, 3.3572440233501396e-308),
                                 entry(-4), entry(-1.75), entry(inf), entry(0));
  CHECK(tiny.status() == Status::NumericalFailure);
  // The same minimizer at a representable objective: H = 1e-300, g = −1e-3 (x = 1e297).
  const auto small = scalar.solve(Eigen::MatrixXd::Constant(1, 1, 1e-300), entry(-1e-3),
                                  entry(-1.75), entry(inf), entry(0));
  REQUIRE(small.ok());
  CHECK(scalar.solution()(0) == Approx(1e297).epsilon(1e-12));
}

TEST_CASE("Box QP allocates nothing with fixed sizes") {
  Matrix<double, 2, 2> H;
  H << 3, 1, 1, 2;
  const Vector<double, 2> g(4, -3), lo(-0.5, -0.5), hi(0.5, 0.5), x0(0, 0);
  BoxQp<double, 2> qp;
  Matrix<double, 2, 3> B = Matrix<double, 2, 3>::Ones();
  bool ok = false;
  const long allocations = ctrl_test::count_allocations([&] {
    ok = qp.solve(H, g, lo, hi, x0).ok();
    qp.solve_free(B);
  });
  CHECK(ok);
  CHECK(allocations == 0);
}

TEST_CASE("solve_box_qp takes Eigen expressions, with fixed and run-time sizes") {
  // min ½ xᵀHx + gᵀx, H = diag(1, 2), g = (−3, 1) on |x_i| ≤ 1: x₀ = 3 clamps at 1, x₁ = −½.
  const Eigen::Matrix2d H = Eigen::Vector2d(1, 2).asDiagonal();
  const auto fixed = solve_box_qp(H, Eigen::Vector2d(-3, 1), -Eigen::Vector2d::Ones(),
                                  Eigen::Vector2d::Ones(), Eigen::Vector2d::Zero());
  static_assert(std::is_same_v<std::decay_t<decltype(fixed.value())>, Eigen::Vector2d>);
  REQUIRE(fixed.ok());
  CHECK((fixed.value() - Eigen::Vector2d(1, -0.5)).norm() <= 1e-14);
  const Eigen::MatrixXd Hd = H;
  const auto dynamic =
      solve_box_qp(0.5 * (2.0 * Hd), Eigen::VectorXd(Eigen::Vector2d(-3, 1)),
                   -Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2));
  static_assert(std::is_same_v<std::decay_t<decltype(dynamic.value())>, Eigen::VectorXd>);
  REQUIRE(dynamic.ok());
  CHECK((dynamic.value() - Eigen::Vector2d(1, -0.5)).norm() <= 1e-14);
  const auto sized = solve_box_qp<double, 2>(Hd, Eigen::Vector2d(-3, 1), -Eigen::Vector2d::Ones(),
                                             Eigen::Vector2d::Ones(), Eigen::Vector2d::Zero());
  REQUIRE(sized.ok());
  CHECK(sized.value() == fixed.value());
  // A wrong size is named; a +∞ lower bound is rejected like a crossed pair.
  const auto wrong = solve_box_qp(Hd, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3),
                                  Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2));
  CHECK(wrong.status() == Status::InvalidInput);
  CHECK(std::string(wrong.message()) == "lower must have n entries");
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(solve_box_qp(H, Eigen::Vector2d(-3, 1), Eigen::Vector2d(inf, 0), Eigen::Vector2d(inf, 1),
                     Eigen::Vector2d::Zero())
            .status() == Status::InvalidInput);
  // The solver itself with expressions allocates nothing.
  BoxQp<double, 2> qp;
  bool ok = false;
  const long allocations = ctrl_test::count_allocations([&] {
    ok = qp.solve(2.0 * H, Eigen::Vector2d(-6, 2), -Eigen::Vector2d::Ones(),
                  Eigen::Vector2d::Ones(), Eigen::Vector2d::Zero())
             .ok();
  });
  CHECK(allocations == 0);
  REQUIRE(ok);
  CHECK((qp.solution() - Eigen::Vector2d(1, -0.5)).norm() <= 1e-14);
}
