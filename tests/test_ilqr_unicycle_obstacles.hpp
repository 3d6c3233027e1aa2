#pragma once
// The constrained unicycle problem of tests/data/make_unicycle_obstacles_reference.py, in any
// scalar: the unicycle of Example 3.1.2 (Euler, dt = 0.5, N = 20) from (0, 0) around two
// circular obstacles toward (5, 5) with |a| <= 0.5 and |omega| <= 0.3, and scipy's optimum.

#include <cmath>
#include <ctrl/ilqr/constrained_ilqr.hpp>

#include "support/test_data.hpp"

namespace ctrl_test {

constexpr int unicycle_horizon = 20;

/// The unicycle of Example 3.1.2 (ctrl/models/unicycle.hpp) under forward Euler with dt = 0.5,
/// x⁺ = x + dt (v cos θ, v sin θ, a, ω), with its exact Jacobians (cheaper to compile than
/// AutoDiff of the discretized model; test_ilqr_constrained_ilqr_unconstrained runs AutoDiff).
struct EulerUnicycle {
  static constexpr int nx = 4;
  static constexpr int nu = 2;
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& x, const ctrl::Vector<T, 2>& u) const {
    using std::cos;
    using std::sin;
    const T dt(0.5);
    ctrl::Vector<T, 4> next = x;
    next(0) += dt * x(2) * cos(x(3));
    next(1) += dt * x(2) * sin(x(3));
    next(2) += dt * u(0);
    next(3) += dt * u(1);
    return next;
  }
  template <class S>
  void jacobians(const ctrl::Vector<S, 4>& x, const ctrl::Vector<S, 2>&, ctrl::Matrix<S, 4, 4>& A,
                 ctrl::Matrix<S, 4, 2>& B) const {
    const S dt(0.5);
    A.setIdentity();
    A(0, 2) = dt * std::cos(x(3));
    A(0, 3) = -dt * x(2) * std::sin(x(3));
    A(1, 2) = dt * std::sin(x(3));
    A(1, 3) = dt * x(2) * std::cos(x(3));
    B.setZero();
    B(2, 0) = dt;
    B(3, 1) = dt;
  }
};

/// Two discs the position must stay out of: r² − (px − cx)² − (py − cy)² ≤ 0 at every stage.
struct Obstacles {
  template <class T>
  ctrl::Vector<T, 2> inequality(ctrl::Index, const ctrl::Vector<T, 4>& x,
                                const ctrl::Vector<T, 2>&) const {
    ctrl::Vector<T, 2> c;
    c(0) = T(0.64) - (x(0) - T(1.5)) * (x(0) - T(1.5)) - (x(1) - T(1.0)) * (x(1) - T(1.0));
    c(1) = T(0.64) - (x(0) - T(3.5)) * (x(0) - T(3.5)) - (x(1) - T(4.2)) * (x(1) - T(4.2));
    return c;
  }
};

/// x_0 = (0, 0, 0, 0.6), the goal (5, 5, 0, π/2) and the input bound (0.5, 0.3).
template <class S>
ctrl::Vector<S, 4> unicycle_start() {
  return ctrl::Vector<S, 4>(S(0), S(0), S(0), S(0.6));
}
template <class S>
ctrl::Vector<S, 4> unicycle_goal() {
  return ctrl::Vector<S, 4>(S(5), S(5), S(0), S(M_PI / 2));
}
template <class S>
ctrl::Vector<S, 2> unicycle_input_bound() {
  return ctrl::Vector<S, 2>(S(0.5), S(0.3));
}

/// ½ u'u per stage and ½ (x_N − goal)' diag(100, 100, 10, 10) (x_N − goal) at the end.
template <class S>
ctrl::QuadraticCost<S, 4, 2> unicycle_cost() {
  return ctrl::QuadraticCost<S, 4, 2>(
      ctrl::Matrix<S, 4, 4>::Zero(), ctrl::Matrix<S, 2, 2>::Identity(),
      ctrl::Vector<S, 4>(S(100), S(100), S(10), S(10)).asDiagonal().toDenseMatrix(),
      unicycle_goal<S>());
}

/// scipy's optimum: its cost, violation, inputs and states.
struct UnicycleReference {
  double cost = 0;
  double violation = 0;
  std::vector<Eigen::Vector2d> u;
  std::vector<Eigen::Vector4d> x;
};

inline UnicycleReference read_unicycle_reference() {
  const auto rows = read_rows("unicycle_obstacles_reference.txt");
  constexpr int N = unicycle_horizon;
  UnicycleReference r;
  if (rows.size() != 1 + N + N + 1) return r;
  r.cost = rows[0][0];
  r.violation = rows[0][1];
  for (int t = 0; t < N; ++t)
    r.u.emplace_back(rows[1 + t][0], rows[1 + t][1]);
  for (int t = 0; t <= N; ++t)
    r.x.emplace_back(rows[1 + N + t][0], rows[1 + N + t][1], rows[1 + N + t][2],
                     rows[1 + N + t][3]);
  return r;
}

}  // namespace ctrl_test
