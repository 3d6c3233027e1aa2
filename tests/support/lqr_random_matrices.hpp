#pragma once
// Random run-time-sized test matrices for the Riccati tests: the draws of random_matrix and
// random_spd (random_matrices.hpp) in the same order, so that one run-time-sized instantiation
// of a solver serves every problem size of a test file.

#include <Eigen/Core>
#include <random>

namespace ctrl_test {

/// A rows × cols matrix with entries drawn from N(0, scale²), row by row (as random_matrix).
inline Eigen::MatrixXd random_dynamic_matrix(std::mt19937& rng, Eigen::Index rows,
                                             Eigen::Index cols, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j)
      m(i, j) = normal(rng);
  return m;
}

/// L Lᵀ / n + shift · I with L Gaussian (as random_spd): symmetric, eigenvalues at least shift.
inline Eigen::MatrixXd random_dynamic_spd(std::mt19937& rng, Eigen::Index n, double shift) {
  const Eigen::MatrixXd L = random_dynamic_matrix(rng, n, n);
  const Eigen::MatrixXd Lt = L.transpose();
  Eigen::MatrixXd spd = L * Lt / double(n);
  spd.diagonal().array() += shift;
  return spd;
}

}  // namespace ctrl_test
