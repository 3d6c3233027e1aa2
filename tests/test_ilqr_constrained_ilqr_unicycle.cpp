// ConstrainedIlqr against an independent NLP solve: the unicycle of Example 3.1.2 (Euler,
// dt = 0.5, N = 20) from (0, 0) around two circular obstacles toward (5, 5) with |a| <= 0.5 and
// |omega| <= 0.3, whose optimum tests/data/make_unicycle_obstacles_reference.py computes with
// scipy's SLSQP (cross-checked by trust-constr) on the uncondensed problem. Also: the
// constraints' closed-form Jacobians replace AutoDiff, a solve allocates nothing, warm start
// and shift.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/constrained_ilqr.hpp>
#include <vector>

#include "support/allocation_counter.hpp"
#include "test_ilqr_unicycle_obstacles.hpp"

using namespace ctrl;

namespace {

constexpr int N = ctrl_test::unicycle_horizon;
using X = Vector<double, 4>;
using U = Vector<double, 2>;
using Solver = ConstrainedIlqr<double, 4, 2, 2>;
using ctrl_test::Obstacles;

const ctrl_test::EulerUnicycle unicycle;
const X x0 = ctrl_test::unicycle_start<double>();
const U u_max = ctrl_test::unicycle_input_bound<double>();

// The same constraints with their exact Jacobians, which the solver then uses instead of
// AutoDiff.
struct ObstaclesWithJacobians : Obstacles {
  mutable long calls = 0;
  void inequality_jacobians(Index, const X& x, const U&, Matrix<double, 2, 4>& Cx,
                            Matrix<double, 2, 2>& Cu) const {
    ++calls;
    Cx.setZero();
    Cx(0, 0) = -2 * (x(0) - 1.5);
    Cx(0, 1) = -2 * (x(1) - 1.0);
    Cx(1, 0) = -2 * (x(0) - 3.5);
    Cx(1, 1) = -2 * (x(1) - 4.2);
    Cu.setZero();
  }
};

QuadraticCost<double, 4, 2> make_cost() {
  return ctrl_test::unicycle_cost<double>();
}

// The violation recomputed here from the obstacles' geometry and the box, independently of the
// solver's own measure.
double independent_violation(const Solver& s) {
  double v = 0;
  for (int t = 0; t < N; ++t) {
    const X& x = s.x_bar(t);
    v = std::max(v, 0.8 - std::hypot(x(0) - 1.5, x(1) - 1.0));
    v = std::max(v, 0.8 - std::hypot(x(0) - 3.5, x(1) - 4.2));
    v = std::max(v, (s.u_bar(t).cwiseAbs() - u_max).maxCoeff());
  }
  return v;
}

}  // namespace

TEST_CASE("Constrained iLQR and DDP match scipy's optimum of the unicycle around two obstacles") {
  const ctrl_test::UnicycleReference ref = ctrl_test::read_unicycle_reference();
  REQUIRE(ref.u.size() == N);
  const auto cost = make_cost();
  const Solver::Inputs guess(N, U::Zero());
  for (const bool ddp : {false, true}) {
    ConstrainedIlqrOptions<double> options;
    options.inner.second_order = ddp;
    Solver solver(N, options);
    REQUIRE(solver.set_input_bounds(-u_max, u_max).ok());
    const auto r = solver.solve(unicycle, cost, Obstacles{}, x0, guess);
    INFO((ddp ? "DDP" : "iLQR") << ": " << to_string(r.status()) << " " << r.message() << ", "
                                << r->outer_iterations << " outer and " << r->iterations
                                << " inner iterations, cost " << r->cost << " (scipy " << ref.cost
                                << "), violation " << r->violation);
    REQUIRE(r.ok());
    CHECK(r->cost == Approx(ref.cost).epsilon(1e-4));
    CHECK(r->violation <= 1e-6);
    CHECK(independent_violation(solver) <= 1e-6);
    CHECK(Solver::max_violation(Obstacles{}, solver.states(), solver.inputs()) == r->violation);
    double du = 0, dx = 0;
    for (int t = 0; t < N; ++t)
      du = std::max(du, (solver.u_bar(t) - ref.u[t]).cwiseAbs().maxCoeff());
    for (int t = 0; t <= N; ++t)
      dx = std::max(dx, (solver.x_bar(t) - ref.x[t]).cwiseAbs().maxCoeff());
    INFO("max |u - u_ref| " << du << ", max |x - x_ref| " << dx);
    CHECK(du < 1e-3);
    CHECK(dx < 1e-3);

    // The log: one entry per outer iteration with its violation; the penalty never decreases
    // and stays under its cap; the last entry is the returned solution.
    REQUIRE(solver.log().size() == static_cast<std::size_t>(r->outer_iterations));
    double last_penalty = 0;
    for (const auto& e : solver.log()) {
      CHECK(e.penalty >= last_penalty);
      CHECK(e.penalty <= options.penalty_max);
      CHECK(std::isfinite(e.violation));
      last_penalty = e.penalty;
    }
    CHECK(solver.log().back().violation == r->violation);
    CHECK(solver.log().back().cost == r->cost);
    CHECK(solver.log().front().violation > 1e-3);  // the first inner solve cuts the corners

    // Multipliers: nonnegative, zero on stages where the obstacle is far (complementarity),
    // positive on some stages of each obstacle (both bind).
    double far_multiplier = 0;
    Vector<double, 2> largest = Vector<double, 2>::Zero();
    for (int t = 0; t < N; ++t) {
      const Vector<double, 2> c = Obstacles{}.inequality(t, solver.x_bar(t), solver.u_bar(t));
      const Vector<double, 2>& l = solver.multipliers().inequality[t];
      CHECK((l.array() >= 0).all());
      for (int k = 0; k < 2; ++k)
        if (c(k) < -1e-3) far_multiplier = std::max(far_multiplier, l(k));
      largest = largest.cwiseMax(l);
    }
    CHECK(far_multiplier == 0.0);
    CHECK(largest.minCoeff() > 1e-3);
  }
}

