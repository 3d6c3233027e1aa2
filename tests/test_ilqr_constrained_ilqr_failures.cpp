// ConstrainedIlqr on a double integrator: a terminal equality against the closed-form
// minimum-energy control, the augmented-Lagrangian cost's derivatives against central
// differences, and every failure status the solver documents (InvalidInput with its message,
// Infeasible, NumericalFailure from NaN constraints, MaxIterations), each with a finite
// trajectory kept and never a NaN reported as success.

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <ctrl/ilqr/constrained_ilqr.hpp>
#include <limits>

using namespace ctrl;

namespace {

constexpr int N = 30;
constexpr double dt = 0.1;
using X = Vector<double, 2>;
using U = Vector<double, 1>;
// One stage inequality and two terminal equalities: every constraint set below has these counts,
// so the file compiles one solver.
using Solver = ConstrainedIlqr<double, 2, 1, 1, 0, 0, 2>;
using Cost = QuadraticCost<double, 2, 1>;
const double kNan = std::numeric_limits<double>::quiet_NaN();

// Position and velocity under a force: x⁺ = A x + B u, the exact zero-order hold of p̈ = u.
struct DoubleIntegrator {
  static constexpr int nx = 2;
  static constexpr int nu = 1;
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    Vector<T, 2> next;
    next(0) = x(0) + dt * x(1) + (0.5 * dt * dt) * u(0);
    next(1) = x(1) + dt * u(0);
    return next;
  }
  void jacobians(const X&, const U&, Matrix<double, 2, 2>& A, Matrix<double, 2, 1>& B) const {
    A << 1, dt, 0, 1;
    B << 0.5 * dt * dt, dt;
  }
};

const DoubleIntegrator f;
const X x0(0.0, 0.0);
const X target(1.0, 0.0);

// Minimum energy, ½ Σ u² (Q = Qf = 0, R = 1).
Cost energy() {
  return Cost(Matrix<double, 2, 2>::Zero(), Matrix<double, 1, 1>::Identity(),
              Matrix<double, 2, 2>::Zero(), X::Zero());
}

// Rest at `target` at the end (x_N − target = 0), and a force limit u ≤ limit at every stage.
struct ReachTarget {
  double limit = 100.0;
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>&, const Vector<T, 1>& u) const {
    return Vector<T, 1>(u(0) - limit);
  }
  template <class T>
  Vector<T, 2> terminal_equality(const Vector<T, 2>& x) const {
    return x - target.cast<T>();
  }
};

// The closed form: with the reachability Gramian W = Σ_k A^k B Bᵀ A^kᵀ and e = target − A^N x0,
// the minimum-energy inputs are u_t = Bᵀ A^{N−1−t}ᵀ W⁻¹ e, the cost ½ eᵀW⁻¹e, and the multiplier
// of x_N − target = 0 is ν = −W⁻¹e (stationarity of ½|U|² + νᵀ(x_N − target)).
struct ClosedForm {
  double cost;
  X nu;
  Solver::Inputs u;
};

ClosedForm minimum_energy() {
  Matrix<double, 2, 2> A, W = Matrix<double, 2, 2>::Zero(), Ak = Matrix<double, 2, 2>::Identity();
  Matrix<double, 2, 1> B;
  f.jacobians(x0, U::Zero(), A, B);
  std::vector<Matrix<double, 2, 1>> columns(N);  // A^{N−1−t} B
  for (int k = 0; k < N; ++k) {
    columns[N - 1 - k] = Ak * B;
    W += Ak * B * B.transpose() * Ak.transpose();
    Ak = A * Ak;
  }
  const X e = target - Ak * x0;
  const double det = W(0, 0) * W(1, 1) - W(0, 1) * W(1, 0);
  const X y = X(W(1, 1) * e(0) - W(0, 1) * e(1), W(0, 0) * e(1) - W(1, 0) * e(0)) / det;  // W⁻¹e
  ClosedForm c;
  c.cost = 0.5 * e.dot(y);
  c.nu = -y;
  for (int t = 0; t < N; ++t)
    c.u.push_back(columns[t].transpose() * y);
  return c;
}

// A nonlinear inequality, active, and the two terminal equalities with nonzero multipliers.
struct Curved {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    return Vector<T, 1>(x(0) * x(0) + x(1) * u(0) - 0.1);
  }
  template <class T>
  Vector<T, 2> terminal_equality(const Vector<T, 2>& x) const {
    return Vector<T, 2>(x(0) * x(1) - 0.2, x(1) - 0.5);
  }
};

