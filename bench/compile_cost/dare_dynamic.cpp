// ctrl::dare with run-time sizes.
#include <ctrl/lqr/are.hpp>

Eigen::MatrixXd probe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R) {
  return ctrl::dare(A, B, Q, R).value();
}