TEST_CASE("Closed-form constraint Jacobians replace AutoDiff and give the same solve") {
  const auto cost = make_cost();
  const Solver::Inputs guess(N, U::Zero());
  Solver by_autodiff(N), by_member(N);
  REQUIRE(by_autodiff.set_input_bounds(-u_max, u_max).ok());
  REQUIRE(by_member.set_input_bounds(-u_max, u_max).ok());
  ObstaclesWithJacobians with_jacobians;
  const auto a = by_autodiff.solve(unicycle, cost, Obstacles{}, x0, guess);
  const auto b = by_member.solve(unicycle, cost, with_jacobians, x0, guess);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(with_jacobians.calls >= N * b->iterations);  // one call per stage and expansion
  CHECK(b->cost == Approx(a->cost).epsilon(1e-12));
  CHECK(b->outer_iterations == a->outer_iterations);
  for (int t = 0; t < N; ++t)
    CHECK((by_member.u_bar(t) - by_autodiff.u_bar(t)).norm() < 1e-9);
}

TEST_CASE("A constrained solve allocates nothing; warm start and shift") {
  const auto cost = make_cost();
  const Solver::Inputs guess(N, U::Zero());
  Solver solver(N);
  REQUIRE(solver.set_input_bounds(-u_max, u_max).ok());
  bool ok = false;
  long allocations = ctrl_test::count_allocations(
      [&] { ok = solver.solve(unicycle, cost, Obstacles{}, x0, guess).ok(); });
  CHECK(ok);
  CHECK(allocations == 0);
  const double cold_cost = solver.summary().cost;
  const Index cold_iterations = solver.summary().iterations;

  // From the stored inputs and multipliers the same problem is solved at once.
  Result<ConstrainedIlqrSummary<double>> warm(Status::InvalidInput, "");
  allocations =
      ctrl_test::count_allocations([&] { warm = solver.solve(unicycle, cost, Obstacles{}, x0); });
  CHECK(allocations == 0);
  REQUIRE(warm.ok());
  INFO("cold " << cold_iterations << " inner iterations, warm " << warm->iterations);
  CHECK(warm->outer_iterations == 1);
  CHECK(warm->iterations < cold_iterations);
  CHECK(warm->cost == Approx(cold_cost).epsilon(1e-6));

  // shift moves the multipliers one stage earlier, the last repeated.
  const auto before = solver.multipliers();
  solver.shift();
  for (int t = 0; t + 1 < N; ++t)
    CHECK(solver.multipliers().inequality[t] == before.inequality[t + 1]);
  CHECK(solver.multipliers().inequality[N - 1] == before.inequality[N - 1]);
  CHECK(solver.inner().u_bar(0) == solver.u_bar(0));
}
