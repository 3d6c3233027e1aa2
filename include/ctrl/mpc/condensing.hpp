#pragma once
/// \file
/// Condensing of a linear prediction (eq. 3.55): with x_{k+1} = A x_k + B u_k, the stacked
/// states X = (x_1, …, x_N) are an affine function X = Φ x_0 + Γ U of the initial state and the
/// stacked inputs U = (u_0, …, u_{N−1}), so the MPC problem becomes a QP in U alone.

#include <ctrl/core/types.hpp>

namespace ctrl {

/// Prediction matrices of an N-step horizon (run-time sized: they are built once, at setup):
/// block row k (k = 0 … N−1, the state x_{k+1}) of `phi` is A^{k+1}, block (k, j) of `gamma` is
/// A^{k−j} B for j ≤ k and zero above.
template <typename Scalar>
struct Prediction {
  Matrix<Scalar, Dynamic, Dynamic> phi;
  Matrix<Scalar, Dynamic, Dynamic> gamma;
};

/// Builds Φ and Γ of eq. 3.55 for x_{k+1} = A x_k + B u_k and a horizon of N ≥ 1 steps. Costs
/// O(N² Nx² Nu) and allocates; never fails (non-finite A or B give non-finite blocks, which the
/// callers check).
template <typename Scalar, int Nx, int Nu>
Prediction<Scalar> predict_matrices(const SquareMatrix<Scalar, Nx>& A,
                                    const Matrix<Scalar, Nx, Nu>& B, int N) {
  const Index nx = A.rows(), nu = B.cols();
  Prediction<Scalar> p;
  p.phi.resize(N * nx, nx);
  p.gamma.setZero(N * nx, N * nu);
  Matrix<Scalar, Dynamic, Dynamic> power = A;
  for (int k = 0; k < N; ++k) {
    p.phi.middleRows(k * nx, nx) = power;
    power = (A * power).eval();
  }
  Matrix<Scalar, Dynamic, Dynamic> column = B;  // A^{k−j} B for k − j = 0, 1, …
  for (int d = 0; d < N; ++d) {
    for (int j = 0; j + d < N; ++j)
      p.gamma.block((j + d) * nx, j * nu, nx, nu) = column;
    column = (A * column).eval();
  }
  return p;
}

}  // namespace ctrl
