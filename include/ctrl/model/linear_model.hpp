#pragma once
/// \file
/// The pair (A, B) of a linear model: ẋ = A x + B u in continuous time, x⁺ = A x + B u in
/// discrete time, or the Jacobians of a nonlinear model at a point (eq. 3.42).

#include "ctrl/core/types.hpp"

namespace ctrl {

/// State matrix A (Nx × Nx) and input matrix B (Nx × Nu).
template <typename Scalar, int Nx, int Nu>
struct LinearModel {
  Matrix<Scalar, Nx, Nx> A;  ///< state matrix, ∂f/∂x at the linearization point
  Matrix<Scalar, Nx, Nu> B;  ///< input matrix, ∂f/∂u at the linearization point
};

}  // namespace ctrl
