// The constraint Jacobians of ctrl/ilqr/constraints.hpp: AutoDiff against derivatives written by
// hand for each of the four kinds, a constraint set's closed-form members used instead of
// AutoDiff, and no allocation.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/constraints.hpp>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

using X = Vector<double, 3>;
using U = Vector<double, 2>;

// Nonlinear constraints of every kind on 3 states and 2 inputs (t enters the stage ones).
struct Curved {
  template <class T>
  Vector<T, 2> inequality(Index t, const Vector<T, 3>& x, const Vector<T, 2>& u) const {
    using std::sin;
    Vector<T, 2> c;
    c(0) = x(0) * x(1) + sin(u(0)) - double(t);
    c(1) = x(2) * u(1) * u(1) - 1.0;
    return c;
  }
  template <class T>
  Vector<T, 1> equality(Index, const Vector<T, 3>& x, const Vector<T, 2>& u) const {
    using std::exp;
    return Vector<T, 1>(exp(x(2)) - u(0) * x(0));
  }
  template <class T>
  Vector<T, 1> terminal_inequality(const Vector<T, 3>& x) const {
    return Vector<T, 1>(x(0) * x(0) + x(1) * x(2) - 4.0);
  }
  template <class T>
  Vector<T, 2> terminal_equality(const Vector<T, 3>& x) const {
    return Vector<T, 2>(x(0) - x(1), x(2) * x(2) * x(2));
  }
};

// The derivatives of Curved written by hand.
void inequality_by_hand(const X& x, const U& u, Matrix<double, 2, 3>& Cx,
                        Matrix<double, 2, 2>& Cu) {
  Cx << x(1), x(0), 0, 0, 0, u(1) * u(1);
  Cu << std::cos(u(0)), 0, 0, 2 * x(2) * u(1);
}
void equality_by_hand(const X& x, const U& u, Matrix<double, 1, 3>& Cx, Matrix<double, 1, 2>& Cu) {
  Cx << -u(0), 0, std::exp(x(2));
  Cu << -x(0), 0;
}
void terminal_inequality_by_hand(const X& x, Matrix<double, 1, 3>& Cx) {
  Cx << 2 * x(0), x(2), x(1);
}
void terminal_equality_by_hand(const X& x, Matrix<double, 2, 3>& Cx) {
  Cx << 1, -1, 0, 0, 0, 3 * x(2) * x(2);
}

// The same constraints with their Jacobians as members, which are then used instead of
// AutoDiff (each call counted).
struct CurvedWithJacobians : Curved {
  mutable int calls = 0;
  void inequality_jacobians(Index, const X& x, const U& u, Matrix<double, 2, 3>& Cx,
                            Matrix<double, 2, 2>& Cu) const {
    ++calls;
    inequality_by_hand(x, u, Cx, Cu);
  }
  void equality_jacobians(Index, const X& x, const U& u, Matrix<double, 1, 3>& Cx,
                          Matrix<double, 1, 2>& Cu) const {
    ++calls;
    equality_by_hand(x, u, Cx, Cu);
  }
  void terminal_inequality_jacobian(const X& x, Matrix<double, 1, 3>& Cx) const {
    ++calls;
    terminal_inequality_by_hand(x, Cx);
  }
  void terminal_equality_jacobian(const X& x, Matrix<double, 2, 3>& Cx) const {
    ++calls;
    terminal_equality_by_hand(x, Cx);
  }
};

// All four kinds for the constraint set C at (x, u), checked against the hand derivatives and
// the plain values.
template <class C>
void check_all_kinds(const C& constraints, const X& x, const U& u) {
  const Index t = 2;
  Vector<double, 2> c2;
  Vector<double, 1> c1;
  Matrix<double, 2, 3> Cx2, Hx2;
  Matrix<double, 2, 2> Cu2, Hu2;
  Matrix<double, 1, 3> Cx1, Hx1;
  Matrix<double, 1, 2> Cu1, Hu1;

  stage_constraint_jacobians<ConstraintKind::Inequality>(constraints, t, x, u, c2, Cx2, Cu2);
  inequality_by_hand(x, u, Hx2, Hu2);
  CHECK((c2 - constraints.inequality(t, x, u)).norm() == 0.0);
  CHECK((Cx2 - Hx2).norm() < 1e-14);
  CHECK((Cu2 - Hu2).norm() < 1e-14);

  stage_constraint_jacobians<ConstraintKind::Equality>(constraints, t, x, u, c1, Cx1, Cu1);
  equality_by_hand(x, u, Hx1, Hu1);
  CHECK((c1 - constraints.equality(t, x, u)).norm() == 0.0);
  CHECK((Cx1 - Hx1).norm() < 1e-14);
  CHECK((Cu1 - Hu1).norm() < 1e-14);

  terminal_constraint_jacobian<ConstraintKind::TerminalInequality>(constraints, x, c1, Cx1);
  terminal_inequality_by_hand(x, Hx1);
  CHECK((c1 - constraints.terminal_inequality(x)).norm() == 0.0);
  CHECK((Cx1 - Hx1).norm() < 1e-14);

  terminal_constraint_jacobian<ConstraintKind::TerminalEquality>(constraints, x, c2, Cx2);
  terminal_equality_by_hand(x, Hx2);
  CHECK((c2 - constraints.terminal_equality(x)).norm() == 0.0);
  CHECK((Cx2 - Hx2).norm() < 1e-14);
}

}  // namespace

TEST_CASE("AutoDiff constraint Jacobians equal the derivatives by hand, for every kind") {
  check_all_kinds(Curved{}, X(0.3, -1.2, 0.7), U(0.4, -0.9));
  check_all_kinds(Curved{}, X(-2.0, 0.5, -0.1), U(1.5, 0.2));
}

TEST_CASE("Closed-form constraint Jacobians replace AutoDiff") {
  const CurvedWithJacobians constraints;
  check_all_kinds(constraints, X(0.3, -1.2, 0.7), U(0.4, -0.9));
  CHECK(constraints.calls == 4);
}

TEST_CASE("Constraint Jacobians allocate nothing") {
  const Curved constraints;
  const X x(0.3, -1.2, 0.7);
  const U u(0.4, -0.9);
  Vector<double, 2> c;
  Matrix<double, 2, 3> Cx;
  Matrix<double, 2, 2> Cu;
  const long allocations = ctrl_test::count_allocations([&] {
    stage_constraint_jacobians<ConstraintKind::Inequality>(constraints, 0, x, u, c, Cx, Cu);
    terminal_constraint_jacobian<ConstraintKind::TerminalEquality>(constraints, x, c, Cx);
  });
  CHECK(allocations == 0);
  CHECK(c.allFinite());
}
