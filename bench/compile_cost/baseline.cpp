// The reference translation unit of the compile-cost table: a plain Eigen program that factors
// one 4 × 4 matrix with LLT and solves with it.
#include <Eigen/Dense>

Eigen::Vector4d probe(const Eigen::Matrix4d& A, const Eigen::Vector4d& b) {
  return A.llt().solve(b);
}
