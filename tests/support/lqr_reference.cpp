#include "support/lqr_reference.hpp"

#include <cmath>
#include <utility>

namespace ctrl_test {

Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a * b;
}

Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c) {
  return mul(mul(a, b), c);
}

Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                    const Eigen::MatrixXd& d) {
  return mul(mul(a, b, c), d);
}

Eigen::MatrixXd tr(const Eigen::MatrixXd& a) {
  return a.transpose();
}

double max_abs(const Eigen::MatrixXd& m) {
  return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
}

Eigen::MatrixXd mat(Eigen::Index rows, Eigen::Index cols, std::initializer_list<double> entries) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows, cols);
  auto it = entries.begin();
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols && it != entries.end(); ++j)
      m(i, j) = *it++;
  return m;
}

Eigen::MatrixXd inverse2(const Eigen::MatrixXd& m) {
  const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  Eigen::MatrixXd inv(2, 2);
  inv << m(1, 1) / det, -m(0, 1) / det, -m(1, 0) / det, m(0, 0) / det;
  return inv;
}

Eigen::MatrixXd solve_dense(Eigen::MatrixXd A, Eigen::MatrixXd B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(A(i, k)) > std::abs(A(p, k))) p = i;
    for (Eigen::Index j = 0; j < n; ++j)
      std::swap(A(k, j), A(p, j));
    for (Eigen::Index j = 0; j < m; ++j)
      std::swap(B(k, j), B(p, j));
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const double f = A(i, k) / A(k, k);
      for (Eigen::Index j = k; j < n; ++j)
        A(i, j) -= f * A(k, j);
      for (Eigen::Index j = 0; j < m; ++j)
        B(i, j) -= f * B(k, j);
    }
  }
  for (Eigen::Index i = n - 1; i >= 0; --i)
    for (Eigen::Index j = 0; j < m; ++j) {
      double s = B(i, j);
      for (Eigen::Index l = i + 1; l < n; ++l)
        s -= A(i, l) * B(l, j);
      B(i, j) = s / A(i, i);
    }
  return B;
}

}  // namespace ctrl_test
