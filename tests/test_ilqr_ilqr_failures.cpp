#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>

using namespace ctrl;

namespace {

constexpr int N = 40;
using Solver = Ilqr<double, 2, 1>;
using X = Vector<double, 2>;
using U = Vector<double, 1>;

const auto pendulum = discretize(models::Pendulum{}, 0.05, Integrator::RK4);
const X x0(2.8, 0.0);

// The pendulum map, undefined (NaN) for |u| > 3: a model valid only in part of its domain.
struct FragilePendulum {
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    using std::sqrt;
    return pendulum(x, u) + Vector<T, 2>::Constant(T(0) * sqrt(T(9) - u(0) * u(0)));
  }
};

QuadraticCost<double, 2, 1> cost() {
  return QuadraticCost<double, 2, 1>(X(1.0, 0.1).asDiagonal().toDenseMatrix(),
                                     Matrix<double, 1, 1>::Constant(0.05),
                                     100 * Matrix<double, 2, 2>::Identity(), X::Zero());
}

// J of the guess u ≡ 0, rolled out here.
double rollout_cost_of_zero() {
  const auto c = cost();
  const U zero = U::Zero();
  X x = x0;
  double J = 0;
  for (int t = 0; t < N; ++t) {
    J += c.stage(t, x, zero);
    x = pendulum(x, zero);
  }
  return J + c.terminal(x);
}

bool finite_trajectory(const Solver& s) {
  for (const auto& x : s.states())
    if (!x.allFinite()) return false;
  for (const auto& u : s.inputs())
    if (!u.allFinite()) return false;
  return true;
}

// The message of r contains `text` (the name of the wrong argument).
bool names(const Result<IlqrSummary<double>>& r, const char* text) {
  return std::strstr(r.message(), text) != nullptr;
}

}  // namespace

TEST_CASE("Non-finite or malformed input gives InvalidInput naming the argument") {
  Solver solver(N);
  const auto nan_x0 = solver.solve(pendulum, cost(), X(NAN, 0));
  CHECK(nan_x0.status() == Status::InvalidInput);
  CHECK(names(nan_x0, "x0"));
  Solver::Inputs guess(N, U::Zero());
  guess[7](0) = INFINITY;
  const auto inf_guess = solver.solve(pendulum, cost(), x0, guess);
  CHECK(inf_guess.status() == Status::InvalidInput);
  CHECK(names(inf_guess, "u_guess"));
  const auto short_guess = solver.solve(pendulum, cost(), x0, Solver::Inputs(N - 1, U::Zero()));
  CHECK(short_guess.status() == Status::InvalidInput);
  CHECK(names(short_guess, "u_guess"));
  Solver empty(0);
  CHECK(empty.solve(pendulum, cost(), x0).status() == Status::InvalidInput);
  CHECK(empty.policy(0.05).status() == Status::InvalidInput);
  Solver bounded(N);
  CHECK(bounded.set_input_bounds(U(1.0), U(-1.0)).status() == Status::InvalidInput);
  const auto crossed = bounded.solve(pendulum, cost(), x0);
  CHECK(crossed.status() == Status::InvalidInput);
  CHECK(names(crossed, "bound"));
  CHECK(bounded.set_input_bounds(U(NAN), U(1.0)).status() == Status::InvalidInput);
  CHECK(bounded.solve(pendulum, cost(), x0).status() == Status::InvalidInput);
  CHECK(bounded.set_input_bounds(U(-1.0), U(INFINITY)).ok());
  CHECK(bounded.solve(pendulum, cost(), x0).status() != Status::InvalidInput);
  Matrix<double, 2, 2> asym;
  asym << 1, 1, 0, 1;
  const QuadraticCost<double, 2, 1> bad(asym, Matrix<double, 1, 1>::Ones(), asym, X::Zero());
  const auto r = solver.solve(pendulum, bad, x0);
  CHECK(r.status() == Status::InvalidInput);
  CHECK(names(r, "Q must be"));
  CHECK(r->converged_by == ConvergenceTest::None);
}

