#include "support/lqr_random_matrices.hpp"

namespace ctrl_test {

Eigen::MatrixXd random_dynamic_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols,
                                      double scale) {
  std::normal_distribution<double> normal(0.0, scale);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j)
      m(i, j) = normal(rng);
  return m;
}

Eigen::MatrixXd random_dynamic_spd(std::mt19937& rng, Eigen::Index n, double shift) {
  const Eigen::MatrixXd L = random_dynamic_matrix(rng, n, n);
  const Eigen::MatrixXd Lt = L.transpose();
  Eigen::MatrixXd spd = L * Lt / double(n);
  spd.diagonal().array() += shift;
  return spd;
}

}  // namespace ctrl_test
