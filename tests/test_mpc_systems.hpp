#pragma once
// Systems shared by the LinearMpc tests: the exercise-4 problem (test_mpc_exercise.hpp), the
// benchmark double integrator, their dynamic-size copies and an independent condensation.

#include <Eigen/Core>
#include <ctrl/mpc/linear_mpc.hpp>

#include "support/condensation.hpp"
#include "test_mpc_exercise.hpp"

namespace ctrl_test {

using Eigen::Matrix2d;
using Eigen::Vector2d;

template <int N>
using Mpc = ctrl::LinearMpc<double, 2, 1, N>;

// Every size at run time: one instantiation serves the tests of any horizon and row count.
using DynamicMpc =
    ctrl::LinearMpc<double, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic>;

// The same problem for a controller with run-time sizes (by default every size at run time).
template <class Target = DynamicMpc::Problem, class Problem>
Target to_dynamic(const Problem& p) {
  Target d(p.A.rows(), p.B.cols(), p.horizon, p.h.size());
  d.A = p.A, d.B = p.B, d.Q = p.Q, d.R = p.R, d.Qf = p.Qf;
  d.u_min = p.u_min, d.u_max = p.u_max, d.x_min = p.x_min, d.x_max = p.x_max;
  d.F = p.F, d.G = p.G, d.h = p.h;
  d.terminal_radius = p.terminal_radius;
  return d;
}

template <int N>
typename Mpc<N>::Problem exercise(const Matrix2d& Qf, double r_n) {
  return exercise_problem<typename Mpc<N>::Problem>(Qf, r_n);
}

template <int N>
typename Mpc<N>::Problem double_integrator(bool tight_velocity) {
  typename Mpc<N>::Problem p;
  p.A << 1, 0.1, 0, 1;
  p.B << 0.005, 0.1;
  p.Q.setIdentity();
  p.R << 0.1;
  p.Qf = dare_by_iteration(p.A, p.B, p.Q, 0.1);
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -5, (tight_velocity ? -1 : -5);
  p.x_max << 5, (tight_velocity ? 1 : 5);
  return p;
}

}  // namespace ctrl_test
