// ctrl::lqr (continuous) at one fixed size (4 states, 1 input).
#include <ctrl/lqr/lqr.hpp>

Eigen::Matrix<double, 1, 4> probe(const Eigen::Matrix4d& A, const Eigen::Matrix<double, 4, 1>& B) {
  return ctrl::lqr(A, B, Eigen::Matrix4d::Identity(), Eigen::Matrix<double, 1, 1>::Identity())
      .value()
      .K;
}
