#pragma once
// The exercise-4 problem of any linear MPC, with P of eq. 3.22 by iterating eq. 3.19 (an
// independent check of any DARE solver), on Eigen/Core alone, so that a test of one MPC
// controller compiles no other.

#include <Eigen/Core>

#include "support/riccati_iteration.hpp"

namespace ctrl_test {

/// Exercise 4: A = [[1, 1], [0, 1]], B = [0, 1]ᵀ, Q = I, R = 10, |u| ≤ 1, −6 ≤ x₁ ≤ 1,
/// |x₂| ≤ 5, terminal radius r_n (∞ for none), in the scalar of `Problem` (a
/// `LinearMpcProblem`).
template <class Problem>
Problem exercise_problem(const Eigen::Matrix2d& Qf, double r_n) {
  using Scalar = typename Problem::Scalar;
  Problem p;
  p.A << 1, 1, 0, 1;
  p.B << 0, 1;
  p.Q.setIdentity();
  p.R << 10;
  p.Qf = Qf.cast<Scalar>();
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -6, -5;
  p.x_max << 1, 5;
  p.terminal_radius = Scalar(r_n);
  return p;
}

}  // namespace ctrl_test
