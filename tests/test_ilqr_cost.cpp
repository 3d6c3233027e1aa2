#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/cost.hpp>
#include <string>

#include "support/allocation_counter.hpp"

using namespace ctrl;
using X = Vector<double, 3>;
using U = Vector<double, 2>;

namespace {

// g(x, u) = sin(x0) u0² + exp(x1 u1) + x2³, h(x) = x0² x1 + cos(x2): derivatives by hand.
struct Smooth {
  template <class T>
  T operator()(Index, const Vector<T, 3>& x, const Vector<T, 2>& u) const {
    using std::exp;
    using std::sin;
    return sin(x(0)) * u(0) * u(0) + exp(x(1) * u(1)) + x(2) * x(2) * x(2);
  }
};
struct SmoothTerminal {
  template <class T>
  T operator()(const Vector<T, 3>& x) const {
    using std::cos;
    return x(0) * x(0) * x(1) + cos(x(2));
  }
};

// ½ dᵀ W d by plain loops over the entries (no Eigen product of AutoDiff scalars to compile).
template <class T, int N>
T half_form(const Vector<T, N>& d, const Matrix<double, N, N>& W) {
  T sum = T(0);
  for (Index i = 0; i < N; ++i)
    for (Index j = 0; j < N; ++j)
      sum += d(i) * T(W(i, j)) * d(j);
  return T(0.5) * sum;
}

Matrix<double, 3, 3> spd3() {
  Matrix<double, 3, 3> M;
  M << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  return M;
}

}  // namespace

TEST_CASE("QuadraticCost toward a goal: values and exact expansion") {
  const Matrix<double, 3, 3> Q = spd3();
  Matrix<double, 2, 2> R;
  R << 0.5, 0.1, 0.1, 0.3;
  const Matrix<double, 3, 3> Qf = 10 * Q;
  const X goal(1, -2, 0.5);
  QuadraticCost<double, 3, 2> cost(Q, R, Qf, goal);
  REQUIRE(cost.validate(5).ok());
  const X x(0.3, 0.4, -1);
  const U u(2, -1);
  const X dx = x - goal;
  CHECK(cost.stage(0, x, u) == Approx(0.5 * dx.dot(Q * dx) + 0.5 * u.dot(R * u)).epsilon(1e-14));
  CHECK(cost.terminal(x) == Approx(0.5 * dx.dot(Qf * dx)).epsilon(1e-14));

  // Cross-check against AutoDiff of the same expression.
  auto same = make_autodiff_cost<double, 3, 2>(
      [&](Index, const auto& xs, const auto& us) {
        using T = typename std::decay_t<decltype(xs)>::Scalar;
        const Vector<T, 3> d = xs - goal.cast<T>();
        const Vector<T, 2> v = us;
        // Stored as T: with AutoDiff scalars the bare expression would refer to temporaries
        // that die when the lambda returns.
        const T value = half_form(d, Q) + half_form(v, R);
        return value;
      },
      [&](const auto& xs) {
        using T = typename std::decay_t<decltype(xs)>::Scalar;
        const Vector<T, 3> d = xs - goal.cast<T>();
        const T value = half_form(d, Qf);
        return value;
      });
  StageCostExpansion<double, 3, 2> e, ea;
  cost.stage_expansion(0, x, u, e);
  same.stage_expansion(0, x, u, ea);
  CHECK(e.value == Approx(ea.value).epsilon(1e-14));
  CHECK((e.q - ea.q).norm() < 1e-12);
  CHECK((e.r - ea.r).norm() < 1e-12);
  CHECK((e.Q - ea.Q).norm() < 1e-12);
  CHECK((e.R - ea.R).norm() < 1e-12);
  CHECK((e.S - ea.S).norm() < 1e-12);
  TerminalCostExpansion<double, 3> te, tea;
  cost.terminal_expansion(x, te);
  same.terminal_expansion(x, tea);
  CHECK(te.value == Approx(tea.value).epsilon(1e-14));
  CHECK((te.q - tea.q).norm() < 1e-10);
  CHECK((te.Q - tea.Q).norm() < 1e-10);
}

TEST_CASE("QuadraticCost along a reference uses the stage's reference") {
  const Matrix<double, 3, 3> Q = spd3();
  const Matrix<double, 2, 2> R = Matrix<double, 2, 2>::Identity();
  QuadraticCost<double, 3, 2>::States xr{X(1, 0, 0), X(0, 1, 0), X(0, 0, 1)};
  QuadraticCost<double, 3, 2>::Inputs ur{U(1, 1), U(-1, 2)};
  QuadraticCost<double, 3, 2> cost(Q, R, Q, xr, ur);
  REQUIRE(cost.validate(2).ok());
  CHECK(cost.validate(3).status() == Status::InvalidInput);
  const X x(0, 1, 0);
  const U u(-1, 2);
  CHECK(cost.stage(1, x, u) == 0.0);
  CHECK(cost.stage(0, x, u) == Approx(0.5 * (X(-1, 1, 0).dot(Q * X(-1, 1, 0)) + 4 + 1)));
  CHECK(cost.terminal(X(0, 0, 1)) == 0.0);
  StageCostExpansion<double, 3, 2> e;
  cost.stage_expansion(0, x, u, e);
  CHECK((e.q - Q * X(-1, 1, 0)).norm() < 1e-14);
  CHECK((e.r - U(-2, 1)).norm() < 1e-14);
}

