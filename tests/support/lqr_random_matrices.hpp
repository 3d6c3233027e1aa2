#pragma once
// Random run-time-sized test matrices for the Riccati tests: the draws of random_matrix and
// random_spd (random_matrices.hpp) in the same order, so that one run-time-sized instantiation
// of a solver serves every problem size of a test file. Compiled once in
// support/lqr_random_matrices.cpp.

#include <Eigen/Core>
#include <random>

namespace ctrl_test {

/// A rows × cols matrix with entries drawn from N(0, scale²), row by row (as random_matrix).
Eigen::MatrixXd random_dynamic_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols,
                                      double scale = 1.0);

/// L Lᵀ / n + shift · I with L Gaussian (as random_spd): symmetric, eigenvalues at least shift.
Eigen::MatrixXd random_dynamic_spd(std::mt19937& rng, Eigen::Index n, double shift);

}  // namespace ctrl_test
