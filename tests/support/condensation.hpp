#pragma once
// An independent condensation of a linear MPC problem, for the tests of the library's: the
// prediction X = Φx_0 + ΓU of eq. 3.55 built by powers of A, on run-time sizes. Compiled once in
// support/condensation.cpp.

#include <Eigen/Core>

namespace ctrl_test {

/// a·b by Eigen's coefficient loop: one small instantiation serves every product of the tests'
/// independent condensations (each distinct expression of blocked products would compile its
/// own kernels).
Eigen::MatrixXd times(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// Φ, Γ and Q̄ = diag(Q, …, Q, Qf) of the prediction X = Φx_0 + ΓU (eq. 3.55), X = (x_1 … x_N).
struct Condensation {
  Eigen::MatrixXd Phi, Gamma, Qbar;
};

/// The condensation of x_{k+1} = A x_k + B u_k over N stages with weights Q and Qf.
Condensation condensation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& Qf, int N);

}  // namespace ctrl_test