TEST_CASE("QuadraticCost toward a goal with a reference input") {
  const Matrix<double, 3, 3> Q = spd3();
  Matrix<double, 2, 2> R;
  R << 0.5, 0.1, 0.1, 0.3;
  const X goal(1, -2, 0.5);
  const U u_ref(3, -1);
  const QuadraticCost<double, 3, 2> cost(Q, R, 10 * Q, goal, u_ref);
  REQUIRE(cost.validate(4).ok());
  CHECK_FALSE(cost.tracks_reference());
  const X x(0.3, 0.4, -1);
  const U u(2, -1);
  const X dx = x - goal;
  const U du = u - u_ref;
  for (Index t : {0, 3}) {
    CHECK(cost.stage(t, x, u) ==
          Approx(0.5 * dx.dot(Q * dx) + 0.5 * du.dot(R * du)).epsilon(1e-14));
    StageCostExpansion<double, 3, 2> e;
    cost.stage_expansion(t, x, u, e);
    CHECK((e.r - R * du).norm() < 1e-14);
    CHECK((e.q - Q * dx).norm() < 1e-14);
  }
  // At the goal and its input nothing is left to pay.
  CHECK(cost.stage(0, goal, u_ref) == 0.0);
  CHECK(cost.terminal(goal) == 0.0);
  // The goal constructor without an input is the one with u_ref = 0.
  const QuadraticCost<double, 3, 2> plain(Q, R, 10 * Q, goal);
  const QuadraticCost<double, 3, 2> zero(Q, R, 10 * Q, goal, U::Zero());
  CHECK(plain.stage(1, x, u) == zero.stage(1, x, u));
  CHECK(plain.stage(1, x, u) == Approx(0.5 * dx.dot(Q * dx) + 0.5 * u.dot(R * u)).epsilon(1e-14));
}

TEST_CASE("QuadraticCost::validate rejects bad weights and references") {
  const Matrix<double, 3, 3> Q = spd3();
  const Matrix<double, 2, 2> R = Matrix<double, 2, 2>::Identity();
  Matrix<double, 3, 3> asym = Q;
  asym(0, 1) += 1;
  CHECK(QuadraticCost<double, 3, 2>(asym, R, Q, X::Zero()).validate(3).status() ==
        Status::InvalidInput);
  Matrix<double, 2, 2> Rnan = R;
  Rnan(1, 1) = std::nan("");
  CHECK(QuadraticCost<double, 3, 2>(Q, Rnan, Q, X::Zero()).validate(3).status() ==
        Status::InvalidInput);
  CHECK(QuadraticCost<double, 3, 2>(Q, R, Q, X(0, INFINITY, 0)).validate(3).status() ==
        Status::InvalidInput);
  QuadraticCost<double, 3, 2>::States xr{X::Zero(), X(NAN, 0, 0)};
  QuadraticCost<double, 3, 2>::Inputs ur{U::Zero()};
  CHECK(QuadraticCost<double, 3, 2>(Q, R, Q, xr, ur).validate(1).status() == Status::InvalidInput);
  // With run-time sizes the message names the argument of the wrong size.
  using Dyn = QuadraticCost<double, Dynamic, Dynamic>;
  const MatrixXd I3 = MatrixXd::Identity(3, 3), I2 = MatrixXd::Identity(2, 2);
  const auto message = [](const Dyn& c) {
    const Outcome o = c.validate(3);
    return o.ok() ? std::string("ok") : std::string(o.message());
  };
  CHECK(message(Dyn(I3, I2, I3, VectorXd::Zero(3), VectorXd::Zero(2))) == "ok");
  CHECK(message(Dyn(I3, I2, I2, VectorXd::Zero(3))) == "Qf must have the size of Q");
  CHECK(message(Dyn(MatrixXd::Identity(3, 2), I2, I3, VectorXd::Zero(3))) == "Q must be square");
  CHECK(message(Dyn(I3, MatrixXd::Identity(2, 1), I3, VectorXd::Zero(3))) == "R must be square");
  CHECK(message(Dyn(I3, I2, I3, VectorXd::Zero(2))) == "x_goal must have one entry per state");
  CHECK(message(Dyn(I3, I2, I3, VectorXd::Zero(3), VectorXd::Zero(3))) ==
        "u_ref must have one entry per input");
  CHECK(message(Dyn(I3, I2, I3, VectorXd::Zero(3), VectorXd::Constant(2, NAN))) ==
        "u_ref is not finite");
  Dyn::States xs(4, VectorXd::Zero(3));
  Dyn::Inputs us(3, VectorXd::Zero(2));
  CHECK(message(Dyn(I3, I2, I3, xs, us)) == "ok");
  CHECK(message(Dyn(I3, I2, I3, Dyn::States(3, VectorXd::Zero(3)), us)) ==
        "x_ref must hold N+1 states");
  CHECK(message(Dyn(I3, I2, I3, xs, Dyn::Inputs(2, VectorXd::Zero(2)))) ==
        "u_ref must hold N inputs");
  xs[2] = VectorXd::Zero(2);
  CHECK(message(Dyn(I3, I2, I3, xs, us)) == "an x_ref state has the wrong size");
  xs[2] = VectorXd::Zero(3);
  us[1] = VectorXd::Zero(1);
  CHECK(message(Dyn(I3, I2, I3, xs, us)) == "a u_ref input has the wrong size");
  // Weights may be Eigen expressions.
  CHECK(message(Dyn(2 * I3, 0.1 * I2, I3 + I3, VectorXd::Ones(3), VectorXd::Zero(2))) == "ok");
}

