#pragma once
/// \file
/// Lyapunov equations by Smith's doubling (R. A. Smith, "Matrix equation XA + BX = C", SIAM J.
/// Appl. Math. 16, 1968): the discrete one (Stein equation) X = AᵀXA + Q for a Schur-stable A,
/// and the continuous one AᵀX + XA + Q = 0 for a Hurwitz A through its Cayley transform. The
/// Newton corrections of the Riccati solutions solve one per step.

#include "ctrl/core/checks.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/inverse.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/symmetric.hpp"

namespace ctrl {

/// Return value of `smith_stein` and `smith_lyapunov` when max_iterations steps did not meet
/// the tolerance.
inline constexpr Index smith_max_iterations_reached = -1;
/// Return value of `smith_stein` and `smith_lyapunov` on a non-finite iterate.
inline constexpr Index smith_not_finite = -2;

/// Solves the Stein equation X = UᵀXU + X₀ for a Schur-stable U, X = X₀ symmetric on entry, by
/// Smith's doubling X_{k+1} = X_k + U_kᵀ X_k U_k, U_{k+1} = U_k², which sums the series Σ (Uᵀ)ʲ X
/// Uʲ with quadratic convergence. U is overwritten. Stops when the relative change ‖ΔX‖₁/‖X‖₁ is at
/// most `tolerance`; returns the number of steps, `smith_max_iterations_reached` at
/// max_iterations, `smith_not_finite` on a non-finite iterate.
template <typename Scalar, int Nx>
Index smith_stein(SquareMatrix<Scalar, Nx>& U, SquareMatrix<Scalar, Nx>& X, Index max_iterations,
                  Scalar tolerance) {
  const Index n = U.rows();
  SquareMatrix<Scalar, Nx> T(n, n), step(n, n);
  for (Index k = 0; k < max_iterations; ++k) {
    multiply(T, X, U);
    multiply(step, U.transpose(), T);
    multiply(T, U, U);
    U = T;
    symmetrize(step);
    const Scalar change = norm1(step);
    X += step;
    if (!all_finite(change, X)) return smith_not_finite;
    if (change <= tolerance * norm1(X)) return k + 1;
  }
  return smith_max_iterations_reached;
}

/// Solves AᵀX + XA + Q = 0 for a stable A (Re λ < 0) and symmetric Q by Smith's doubling: with
/// U = (A − γI)⁻¹(A + γI), whose spectrum lies in the unit disc for γ > 0, X solves the Stein
/// equation X = UᵀXU + X₀ with X₀ = 2γ (A − γI)⁻ᵀ Q (A − γI)⁻¹, and X_{k+1} = X_k + U_kᵀ X_k U_k,
/// U_{k+1} = U_k², converges quadratically. Stops when the relative change ‖ΔX‖₁/‖X‖₁ is at most
/// `tolerance`. Returns the number of steps, `smith_max_iterations_reached` when max_iterations
/// was reached, `smith_not_finite` on a non-finite iterate (A not stable in floating point, or A −
/// γI singular). X is exactly symmetric. Fixed or dynamic sizes; allocates nothing with fixed
/// sizes.
template <typename Scalar, int Nx>
Index smith_lyapunov(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& Q,
                     Scalar gamma, SquareMatrix<Scalar, Nx>& X, Index max_iterations,
                     Scalar tolerance) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = A.rows();
  Square Ag = A;
  Ag.diagonal().array() -= gamma;
  Square U(n, n), T(n, n);
  if (!invert(Ag, U)) return smith_not_finite;  // (A − γI)⁻¹
  multiply(T, Q, U);
  multiply(X, U.transpose(), T);
  X *= Scalar(2) * gamma;
  symmetrize(X);
  U *= Scalar(2) * gamma;
  U.diagonal().array() += Scalar(1);  // I + 2γ(A − γI)⁻¹ = (A − γI)⁻¹(A + γI)
  if (!all_finite(U, X)) return smith_not_finite;
  return smith_stein(U, X, max_iterations, tolerance);
}

}  // namespace ctrl
