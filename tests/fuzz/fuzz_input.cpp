#include "fuzz_input.hpp"

namespace ctrl_fuzz {

Eigen::MatrixXd FuzzInput::matrix(Eigen::Index rows, Eigen::Index cols) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i)
      m(i, j) = scalar();
  return m;
}

Eigen::MatrixXd FuzzInput::weight(Eigen::Index n, double shift) {
  switch (byte() % 4) {
    case 0:
      return matrix(n, n);
    case 1: {
      const Eigen::MatrixXd m = matrix(n, n);
      return m.transpose() * m;
    }
    case 2: {
      const Eigen::MatrixXd m = matrix(n, n);
      return m.transpose() * m + shift * Eigen::MatrixXd::Identity(n, n);
    }
    default:
      return matrix(n, 1).asDiagonal();
  }
}

}  // namespace ctrl_fuzz
