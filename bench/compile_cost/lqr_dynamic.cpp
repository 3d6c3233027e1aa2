// ctrl::lqr (continuous) with run-time sizes.
#include <ctrl/lqr/lqr.hpp>

Eigen::MatrixXd probe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R) {
  return ctrl::lqr(A, B, Q, R).value().K;
}