// An inequality that is NaN everywhere.
struct NanValue : ReachTarget {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>&, const Vector<T, 1>&) const {
    return Vector<T, 1>(T(kNan));
  }
};

// A distance sqrt(p² + v²) ≤ 2: finite, but its derivative at the origin (x0) is NaN.
struct NanJacobian : ReachTarget {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>& x, const Vector<T, 1>&) const {
    using std::sqrt;
    return Vector<T, 1>(sqrt(x(0) * x(0) + x(1) * x(1)) - 2.0);
  }
};

// A force limit that is NaN away from the solution (u > 5).
struct NanFarAway : ReachTarget {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>&, const Vector<T, 1>& u) const {
    return Vector<T, 1>(u(0) > 5.0 ? T(kNan) : T(u(0) - 100.0));
  }
};

bool all_finite(const Solver& s) {
  for (const auto& x : s.states())
    if (!x.allFinite()) return false;
  for (const auto& u : s.inputs())
    if (!u.allFinite()) return false;
  return true;
}

}  // namespace

TEST_CASE("A terminal equality gives the closed-form minimum-energy control and its multiplier") {
  const ClosedForm exact = minimum_energy();
  Solver solver(N);
  const auto r = solver.solve(f, energy(), ReachTarget{}, x0, Solver::Inputs(N, U::Zero()));
  INFO(to_string(r.status()) << " " << r.message() << ": " << r->outer_iterations << " outer, "
                             << r->iterations << " inner iterations, cost " << r->cost
                             << " (closed form " << exact.cost << "), violation " << r->violation);
  REQUIRE(r.ok());
  CHECK(r->cost == Approx(exact.cost).epsilon(1e-7));
  CHECK(r->violation <= solver.options().constraint_tolerance);
  CHECK((solver.x_bar(N) - target).cwiseAbs().maxCoeff() <= 1e-8);
  double du = 0;
  for (int t = 0; t < N; ++t)
    du = std::max(du, std::abs(solver.u_bar(t)(0) - exact.u[t](0)));
  CHECK(du < 1e-6);
  const X nu = solver.multipliers().terminal_equality;
  INFO("nu " << nu.transpose() << ", closed form " << exact.nu.transpose());
  CHECK((nu - exact.nu).norm() <= 1e-5 * exact.nu.norm());
  // The force limit (100) is far from the optimum (|u| < 2): its multipliers stay 0.
  for (const auto& l : solver.multipliers().inequality)
    CHECK(l(0) == 0.0);
}

TEST_CASE(
    "The augmented-Lagrangian cost has the gradient of its value and a Gauss-Newton Hessian") {
  const Curved curved;
  const Cost cost(Vector<double, 2>(1.0, 2.0).asDiagonal().toDenseMatrix(),
                  Matrix<double, 1, 1>::Constant(0.5), Matrix<double, 2, 2>::Identity(), target);
  Solver::Multipliers m(N);
  m.inequality[3](0) = 0.7;
  m.terminal_equality = X(0.3, -1.1);
  const double rho = 2.5;
  const AugmentedLagrangianCost<double, 2, 1, 1, 0, 0, 2, Cost> al(cost, curved, m, rho);
  const X x(0.4, -0.3);
  const U u(0.8);
  StageCostExpansion<double, 2, 1> e;
  al.stage_expansion(3, x, u, e);
  // ψ of the active inequality by hand: c = 0.16 − 0.24 − 0.1 = −0.18, λ + ρc = 0.25 > 0.
  const double c = -0.18;
  CHECK(e.value == Approx(cost.stage(3, x, u) + 0.7 * c + 0.5 * rho * c * c).epsilon(1e-14));
  CHECK(al.stage(3, x, u) == Approx(e.value).epsilon(1e-14));
  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    X xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    CHECK(e.q(i) == Approx((al.stage(3, xp, u) - al.stage(3, xm, u)) / (2 * h)).epsilon(1e-8));
  }
  CHECK(
      e.r(0) ==
      Approx((al.stage(3, x, U(u(0) + h)) - al.stage(3, x, U(u(0) - h))) / (2 * h)).epsilon(1e-8));
  // Gauss–Newton: the cost's Hessian diag(1, 2, 0.5) over z = (x, u) plus ρ CᵀC with
  // C = ∂c/∂z = (2x₀, u, x₁), entry by entry.
  const double C[3] = {2 * x(0), u(0), x(1)};
  const double diagonal[3] = {1.0, 2.0, 0.5};
  double gn_error = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double got = i < 2 && j < 2 ? e.Q(i, j)
                         : i < 2        ? e.S(i, 0)
                         : j < 2        ? e.S(j, 0)
                                        : e.R(0, 0);
      gn_error =
          std::max(gn_error, std::abs(got - ((i == j ? diagonal[i] : 0.0) + rho * C[i] * C[j])));
    }
  CHECK(gn_error < 1e-14);
  // Inactive (λ + ρc ≤ 0 at another stage with λ = 0): only the cost, and the constant −λ²/2ρ = 0.
  StageCostExpansion<double, 2, 1> inactive;
  al.stage_expansion(4, x, u, inactive);
  CHECK(inactive.value == cost.stage(4, x, u));
  CHECK(inactive.R(0, 0) == 0.5);

  TerminalCostExpansion<double, 2> t;
  al.terminal_expansion(x, t);
  CHECK(al.terminal(x) == Approx(t.value).epsilon(1e-14));
  for (int i = 0; i < 2; ++i) {
    X xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    CHECK(t.q(i) == Approx((al.terminal(xp) - al.terminal(xm)) / (2 * h)).epsilon(1e-8));
  }
  // Qf + ρ DᵀD with D = ∂d/∂x = [[x₁, x₀], [0, 1]].
  const double D[2][2] = {{x(1), x(0)}, {0.0, 1.0}};
  double terminal_error = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      terminal_error = std::max(
          terminal_error, std::abs(t.Q(i, j) - ((i == j ? 1.0 : 0.0) +
                                                rho * (D[0][i] * D[0][j] + D[1][i] * D[1][j]))));
  CHECK(terminal_error < 1e-14);
}

