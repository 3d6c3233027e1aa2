#pragma once
/// \file
/// Condensing of a linear prediction (eq. 3.55): with x_{k+1} = A x_k + B u_k, the stacked
/// states X = (x_1, …, x_N) are an affine function X = Φ x_0 + Γ U of the initial state and the
/// stacked inputs U = (u_0, …, u_{N−1}), so the MPC problem becomes a QP in U alone.

#include <ctrl/core/types.hpp>

namespace ctrl {

/// Prediction matrices of an N-step horizon: block row k (k = 0 … N−1, the state x_{k+1}) of
/// `phi` is A^{k+1}, block (k, j) of `gamma` is A^{k−j} B for j ≤ k and zero above.
template <typename Scalar, int Nx, int Nu, int N>
struct Prediction {
  Matrix<Scalar, N * Nx, Nx> phi;
  Matrix<Scalar, N * Nx, N * Nu> gamma;
};

/// Builds Φ and Γ of eq. 3.55 for x_{k+1} = A x_k + B u_k (N ≥ 1). Costs O(N² Nx² Nu); never
/// fails (non-finite A or B give non-finite blocks, which the callers check).
template <typename Scalar, int Nx, int Nu, int N>
Prediction<Scalar, Nx, Nu, N> predict_matrices(const SquareMatrix<Scalar, Nx>& A,
                                               const Matrix<Scalar, Nx, Nu>& B) {
  static_assert(N >= 1 && Nx >= 1 && Nu >= 1, "fixed positive sizes");
  Prediction<Scalar, Nx, Nu, N> p;
  p.gamma.setZero();
  SquareMatrix<Scalar, Nx> power = A;
  for (int k = 0; k < N; ++k) {
    p.phi.template block<Nx, Nx>(k * Nx, 0) = power;
    power = (A * power).eval();
  }
  Matrix<Scalar, Nx, Nu> column = B;  // A^{k−j} B for k − j = 0, 1, …
  for (int d = 0; d < N; ++d) {
    for (int j = 0; j + d < N; ++j)
      p.gamma.template block<Nx, Nu>((j + d) * Nx, j * Nu) = column;
    column = (A * column).eval();
  }
  return p;
}

}  // namespace ctrl
