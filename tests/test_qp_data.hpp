#pragma once
// The random QPs of tests/data/qp_random.txt (made by make_qp_reference.py with cvxopt).

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "support/test_data.hpp"

namespace ctrl_test {

struct Problem {
  Eigen::MatrixXd H, C;
  Eigen::VectorXd g, l, u, zl, zu, z_ref;
};

inline std::vector<Problem> load_problems() {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> v = read_numbers("qp_random.txt");
  std::vector<Problem> out;
  std::size_t at = 0;
  auto take = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) {
        const double x = v.at(at++);
        m(i, j) = x >= 1e300 ? inf : (x <= -1e300 ? -inf : x);
      }
    return m;
  };
  while (at < v.size()) {
    const auto n = static_cast<Eigen::Index>(v.at(at++));
    const auto m = static_cast<Eigen::Index>(v.at(at++));
    Problem p;
    p.H = take(n, n);
    p.g = take(1, n).transpose();
    p.C = take(m, n);
    p.l = take(1, m).transpose();
    p.u = take(1, m).transpose();
    p.zl = take(1, n).transpose();
    p.zu = take(1, n).transpose();
    p.z_ref = take(1, n).transpose();
    out.push_back(p);
  }
  return out;
}

}  // namespace ctrl_test
