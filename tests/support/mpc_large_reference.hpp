#pragma once
// The MPC problems of tests/data/mpc_large_reference.txt with cvxopt's optimal first plans
// (format in the docstring of make_mpc_large_reference.py).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "support/test_data.hpp"

namespace ctrl_test {

/// One problem of tests/data/mpc_large_reference.txt (format in its script's docstring).
struct Reference {
  Eigen::Index nx = 0, nu = 0, horizon = 0;
  Eigen::MatrixXd A, B, Q, R, Qf;
  Eigen::VectorXd u_min, u_max, x_min, x_max, x0;
  double cost = 0;          // ½-weighted J of the optimal plan
  Eigen::Index active = 0;  // input bounds active in the optimal plan
  Eigen::MatrixXd inputs;   // u_0 … u_{N−1}, one per column
};

/// Every problem of the file, in order (reading stops at an incomplete one).
inline std::vector<Reference> read_references() {
  const std::vector<double> v = ctrl_test::read_numbers("mpc_large_reference.txt");
  std::vector<Reference> out;
  std::size_t at = 0;
  auto left = [&] { return static_cast<Eigen::Index>(v.size() - at); };
  auto take = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        m(i, j) = v[at++];
    return m;
  };
  while (left() >= 3) {
    Reference r;
    r.nx = static_cast<Eigen::Index>(v[at]), r.nu = static_cast<Eigen::Index>(v[at + 1]);
    r.horizon = static_cast<Eigen::Index>(v[at + 2]);
    at += 3;
    const Eigen::Index nx = r.nx, nu = r.nu;
    if (left() < 3 * nx * nx + nx * nu + nu * nu + 2 * nu + 3 * nx + 2 + r.horizon * nu) break;
    r.A = take(nx, nx), r.B = take(nx, nu), r.Q = take(nx, nx), r.R = take(nu, nu);
    r.Qf = take(nx, nx);
    r.u_min = take(nu, 1), r.u_max = take(nu, 1);
    r.x_min = take(nx, 1), r.x_max = take(nx, 1), r.x0 = take(nx, 1);
    r.cost = v[at], r.active = static_cast<Eigen::Index>(v[at + 1]);
    at += 2;
    r.inputs = take(r.horizon, nu).transpose();
    out.push_back(r);
  }
  return out;
}

}  // namespace ctrl_test
