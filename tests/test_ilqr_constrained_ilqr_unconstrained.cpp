// ConstrainedIlqr without constraints is one inner solve and gives exactly Ilqr's answer: the
// cart-pole swing-up of exercise 3 (optimum 1223.9159, docs/ilqr.md) as iLQR and DDP, and with
// the box |u| <= 50 (1359.79), compared entry by entry.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/constrained_ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/cartpole.hpp>
#include <limits>

using namespace ctrl;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int N = 99;
using X = Vector<double, 4>;
using U = Vector<double, 1>;

// Both solvers on the swing-up (the cost must be expected_cost ± margin); every reported number and
// every trajectory entry must be equal, not just close.
void check_same_as_ilqr(bool ddp, double limit, double expected_cost, double margin) {
  const auto f = discretize(models::CartPole{}, 0.1, Integrator::Euler);
  const QuadraticCost<double, 4, 1> cost(
      X(10, 10, 2, 2).asDiagonal().toDenseMatrix(), Matrix<double, 1, 1>::Constant(0.01),
      100 * Matrix<double, 4, 4>::Identity(), X(0.0, M_PI, 0.0, 0.0));
  ConstrainedIlqrOptions<double> options;
  options.inner.second_order = ddp;
  Ilqr<double, 4, 1> plain(N, options.inner);
  ConstrainedIlqr<double, 4, 1, 0> constrained(N, options);
  if (std::isfinite(limit)) {
    REQUIRE(plain.set_input_bounds(U(-limit), U(limit)).ok());
    REQUIRE(constrained.set_input_bounds(U(-limit), U(limit)).ok());
  }
  const Ilqr<double, 4, 1>::Inputs guess(N, U::Zero());
  const auto a = plain.solve(f, cost, X::Zero(), guess);
  const auto b = constrained.solve(f, cost, NoConstraints{}, X::Zero(), guess);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  INFO("ddp " << ddp << ", limit " << limit << ": " << a->iterations << " iterations, cost "
              << a->cost);
  CHECK(b->cost == a->cost);  // bit for bit
  CHECK(b->iterations == a->iterations);
  CHECK(b->converged_by == a->converged_by);
  CHECK(b->outer_iterations == 1);
  CHECK(b->violation == 0.0);
  CHECK(constrained.log().size() == 1);
  CHECK(b->cost == Approx(expected_cost).margin(margin));
  bool same = true;
  for (Index t = 0; t <= N; ++t)
    same = same && (constrained.x_bar(t).array() == plain.x_bar(t).array()).all();
  for (Index t = 0; t < N; ++t) {
    same = same && (constrained.u_bar(t).array() == plain.u_bar(t).array()).all();
    same = same && (constrained.inner().K(t).array() == plain.K(t).array()).all();
    same =
        same && (constrained.inner().policy_gain(t).array() == plain.policy_gain(t).array()).all();
  }
  CHECK(same);
}

}  // namespace

TEST_CASE("Without constraints the cart-pole swing-up is Ilqr's, optimum 1223.9159") {
  // The optima of docs/ilqr.md: 1223.91588858 (iLQR) and 1223.91588805 (DDP).
  check_same_as_ilqr(false, kInf, 1223.91588858, 1e-6);
  check_same_as_ilqr(true, kInf, 1223.91588805, 1e-6);
}

TEST_CASE("Without constraints the box-limited swing-up is Ilqr's, optimum 1359.79") {
  check_same_as_ilqr(false, 50.0, 1359.79, 5e-3);
}