TEST_CASE("AutoDiffCost matches hand derivatives of a non-quadratic cost") {
  const auto cost = make_autodiff_cost<double, 3, 2>(Smooth{}, SmoothTerminal{});
  const X x(0.7, -0.3, 1.1);
  const U u(0.4, 1.5);
  StageCostExpansion<double, 3, 2> e;
  cost.stage_expansion(0, x, u, e);
  const double s = std::sin(x(0)), c = std::cos(x(0)), ex = std::exp(x(1) * u(1));
  CHECK(e.value == Approx(s * u(0) * u(0) + ex + std::pow(x(2), 3)).epsilon(1e-14));
  CHECK((e.q - X(c * u(0) * u(0), u(1) * ex, 3 * x(2) * x(2))).norm() < 1e-12);
  CHECK((e.r - U(2 * s * u(0), x(1) * ex)).norm() < 1e-12);
  Matrix<double, 3, 3> Qx;
  Qx << -s * u(0) * u(0), 0, 0, 0, u(1) * u(1) * ex, 0, 0, 0, 6 * x(2);
  Matrix<double, 2, 2> Ru;
  Ru << 2 * s, 0, 0, x(1) * x(1) * ex;
  Matrix<double, 3, 2> Sxu;
  Sxu << 2 * c * u(0), 0, 0, ex * (1 + x(1) * u(1)), 0, 0;
  CHECK((e.Q - Qx).norm() < 1e-12);
  CHECK((e.R - Ru).norm() < 1e-12);
  CHECK((e.S - Sxu).norm() < 1e-12);

  TerminalCostExpansion<double, 3> te;
  cost.terminal_expansion(x, te);
  CHECK((te.q - X(2 * x(0) * x(1), x(0) * x(0), -std::sin(x(2)))).norm() < 1e-12);
  Matrix<double, 3, 3> Hh;
  Hh << 2 * x(1), 2 * x(0), 0, 2 * x(0), 0, 0, 0, 0, -std::cos(x(2));
  CHECK((te.Q - Hh).norm() < 1e-12);

  // Central differences agree to their truncation error.
  const auto fd = make_autodiff_cost<double, 3, 2>(Smooth{}, SmoothTerminal{},
                                                   Differentiation::CentralDifference);
  StageCostExpansion<double, 3, 2> ef;
  fd.stage_expansion(0, x, u, ef);
  CHECK((ef.q - e.q).norm() < 1e-8);
  CHECK((ef.Q - e.Q).norm() < 1e-5);
  CHECK((ef.S - e.S).norm() < 1e-5);
}

TEST_CASE("Cost expansions allocate nothing with fixed sizes") {
  const auto ad = make_autodiff_cost<double, 3, 2>(Smooth{}, SmoothTerminal{});
  QuadraticCost<double, 3, 2> quad(spd3(), Matrix<double, 2, 2>::Identity(), spd3(), X::Ones());
  const X x(0.7, -0.3, 1.1);
  const U u(0.4, 1.5);
  StageCostExpansion<double, 3, 2> e;
  TerminalCostExpansion<double, 3> te;
  double sink = 0;
  const long allocations = ctrl_test::count_allocations([&] {
    ad.stage_expansion(0, x, u, e);
    ad.terminal_expansion(x, te);
    sink += e.value + te.value;
    quad.stage_expansion(0, x, u, e);
    quad.terminal_expansion(x, te);
    sink += e.value + te.value + quad.stage(0, x, u) + quad.terminal(x);
  });
  CHECK(allocations == 0);
  CHECK(std::isfinite(sink));
}