TEST_CASE("Bad input is InvalidInput with a message naming it") {
  const auto cost = energy();
  const Solver::Inputs guess(N, U::Zero());
  const auto expect = [](const Result<ConstrainedIlqrSummary<double>>& r, const char* message) {
    INFO(r.message());
    CHECK(r.status() == Status::InvalidInput);
    CHECK(std::strstr(r.message(), message) != nullptr);
  };
  {
    Solver solver(N);
    expect(solver.solve(f, cost, ReachTarget{}, X(kNan, 0), guess), "x0");
    expect(solver.solve(f, cost, ReachTarget{}, x0, Solver::Inputs(N - 1, U::Zero())), "u_guess");
    expect(solver.solve(f, cost, ReachTarget{}, x0, Solver::Inputs(N, U(kNan))), "u_guess");
    CHECK(solver.set_input_bounds(U(1), U(-1)).status() == Status::InvalidInput);
    expect(solver.solve(f, cost, ReachTarget{}, x0, guess), "bound");
  }
  {
    Solver solver(0);
    expect(solver.solve(f, cost, ReachTarget{}, x0, Solver::Inputs{}), "horizon");
  }
  {
    Solver solver(N);
    solver.multipliers().inequality[2](0) = -1;
    expect(solver.solve(f, cost, ReachTarget{}, x0, guess), "inequality multipliers");
    solver.multipliers().set_zero();
    solver.multipliers().terminal_equality(1) = kNan;
    expect(solver.solve(f, cost, ReachTarget{}, x0, guess), "equality multipliers");
    solver.multipliers().set_zero();
    solver.multipliers().inequality.pop_back();
    expect(solver.solve(f, cost, ReachTarget{}, x0, guess), "multipliers must hold N");
  }
  {
    const Cost asymmetric((Matrix<double, 2, 2>() << 1, 2, 0, 1).finished(),
                          Matrix<double, 1, 1>::Identity(), Matrix<double, 2, 2>::Zero(), target);
    Solver solver(N);
    expect(solver.solve(f, asymmetric, ReachTarget{}, x0, guess), "Q");
  }
  struct Case {
    void (*set)(ConstrainedIlqrOptions<double>&);
    const char* name;
  };
  const Case cases[] = {
      {[](auto& o) { o.max_outer_iterations = 0; }, "options.max_outer_iterations"},
      {[](auto& o) { o.constraint_tolerance = -1; }, "options.constraint_tolerance"},
      {[](auto& o) { o.constraint_tolerance = kNan; }, "options.constraint_tolerance"},
      {[](auto& o) { o.penalty_initial = 0; }, "options.penalty_initial"},
      {[](auto& o) { o.penalty_factor = 1; }, "options.penalty_factor"},
      {[](auto& o) { o.penalty_max = 0.5; }, "options.penalty_max"},
      {[](auto& o) { o.penalty_max = std::numeric_limits<double>::infinity(); },
       "options.penalty_max"},
      {[](auto& o) { o.multiplier_max = 0; }, "options.multiplier_max"},
      {[](auto& o) { o.violation_ratio = 1.5; }, "options.violation_ratio"},
      {[](auto& o) { o.infeasibility_ratio = 0; }, "options.infeasibility_ratio"},
      {[](auto& o) { o.inner.mu_factor = 1; }, "options.mu_factor"},
  };
  for (const Case& c : cases) {
    ConstrainedIlqrOptions<double> options;
    c.set(options);
    Solver solver(N, options);
    expect(solver.solve(f, cost, ReachTarget{}, x0, guess), c.name);
    Solver later(N);
    CHECK(later.set_options(options).status() == Status::InvalidInput);
  }
}

