#pragma once
// Systems and Riccati references shared by the LinearMpc tests: the exercise-4 problem, the
// benchmark double integrator, and P of eq. 3.22 by iterating eq. 3.19 (an independent check of
// any DARE solver).

#include <Eigen/Core>
#include <ctrl/mpc/linear_mpc.hpp>

namespace ctrl_test {

using Eigen::Matrix2d;
using Eigen::Vector2d;

template <int N>
using Mpc = ctrl::LinearMpc<double, 2, 1, N>;

// Riccati step of eq. 3.19 and the gain of eq. 3.20.
inline Eigen::Matrix2d riccati_step(const Matrix2d& A, const Vector2d& B, const Matrix2d& Q,
                                    double R, const Matrix2d& P) {
  const double s = R + B.dot(P * B);
  return Q + A.transpose() * P * A - (A.transpose() * P * B) * (B.transpose() * P * A) / s;
}
inline Eigen::RowVector2d gain(const Matrix2d& A, const Vector2d& B, double R, const Matrix2d& P) {
  return (B.transpose() * P * A) / (R + B.dot(P * B));
}
// P of eq. 3.22 by iterating eq. 3.19 to its fixed point.
inline Eigen::Matrix2d dare_by_iteration(const Matrix2d& A, const Vector2d& B, const Matrix2d& Q,
                                         double R) {
  Matrix2d P = Q;
  for (int i = 0; i < 100000; ++i) {
    const Matrix2d next = riccati_step(A, B, Q, R, P);
    if ((next - P).norm() <= 1e-14 * next.norm()) return next;
    P = next;
  }
  return P;
}

template <int N>
typename Mpc<N>::Problem exercise(const Matrix2d& Qf, double r_n) {
  typename Mpc<N>::Problem p;
  p.A << 1, 1, 0, 1;
  p.B << 0, 1;
  p.Q.setIdentity();
  p.R << 10;
  p.Qf = Qf;
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -6, -5;
  p.x_max << 1, 5;
  p.terminal_radius = r_n;
  return p;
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
