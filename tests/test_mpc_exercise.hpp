#pragma once
// The exercise-4 problem of any linear MPC and P of eq. 3.22 by iterating eq. 3.19 (an
// independent check of any DARE solver), on Eigen/Core alone, so that a test of one MPC
// controller compiles no other.

#include <Eigen/Core>

namespace ctrl_test {

// Riccati step of eq. 3.19 and the gain of eq. 3.20.
inline Eigen::Matrix2d riccati_step(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                                    const Eigen::Matrix2d& Q, double R, const Eigen::Matrix2d& P) {
  const double s = R + B.dot(P * B);
  return Q + A.transpose() * P * A - (A.transpose() * P * B) * (B.transpose() * P * A) / s;
}
inline Eigen::RowVector2d gain(const Eigen::Matrix2d& A, const Eigen::Vector2d& B, double R,
                               const Eigen::Matrix2d& P) {
  return (B.transpose() * P * A) / (R + B.dot(P * B));
}
// P of eq. 3.22 by iterating eq. 3.19 to its fixed point.
inline Eigen::Matrix2d dare_by_iteration(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                                         const Eigen::Matrix2d& Q, double R) {
  Eigen::Matrix2d P = Q;
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Matrix2d next = riccati_step(A, B, Q, R, P);
    if ((next - P).norm() <= 1e-14 * next.norm()) return next;
    P = next;
  }
  return P;
}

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