TEST_CASE("Unreachable constraints are Infeasible, with the least-violating trajectory kept") {
  const auto cost = energy();
  const Solver::Inputs guess(N, U::Zero());
  SECTION("the force limit u <= 0.05 cannot bring the mass to rest at 1 in 3 s") {
    ReachTarget weak;
    weak.limit = 0.05;
    Solver solver(N);
    const auto r = solver.solve(f, cost, weak, x0, guess);
    INFO(r.message() << " after " << r->outer_iterations << " outer iterations, violation "
                     << r->violation);
    CHECK(r.status() == Status::Infeasible);
    CHECK(r->converged_by == ConvergenceTest::None);
    CHECK(all_finite(solver));
    CHECK(std::isfinite(r->cost));
    CHECK(r->violation > 0.01);
    // The kept trajectory is the outer iterate of least violation.
    double least = std::numeric_limits<double>::infinity();
    for (const auto& e : solver.log())
      least = std::min(least, e.violation);
    CHECK(r->violation == least);
    CHECK(Solver::max_violation(weak, solver.states(), solver.inputs()) == r->violation);
    CHECK(solver.log().back().penalty == solver.options().penalty_max);
  }
  SECTION("a terminal equality on the box-limited force that cannot reach it") {
    Solver solver(N);
    REQUIRE(solver.set_input_bounds(U(-0.1), U(0.1)).ok());
    const auto r = solver.solve(f, cost, ReachTarget{}, x0, guess);
    INFO(r.message());
    CHECK(r.status() == Status::Infeasible);
    CHECK(all_finite(solver));
    for (int t = 0; t < N; ++t)
      CHECK(std::abs(solver.u_bar(t)(0)) <= 0.1);
  }
}

TEST_CASE("NaN constraints are NumericalFailure, never success") {
  const auto cost = energy();
  const Solver::Inputs guess(N, U::Zero());
  Solver solver(N);
  const auto a = solver.solve(f, cost, NanValue{}, x0, guess);
  INFO(a.message());
  CHECK(a.status() == Status::NumericalFailure);
  CHECK(std::strlen(a.message()) > 0);
  const auto b = solver.solve(f, cost, NanJacobian{}, x0, guess);
  INFO(b.message());
  CHECK(b.status() == Status::NumericalFailure);
  CHECK(std::strstr(b.message(), "not finite") != nullptr);
  CHECK(all_finite(solver));

  // NaN only away from the solution (u > 5): those trial steps are rejected and the solve
  // converges.
  const auto c = solver.solve(f, cost, NanFarAway{}, x0, guess);
  INFO(c.message());
  CHECK(c.ok());
  CHECK(c->cost == Approx(minimum_energy().cost).epsilon(1e-7));
}

TEST_CASE("The outer iteration cap is MaxIterations with a finite trajectory") {
  ConstrainedIlqrOptions<double> options;
  options.max_outer_iterations = 2;
  Solver solver(N, options);
  const auto r = solver.solve(f, energy(), ReachTarget{}, x0, Solver::Inputs(N, U::Zero()));
  CHECK(r.status() == Status::MaxIterations);
  CHECK(r->converged_by == ConvergenceTest::None);
  CHECK(r->outer_iterations == 2);
  REQUIRE(solver.log().size() == 2);
  CHECK(r->violation > solver.options().constraint_tolerance);
  CHECK(r->violation == std::min(solver.log()[0].violation, solver.log()[1].violation));
  CHECK(all_finite(solver));
  // Continuing from the stored inputs and multipliers (warm start) converges.
  REQUIRE(solver.set_options(ConstrainedIlqrOptions<double>{}).ok());
  const auto more = solver.solve(f, energy(), ReachTarget{}, x0);
  CHECK(more.ok());
  CHECK(more->cost == Approx(minimum_energy().cost).epsilon(1e-7));
}
