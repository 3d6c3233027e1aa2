#pragma once
/// \file
/// Condensing of a linear prediction (eq. 3.55): with x_{k+1} = A x_k + B u_k, the stacked
/// states X = (x_1, …, x_N) are an affine function X = Φ x_0 + Γ U of the initial state and the
/// stacked inputs U = (u_0, …, u_{N−1}), so the MPC problem becomes a QP in U alone.

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/products.hpp"

namespace ctrl {

/// Prediction matrices of an N-step horizon (run-time sized: they are built once, at setup):
/// block row k (k = 0 … N−1, the state x_{k+1}) of `phi` is A^{k+1}, block (k, j) of `gamma` is
/// A^{k−j} B for j ≤ k and zero above.
template <typename Scalar>
struct Prediction {
  Matrix<Scalar, Dynamic, Dynamic> phi;    ///< Φ, N·Nx × Nx: the free response to x_0
  Matrix<Scalar, Dynamic, Dynamic> gamma;  ///< Γ, N·Nx × N·Nu: the response to U
};

/// Builds Φ and Γ of eq. 3.55 for x_{k+1} = A x_k + B u_k and a horizon of N ≥ 1 steps. Costs
/// O(N² Nx² Nu) and allocates; never fails (non-finite A or B give non-finite blocks, which the
/// callers check). Takes views, so that it is compiled once per scalar type.
template <typename Scalar>
Prediction<Scalar> predict_matrices(ConstMatrixMap<Scalar> A, ConstMatrixMap<Scalar> B, Index N) {
  const Index nx = A.rows(), nu = B.cols();
  Prediction<Scalar> p;
  p.phi.resize(N * nx, nx);
  p.gamma.setZero(N * nx, N * nu);
  Matrix<Scalar, Dynamic, Dynamic> power = A, next(nx, nx);
  for (Index k = 0; k < N; ++k) {
    p.phi.middleRows(k * nx, nx) = power;
    view_product<Scalar>(strided_view(A), false, strided_view(power), false,
                         writable_strided_view(next));
    power.swap(next);
  }
  Matrix<Scalar, Dynamic, Dynamic> column = B, next_column(nx, nu);  // A^{k−j} B, k − j = 0, 1, …
  for (Index d = 0; d < N; ++d) {
    for (Index j = 0; j + d < N; ++j)
      p.gamma.block((j + d) * nx, j * nu, nx, nu) = column;
    view_product<Scalar>(strided_view(A), false, strided_view(column), false,
                         writable_strided_view(next_column));
    column.swap(next_column);
  }
  return p;
}

}  // namespace ctrl
