#include "support/condensation.hpp"

#include <vector>

namespace ctrl_test {

Eigen::MatrixXd times(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.lazyProduct(b);
}

Condensation condensation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& Qf, int N) {
  const Eigen::Index nx = A.rows(), nu = B.cols();
  Condensation c{Eigen::MatrixXd(N * nx, nx), Eigen::MatrixXd::Zero(N * nx, N * nu),
                 Eigen::MatrixXd::Zero(N * nx, N * nx)};
  std::vector<Eigen::MatrixXd> power{Eigen::MatrixXd::Identity(nx, nx)};  // A^0 … A^N
  for (int k = 0; k < N; ++k)
    power.push_back(times(A, power.back()));
  for (int k = 0; k < N; ++k) {
    c.Phi.middleRows(k * nx, nx) = power[k + 1];
    for (int j = 0; j <= k; ++j)
      c.Gamma.block(k * nx, j * nu, nx, nu) = times(power[k - j], B);
    c.Qbar.block(k * nx, k * nx, nx, nx) = k + 1 < N ? Q : Qf;
  }
  return c;
}

}  // namespace ctrl_test
