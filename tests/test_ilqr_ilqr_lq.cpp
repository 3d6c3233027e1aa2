#include <catch2/catch.hpp>
#include <ctrl/ilqr/ilqr.hpp>

#include "support/allocation_counter.hpp"
#include "support/lqr_reference.hpp"

using namespace ctrl;
using ctrl_test::mul;
using ctrl_test::tr;

namespace {

// x⁺ = A x + B u: a lightly unstable system with 3 states and 3 inputs (as many inputs as states:
// every matrix of the solver then has one type, which makes this file much cheaper to compile).
struct LinearMap {
  Matrix<double, 3, 3> A;
  Matrix<double, 3, 3> B;
  template <class T>
  Vector<T, 3> operator()(const Vector<T, 3>& x, const Vector<T, 3>& u) const {
    return A.cast<T>() * x + B.cast<T>() * u;
  }
};

// The same map with its exact Jacobians as a member, which the solver uses instead of AutoDiff.
struct LinearMapWithJacobians : LinearMap {
  mutable int calls = 0;
  void jacobians(const Vector<double, 3>&, const Vector<double, 3>&, Matrix<double, 3, 3>& Ja,
                 Matrix<double, 3, 3>& Jb) const {
    ++calls;
    Ja = A;
    Jb = B;
  }
};

LinearMap make_map() {
  LinearMap f;
  f.A << 1.02, 0.1, 0, -0.05, 0.98, 0.1, 0.01, 0, 1.01;
  f.B << 0, 0.1, 0, 0.1, 0, 0.02, 0.05, 0.02, 0.1;
  return f;
}

}  // namespace

TEST_CASE("On a linear model with a quadratic cost iLQR converges in one iteration to LQR") {
  constexpr int N = 30;
  const LinearMap f = make_map();
  Matrix<double, 3, 3> Q;
  Q << 2, 0.3, 0, 0.3, 1, 0.1, 0, 0.1, 0.5;
  Matrix<double, 3, 3> R;
  R << 0.2, 0.05, 0, 0.05, 0.1, 0.02, 0, 0.02, 0.3;
  const Matrix<double, 3, 3> Qf = 20 * Matrix<double, 3, 3>::Identity();
  const Vector<double, 3> goal(1, -0.5, 0.25);
  const QuadraticCost<double, 3, 3> cost(Q, R, Qf, goal);
  const Vector<double, 3> x0(-1, 2, 0.5);

  // Independent reference: the same problem condensed into one QP in U = (u_0..u_{N−1}),
  // X = Φ x0 + Γ U, minimized by one solve of its normal equations (the plain Gaussian
  // elimination of lqr_reference.hpp), all on run-time sizes.
  const Eigen::MatrixXd A = f.A;
  Eigen::MatrixXd Phi(3 * (N + 1), 3), Gamma = Eigen::MatrixXd::Zero(3 * (N + 1), 3 * N);
  Phi.topRows(3).setIdentity();
  for (int t = 0; t < N; ++t) {
    Phi.middleRows(3 * (t + 1), 3) = mul(A, Phi.middleRows(3 * t, 3));
    Gamma.middleRows(3 * (t + 1), 3) = mul(A, Gamma.middleRows(3 * t, 3));
    Gamma.block(3 * (t + 1), 3 * t, 3, 3) = f.B;
  }
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(3 * (N + 1), 3 * (N + 1));
  Eigen::VectorXd ref(3 * (N + 1));
  for (int t = 0; t <= N; ++t) {
    W.block(3 * t, 3 * t, 3, 3) = t < N ? Q : Qf;
    ref.segment(3 * t, 3) = goal;
  }
  Eigen::MatrixXd Rbar = Eigen::MatrixXd::Zero(3 * N, 3 * N);
  for (int t = 0; t < N; ++t)
    Rbar.block(3 * t, 3 * t, 3, 3) = R;
  const Eigen::MatrixXd GtW = mul(tr(Gamma), W);
  const Eigen::MatrixXd H = mul(GtW, Gamma) + Rbar;
  const Eigen::MatrixXd x0d = x0;
  const Eigen::MatrixXd g = mul(GtW, mul(Phi, x0d) - ref);
  // The optimal U is affine in x0, U = −H⁻¹(ΓᵀWΦ x0 + …): its first block row is −K_0.
  Eigen::MatrixXd rhs(3 * N, 4);
  rhs << -g, -mul(GtW, Phi);
  const Eigen::MatrixXd solved = ctrl_test::solve_dense(H, rhs);
  const Eigen::VectorXd U = solved.col(0);
  const Eigen::MatrixXd dU_dx0 = solved.rightCols(3);
  const Eigen::VectorXd Xs = mul(Phi, x0d) + mul(Gamma, U);
  const Eigen::VectorXd dX = Xs - ref;
  const double J_ref = 0.5 * dX.dot(mul(W, dX).col(0)) + 0.5 * U.dot(mul(Rbar, U).col(0));

  for (const bool ddp : {false, true}) {
    IlqrOptions<double> options;
    options.second_order = ddp;
    Ilqr<double, 3, 3> solver(N, options);
    const auto result = solver.solve(f, cost, x0);
    REQUIRE(result.ok());
    CHECK(result->iterations == 1);
    CHECK(result->converged_by == ConvergenceTest::ExpectedReduction);
    CHECK(result->cost == Approx(J_ref).epsilon(1e-12));
    double du = 0;
    for (int t = 0; t < N; ++t)
      du = std::max(du, (solver.u_bar(t) - U.segment(3 * t, 3)).norm());
    CHECK(du < 1e-10);
    CHECK((solver.x_bar(N) - Xs.tail(3)).norm() < 1e-10);
    CHECK((solver.K(0) + dU_dx0.topRows(3)).norm() < 1e-10);
    CHECK(solver.k(0).norm() < 1e-10);  // at the optimum no feedforward correction is left
  }
}