TEST_CASE("Options out of range give InvalidInput naming the option") {
  const auto check = [](void (*edit)(IlqrOptions<double>&), const char* name) {
    IlqrOptions<double> options;
    edit(options);
    Solver solver(N, options);
    const auto r = solver.solve(pendulum, cost(), x0);
    INFO(name << ": " << r.message());
    CHECK(r.status() == Status::InvalidInput);
    CHECK(names(r, name));
    CHECK(r->converged_by == ConvergenceTest::None);
  };
  check([](IlqrOptions<double>& o) { o.max_iterations = -1; }, "options.max_iterations");
  check([](IlqrOptions<double>& o) { o.cost_tolerance = NAN; }, "options.cost_tolerance");
  check([](IlqrOptions<double>& o) { o.control_tolerance = -1; }, "options.control_tolerance");
  check([](IlqrOptions<double>& o) { o.mu_initial = INFINITY; }, "options.mu_initial");
  check([](IlqrOptions<double>& o) { o.mu_min = 0; }, "options.mu_min");
  check([](IlqrOptions<double>& o) { o.mu_max = 1e-7; }, "options.mu_max");
  check([](IlqrOptions<double>& o) { o.mu_max = INFINITY; }, "options.mu_max");
  check([](IlqrOptions<double>& o) { o.mu_factor = 1; }, "options.mu_factor");
  check([](IlqrOptions<double>& o) { o.line_search_steps = 0; }, "options.line_search_steps");
  check([](IlqrOptions<double>& o) { o.line_search_factor = 1; }, "options.line_search_factor");
  check([](IlqrOptions<double>& o) { o.acceptance_ratio = NAN; }, "options.acceptance_ratio");

  // set_options reports the same at once; the solver works again with valid options.
  Solver solver(N);
  IlqrOptions<double> bad;
  bad.mu_factor = 0.5;
  const Outcome rejected = solver.set_options(bad);
  CHECK(rejected.status() == Status::InvalidInput);
  CHECK(std::strstr(rejected.message(), "options.mu_factor") != nullptr);
  CHECK(solver.solve(pendulum, cost(), x0).status() == Status::InvalidInput);
  CHECK(solver.set_options(IlqrOptions<double>{}).ok());
  CHECK(solver.solve(pendulum, cost(), x0).ok());
}

TEST_CASE("NaN from the dynamics rejects the step, never the trajectory") {
  const FragilePendulum f;
  Solver solver(N);
  // A guess outside the model's domain cannot even be rolled out.
  CHECK(solver.solve(f, cost(), x0, Solver::Inputs(N, U(5.0))).status() ==
        Status::NumericalFailure);
  // From a good guess the solver only ever accepts finite rollouts: the returned trajectory is
  // finite, inside the domain and no worse than the guess.
  const Solver::Inputs zero(N, U::Zero());
  const auto r = solver.solve(f, cost(), x0, zero);
  INFO(r.message());
  CHECK(finite_trajectory(solver));
  for (const auto& u : solver.inputs())
    CHECK(std::abs(u(0)) <= 3.0);
  Solver reference(N);
  REQUIRE(reference.solve(pendulum, cost(), x0, zero).ok());
  double peak = 0;
  for (const auto& u : reference.inputs())
    peak = std::max(peak, std::abs(u(0)));
  CHECK(peak > 3.0);  // the unrestricted optimum leaves the domain, so steps were rejected
  bool rejected = false;
  for (const auto& e : solver.log())
    rejected = rejected || !e.accepted || e.step < 1.0;
  CHECK(rejected);
  CHECK(std::isfinite(r->cost));
  CHECK(r->cost < solver.log().front().cost + 1e-12);
}

