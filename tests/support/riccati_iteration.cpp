#include "support/riccati_iteration.hpp"

namespace ctrl_test {

Eigen::Matrix2d riccati_step(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                             const Eigen::Matrix2d& Q, double R, const Eigen::Matrix2d& P) {
  const double s = R + B.dot(P * B);
  return Q + A.transpose() * P * A - (A.transpose() * P * B) * (B.transpose() * P * A) / s;
}

Eigen::RowVector2d gain(const Eigen::Matrix2d& A, const Eigen::Vector2d& B, double R,
                        const Eigen::Matrix2d& P) {
  return (B.transpose() * P * A) / (R + B.dot(P * B));
}

Eigen::Matrix2d dare_by_iteration(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                                  const Eigen::Matrix2d& Q, double R) {
  Eigen::Matrix2d P = Q;
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Matrix2d next = riccati_step(A, B, Q, R, P);
    if ((next - P).norm() <= 1e-14 * next.norm()) return next;
    P = next;
  }
  return P;
}

}  // namespace ctrl_test