TEST_CASE("A solve with fixed sizes allocates nothing") {
  constexpr int N = 20;
  const LinearMap f = make_map();
  const QuadraticCost<double, 3, 3> cost(
      Matrix<double, 3, 3>::Identity(), Matrix<double, 3, 3>::Identity(),
      Matrix<double, 3, 3>::Identity(), Vector<double, 3>::Ones());
  Ilqr<double, 3, 3> solver(N);
  REQUIRE(
      solver.set_input_bounds(Vector<double, 3>::Constant(-0.5), Vector<double, 3>::Constant(0.5))
          .ok());
  const Ilqr<double, 3, 3>::Inputs guess(N, Vector<double, 3>::Zero());
  const Vector<double, 3> x0(0, 0, 0);
  bool ok = false;
  const long allocations =
      ctrl_test::count_allocations([&] { ok = solver.solve(f, cost, x0, guess).ok(); });
  CHECK(ok);
  CHECK(allocations == 0);
}

TEST_CASE("A map's own Jacobians replace AutoDiff and give the same solve") {
  constexpr int N = 15;
  LinearMapWithJacobians g;
  static_cast<LinearMap&>(g) = make_map();
  const QuadraticCost<double, 3, 3> cost(
      Matrix<double, 3, 3>::Identity(), 0.1 * Matrix<double, 3, 3>::Identity(),
      10 * Matrix<double, 3, 3>::Identity(), Vector<double, 3>(1, 0, -1));
  const Vector<double, 3> x0(0.5, -0.5, 0);
  Ilqr<double, 3, 3> by_autodiff(N), by_member(N);
  const auto a = by_autodiff.solve(static_cast<const LinearMap&>(g), cost, x0);
  const auto b = by_member.solve(g, cost, x0);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(g.calls >= N);  // one call per stage and expansion
  CHECK(b->cost == Approx(a->cost).epsilon(1e-14));
  for (int t = 0; t < N; ++t)
    CHECK((by_member.K(t) - by_autodiff.K(t)).norm() < 1e-12);
}