TEST_CASE("Stopping rules: the status, and on success the convergence test") {
  IlqrOptions<double> options;
  options.max_iterations = 2;
  Solver capped(N, options);
  const auto r = capped.solve(pendulum, cost(), x0);
  CHECK(r.status() == Status::MaxIterations);
  CHECK(names(r, "max_iterations"));
  CHECK(r->converged_by == ConvergenceTest::None);
  CHECK(r->iterations == 2);
  CHECK(capped.log().size() == 2u);
  CHECK(finite_trajectory(capped));

  options = IlqrOptions<double>{};
  options.cost_tolerance = 1e-2;
  Solver coarse(N, options);
  const auto c = coarse.solve(pendulum, cost(), x0);
  CHECK(c.ok());
  CHECK(std::strcmp(c.message(), "") == 0);
  // A coarse tolerance stops on a small change, actual or predicted, well before the cap.
  CHECK((c->converged_by == ConvergenceTest::CostChange ||
         c->converged_by == ConvergenceTest::ExpectedReduction));
  Solver tight(N);
  const auto t = tight.solve(pendulum, cost(), x0);
  REQUIRE(t.ok());
  CHECK(c->iterations < t->iterations);

  options = IlqrOptions<double>{};
  options.cost_tolerance = 0;
  options.control_tolerance = 1e-6;
  Solver by_control(N, options);
  const auto u = by_control.solve(pendulum, cost(), x0);
  CHECK(u.ok());
  CHECK(u->converged_by == ConvergenceTest::ControlChange);

  // CostChange on its own: with a large regularization the expected-reduction rule cannot fire
  // (it needs μ ≤ mu_min), and the first, heavily damped step changes J by less than the
  // tolerance.
  options = IlqrOptions<double>{};
  options.mu_initial = 1e8;
  options.cost_tolerance = 1e-4;
  Solver damped(N, options);
  const auto d = damped.solve(pendulum, cost(), x0);
  CHECK(d.ok());
  CHECK(d->converged_by == ConvergenceTest::CostChange);
  CHECK(d->iterations == 1);
  REQUIRE(damped.log().size() == 1u);
  CHECK(damped.log().front().regularization > options.mu_min);
  CHECK(damped.log().front().accepted);
  const double J0 = rollout_cost_of_zero();
  CHECK(d->cost < J0);
  CHECK(J0 - d->cost <= 1e-4 * J0);

  // A cost that is concave in u with too small a regularization cap: NotConvex.
  options = IlqrOptions<double>{};
  options.mu_max = 0.5;
  const QuadraticCost<double, 2, 1> concave(Matrix<double, 2, 2>::Zero(),
                                            Matrix<double, 1, 1>::Constant(-1.0),
                                            Matrix<double, 2, 2>::Zero(), X::Zero());
  Solver nc(N, options);
  const auto n = nc.solve(pendulum, concave, x0);
  CHECK(n.status() == Status::NotConvex);
  CHECK(n->converged_by == ConvergenceTest::None);
  CHECK(finite_trajectory(nc));
}

TEST_CASE("Warm start from the previous solution and shift for receding horizon") {
  Solver solver(N);
  const auto first = solver.solve(pendulum, cost(), x0);
  REQUIRE(first.ok());
  const auto again = solver.solve(pendulum, cost(), x0);  // starts from the stored optimum
  REQUIRE(again.ok());
  CHECK(again->iterations == 0);
  CHECK(again->cost == Approx(first->cost).epsilon(1e-12));

  const U u1 = solver.u_bar(1);
  const U last = solver.u_bar(N - 1);
  const X x1 = solver.x_bar(1);
  solver.shift();
  CHECK(solver.u_bar(0) == u1);
  CHECK(solver.u_bar(N - 1) == last);
  CHECK(solver.u_bar(N - 2) == last);
  // Re-solving from the state the plan reached after one step costs few iterations.
  const auto next = solver.solve(pendulum, cost(), x1);
  CHECK(next.ok());
  CHECK(next->iterations < first->iterations);
}
