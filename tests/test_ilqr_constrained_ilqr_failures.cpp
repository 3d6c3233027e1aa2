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
// One constraint of each kind, two terminal equalities: every constraint set below has these
// counts, so that the file compiles one solver.
using Solver = ConstrainedIlqr<double, 2, 1, 1, 1, 1, 2>;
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

// The kinds a constraint set below does not need, always satisfied: the equality 0 = 0 and the
// terminal inequality −1 ≤ 0.
struct Unused {
  template <class T>
  Vector<T, 1> equality(Index, const Vector<T, 2>&, const Vector<T, 1>&) const {
    return Vector<T, 1>(T(0));
  }
  template <class T>
  Vector<T, 1> terminal_inequality(const Vector<T, 2>&) const {
    return Vector<T, 1>(T(-1));
  }
};

// Rest at `target` at the end (x_N − target = 0), and a force limit u ≤ limit at every stage.
struct ReachTarget : Unused {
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

// The closed form through the waypoint: the three equalities v_10 = 0.5, v_N = 0, p_N = 0.8 are
// linear in U, G U = e with rows g_k of G; the minimum-norm U = Gᵀw, w = (GGᵀ)⁻¹e, and
// J = ½|U|² + ½·100·(0.8 − 1)². Stationarity of the Lagrangian, U + 100 (p_N − 1) g_p + Gᵀy = 0,
// gives the multipliers y = −w + (0, 0, 20): ν_10 = −w_1, ν_N = −w_2, and λ_N = 20 − w_3 ≥ 0.
struct WaypointClosedForm {
  double cost;
  double nu_10, nu_N, lambda_N;
  Solver::Inputs u;
};

double det3(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

WaypointClosedForm waypoint() {
  double g[3][N];
  for (int t = 0; t < N; ++t) {
    g[0][t] = t < 10 ? dt : 0.0;              // ∂v_10/∂u_t
    g[1][t] = dt;                             // ∂v_N/∂u_t
    g[2][t] = (0.5 + (N - 1 - t)) * dt * dt;  // ∂p_N/∂u_t
  }
  double M[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      M[i][j] = 0;
      for (int t = 0; t < N; ++t)
        M[i][j] += g[i][t] * g[j][t];
    }
  const double e[3] = {0.5, 0.0, 0.8};
  double w[3];
  for (int k = 0; k < 3; ++k) {  // Cramer's rule
    double Mk[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        Mk[i][j] = j == k ? e[i] : M[i][j];
    w[k] = det3(Mk) / det3(M);
  }
  WaypointClosedForm c;
  double energy = 0;
  for (int t = 0; t < N; ++t) {
    c.u.push_back(U(w[0] * g[0][t] + w[1] * g[1][t] + w[2] * g[2][t]));
    energy += c.u.back()(0) * c.u.back()(0);
  }
  c.cost = 0.5 * energy + 0.5 * 100 * 0.04;
  c.nu_10 = -w[0];
  c.nu_N = -w[1];
  c.lambda_N = 20 - w[2];
  return c;
}

// Every kind, nonlinear: a stage inequality and equality, a terminal inequality and two
// terminal equalities.
struct Curved {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    return Vector<T, 1>(x(0) * x(0) + x(1) * u(0) - 0.1);
  }
  template <class T>
  Vector<T, 1> equality(Index, const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    return Vector<T, 1>(x(0) * u(0) + x(1) - 0.2);
  }
  template <class T>
  Vector<T, 1> terminal_inequality(const Vector<T, 2>& x) const {
    return Vector<T, 1>(x(0) * x(0) + x(1) - 0.1);
  }
  template <class T>
  Vector<T, 2> terminal_equality(const Vector<T, 2>& x) const {
    return Vector<T, 2>(x(0) * x(1) - 0.2, x(1) - 0.5);
  }
};

// Minimum energy through a waypoint: v = 0.5 at stage 10 (a stage equality, 0 = 0 at the other
// stages), rest at the end (v_N = 0; the second terminal equality is 0 = 0), and p_N ≤ 0.8, which
// binds under the terminal cost ½·100 (p_N − 1)² of `toward_one`.
struct Waypoint {
  template <class T>
  Vector<T, 1> inequality(Index, const Vector<T, 2>&, const Vector<T, 1>& u) const {
    return Vector<T, 1>(u(0) - 100.0);
  }
  template <class T>
  Vector<T, 1> equality(Index t, const Vector<T, 2>& x, const Vector<T, 1>&) const {
    return Vector<T, 1>(t == 10 ? T(x(1) - 0.5) : T(0));
  }
  template <class T>
  Vector<T, 1> terminal_inequality(const Vector<T, 2>& x) const {
    return Vector<T, 1>(x(0) - 0.8);
  }
  template <class T>
  Vector<T, 2> terminal_equality(const Vector<T, 2>& x) const {
    return Vector<T, 2>(x(1), T(0));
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

TEST_CASE("A stage equality and a binding terminal inequality give the closed-form waypoint") {
  const WaypointClosedForm exact = waypoint();
  REQUIRE(exact.lambda_N > 0);  // the terminal inequality binds
  const Cost toward_one(Matrix<double, 2, 2>::Zero(), Matrix<double, 1, 1>::Identity(),
                        X(100, 0).asDiagonal().toDenseMatrix(), target);
  Solver solver(N);
  const auto r = solver.solve(f, toward_one, Waypoint{}, x0, Solver::Inputs(N, U::Zero()));
  INFO(to_string(r.status()) << " " << r.message() << ": " << r->outer_iterations << " outer, "
                             << r->iterations << " inner iterations, cost " << r->cost
                             << " (closed form " << exact.cost << "), violation " << r->violation);
  REQUIRE(r.ok());
  CHECK(r->cost == Approx(exact.cost).epsilon(1e-7));
  CHECK(std::abs(solver.x_bar(10)(1) - 0.5) <= 1e-8);
  CHECK(std::abs(solver.x_bar(N)(0) - 0.8) <= 1e-7);  // on the bound, from the feasible side
  double du = 0;
  for (int t = 0; t < N; ++t)
    du = std::max(du, std::abs(solver.u_bar(t)(0) - exact.u[t](0)));
  CHECK(du < 1e-6);
  const auto& m = solver.multipliers();
  INFO("nu_10 " << m.equality[10](0) << " (" << exact.nu_10 << "), nu_N " << m.terminal_equality(0)
                << " (" << exact.nu_N << "), lambda_N " << m.terminal_inequality(0) << " ("
                << exact.lambda_N << ")");
  CHECK(m.equality[10](0) == Approx(exact.nu_10).epsilon(1e-5));
  CHECK(m.terminal_equality(0) == Approx(exact.nu_N).epsilon(1e-5));
  CHECK(m.terminal_inequality(0) == Approx(exact.lambda_N).epsilon(1e-5));
  CHECK(m.equality[9](0) == 0.0);  // 0 = 0 elsewhere: no multiplier
}

TEST_CASE(
    "The augmented-Lagrangian cost has the gradient of its value and a Gauss-Newton Hessian") {
  const Curved curved;
  const Cost cost(Vector<double, 2>(1.0, 2.0).asDiagonal().toDenseMatrix(),
                  Matrix<double, 1, 1>::Constant(0.5), Matrix<double, 2, 2>::Identity(), target);
  Solver::Multipliers m(N);
  m.inequality[3](0) = 0.7;
  m.equality[3](0) = -0.4;
  m.terminal_inequality(0) = 0.9;
  m.terminal_equality = X(0.3, -1.1);
  const double rho = 2.5;
  const AugmentedLagrangianCost<double, 2, 1, 1, 1, 1, 2, Cost> al(cost, curved, m, rho);
  const X x(0.4, -0.3);
  const U u(0.8);
  const double h = 1e-6;
  // Value, gradient (against central differences of the value) and Hessian (against the cost's
  // diag(Q, R) plus ρ Σ C_k C_kᵀ over z = (x, u), entry by entry) of the stage terms.
  const auto check_stage = [&](Index t, double expected_terms, const double(*C)[3], int active) {
    StageCostExpansion<double, 2, 1> e;
    al.stage_expansion(t, x, u, e);
    CHECK(e.value == Approx(cost.stage(t, x, u) + expected_terms).epsilon(1e-14));
    CHECK(al.stage(t, x, u) == Approx(e.value).epsilon(1e-14));
    for (int i = 0; i < 2; ++i) {
      X xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      CHECK(e.q(i) == Approx((al.stage(t, xp, u) - al.stage(t, xm, u)) / (2 * h)).epsilon(1e-8));
    }
    CHECK(e.r(0) == Approx((al.stage(t, x, U(u(0) + h)) - al.stage(t, x, U(u(0) - h))) / (2 * h))
                        .epsilon(1e-8));
    const double diagonal[3] = {1.0, 2.0, 0.5};
    double error = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double got = i < 2 && j < 2 ? e.Q(i, j)
                           : i < 2        ? e.S(i, 0)
                           : j < 2        ? e.S(j, 0)
                                          : e.R(0, 0);
        double want = i == j ? diagonal[i] : 0.0;
        for (int k = 0; k < active; ++k)
          want += rho * C[k][i] * C[k][j];
        error = std::max(error, std::abs(got - want));
      }
    CHECK(error < 1e-14);
  };
  // Stage 3: the inequality c = 0.16 − 0.24 − 0.1 = −0.18 with λ + ρc = 0.25 > 0 is active,
  // ψ = λc + ½ρc²; the equality d = 0.32 − 0.3 − 0.2 = −0.18 adds νd + ½ρd². Their gradients
  // over (x₀, x₁, u) are (2x₀, u, x₁) and (u, 1, x₀).
  const double both[2][3] = {{2 * x(0), u(0), x(1)}, {u(0), 1.0, x(0)}};
  check_stage(3, 0.7 * -0.18 + 0.5 * rho * 0.0324 + -0.4 * -0.18 + 0.5 * rho * 0.0324, both, 2);
  // Stage 4 (zero multipliers): λ + ρc = −0.45 ≤ 0, so the inequality is inactive (ψ = −λ²/2ρ =
  // 0, no Hessian term); the equality still adds ½ρd².
  const double equality_only[1][3] = {{u(0), 1.0, x(0)}};
  check_stage(4, 0.5 * rho * 0.0324, equality_only, 1);

  // Terminal: c_N = 0.16 − 0.3 − 0.1 = −0.24 with λ_N + ρc_N = 0.3 > 0 (active), and
  // d_N = (−0.12 − 0.2, −0.3 − 0.5) = (−0.32, −0.8); gradients (2x₀, 1), (x₁, x₀), (0, 1).
  TerminalCostExpansion<double, 2> t;
  al.terminal_expansion(x, t);
  const double terms = 0.9 * -0.24 + 0.5 * rho * 0.0576 + 0.3 * -0.32 + 0.5 * rho * 0.1024 +
                       -1.1 * -0.8 + 0.5 * rho * 0.64;
  CHECK(t.value == Approx(cost.terminal(x) + terms).epsilon(1e-14));
  CHECK(al.terminal(x) == Approx(t.value).epsilon(1e-14));
  for (int i = 0; i < 2; ++i) {
    X xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    CHECK(t.q(i) == Approx((al.terminal(xp) - al.terminal(xm)) / (2 * h)).epsilon(1e-8));
  }
  const double D[3][2] = {{2 * x(0), 1.0}, {x(1), x(0)}, {0.0, 1.0}};
  double terminal_error = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      double want = i == j ? 1.0 : 0.0;
      for (int k = 0; k < 3; ++k)
        want += rho * D[k][i] * D[k][j];
      terminal_error = std::max(terminal_error, std::abs(t.Q(i, j) - want));
    }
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
      {[](auto& o) { o.time_limit = -1; }, "options.time_limit"},
      {[](auto& o) { o.time_limit = kNan; }, "options.time_limit"},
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
  CHECK(std::strstr(a.message(), "constraint is not finite") != nullptr);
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

TEST_CASE("A spent time budget is TimeLimit with a finite trajectory") {
  ConstrainedIlqrOptions<double> options;
  options.time_limit = 1e-9;  // spent by the first outer iteration, which always runs
  Solver solver(N, options);
  const auto r = solver.solve(f, energy(), ReachTarget{}, x0, Solver::Inputs(N, U::Zero()));
  CHECK(r.status() == Status::TimeLimit);
  CHECK(r->converged_by == ConvergenceTest::None);
  CHECK(r->outer_iterations == 1);
  CHECK(solver.log().size() == 1);
  CHECK(all_finite(solver));
  // A budget that is not spent changes nothing.
  options.time_limit = 60;
  REQUIRE(solver.set_options(options).ok());
  const auto timed = solver.solve(f, energy(), ReachTarget{}, x0, Solver::Inputs(N, U::Zero()));
  CHECK(timed.ok());
  CHECK(timed->cost == Approx(minimum_energy().cost).epsilon(1e-7));
}

TEST_CASE("A feasible problem with a low penalty cap is MaxIterations, not Infeasible") {
  // At ρ ≤ 10 the inner solve's cost tolerance cannot resolve violations down to 1.5e-8, and at
  // ρ = 1 the violation rises between some outer iterations; neither is infeasibility, and the
  // multipliers stay bounded (near the closed form's |ν| = 6.7).
  for (const double cap : {1.0, 10.0}) {
    ConstrainedIlqrOptions<double> options;
    options.penalty_max = cap;
    Solver solver(N, options);
    const auto r = solver.solve(f, energy(), ReachTarget{}, x0, Solver::Inputs(N, U::Zero()));
    INFO("cap " << cap << ": " << r.message() << ", violation " << r->violation);
    CHECK(r.status() == Status::MaxIterations);
    CHECK(r->violation < 0.1);
    CHECK(solver.log().back().multiplier < 10);
    CHECK(all_finite(solver));
  }
}
