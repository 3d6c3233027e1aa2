#pragma once
/// \file
/// The structure-preserving doubling algorithm (SDA) shared by the CARE and the DARE (E. K.-W.
/// Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang, "Structure-preserving algorithms for periodic
/// discrete-time algebraic Riccati equations", Int. J. Control 77, 2004; W.-W. Lin, S.-F. Xu,
/// "Convergence analysis of structure-preserving doubling algorithms for Riccati-type matrix
/// equations", SIAM J. Matrix Anal. Appl. 28, 2006): from (A₀, G₀, H₀),
///   W_k = I + G_k H_k,
///   A_{k+1} = A_k W_k⁻¹ A_k,  G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹
///   A_k,
/// and H_k converges quadratically to the stabilizing solution of the DARE
/// X = AᵀX(I + GX)⁻¹A + H.

#include "ctrl/core/checks.hpp"
#include "ctrl/core/flatten.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/inverse.hpp"
#include "ctrl/linalg/lu.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/are_options.hpp"

namespace ctrl::detail {

/// The iterates (A_k, G_k, H_k) of the doubling algorithm.
template <typename Scalar, int Nx>
struct SdaState {
  SquareMatrix<Scalar, Nx> A, G, H;
};

/// Stopping rule of the Riccati doubling, whose relative changes r_k = change / norm shrink
/// quadratically, r_{k+1} ≈ r_k²/C: stop when r_k ≤ tol, or when r_k ≤ √tol and the next change
/// predicted from the last two, r_k³/r_{k−1}², is at most tol (the step it saves would change the
/// result by about rounding). Under linear convergence the prediction is about r_k, so the plain
/// rule decides. `previous` holds r_{k−1} (0 before the first step, which never predicts) and is
/// updated; `predicted` tells which rule stopped. Near the stability boundary the changes can
/// fall quadratically, then grow again as slow modes take over (CAREX 2.8): a predicted stop is
/// therefore continued under the plain rule when its solution fails the final checks.
template <typename Scalar>
bool doubling_converged(Scalar change, Scalar norm, Scalar tol, Scalar& previous, bool& predicted) {
  if (change <= tol * norm) return true;
  const Scalar r = change / norm;
  predicted = r * r <= tol && r * r * r <= tol * previous * previous;
  previous = r;
  return predicted;
}

/// W⁻¹A_k into X1 and W⁻¹G_k into X2. Small fixed sizes (up to
/// AreConstants::explicit_inverse_max_size) invert W explicitly by Gauss–Jordan,
/// whose inverse and two products cost less than two LU solves with n right-hand sides each (W
/// stays well conditioned along the iteration, G_k, H_k ≥ 0); other sizes solve with the LU
/// factors. False when W is singular or the result not finite.
template <typename Scalar, int Nx>
bool doubling_solve(SquareMatrix<Scalar, Nx>& W, const SdaState<Scalar, Nx>& s,
                    SquareMatrix<Scalar, Nx>& X1, SquareMatrix<Scalar, Nx>& X2) {
  if constexpr (Nx != Dynamic && Nx <= AreConstants::explicit_inverse_max_size) {
    if (!invert_in_place(W)) return false;
    multiply(X1, W, s.A);
    multiply(X2, W, s.G);
    return true;
  } else {
    Vector<Index, Nx> pivots(W.rows());
    if (!lu_in_place(W, pivots)) return false;
    X1 = s.A;
    X2 = s.G;
    lu_solve_in_place(W, pivots, X1);
    lu_solve_in_place(W, pivots, X2);
    return all_finite(X1, X2);
  }
}

/// The loop of `sda_iterate`.
template <typename Scalar, int Nx>
int doubling_steps(SdaState<Scalar, Nx>& s, int max_iterations, Scalar tolerance, bool* predicted) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = s.A.rows();
  Square W(n, n), X1(n, n), X2(n, n), HX1(n, n);
  Scalar previous_change = Scalar(0);
  for (int k = 0; k < max_iterations; ++k) {
    multiply(W, s.G, s.H);
    W.diagonal().array() += Scalar(1);
    if (!doubling_solve(W, s, X1, X2)) return -2;  // X1 = W⁻¹A_k, X2 = W⁻¹G_k
    multiply(HX1, s.H, X1);                        // H_k W⁻¹ A_k
    multiply(W, X2, s.A.transpose());
    multiply<true>(s.G, s.A, W);        // G_k + A_k W⁻¹ G_k A_kᵀ
    multiply(W, s.A.transpose(), HX1);  // A_kᵀ H_k W⁻¹ A_k
    multiply(X2, s.A, X1);              // A_k W⁻¹ A_k
    s.A = X2;
    symmetrize(s.G);
    symmetrize(W);
    const Scalar change = norm1(W);
    s.H += W;
    if (!all_finite(change, s.H)) return -2;
    if (predicted == nullptr
            ? change <= tolerance * norm1(s.H)
            : doubling_converged(change, norm1(s.H), tolerance, previous_change, *predicted))
      return k + 1;
  }
  return -1;
}

/// `doubling_steps` with its whole call tree inlined (see ctrl/core/flatten.hpp), for fixed
/// sizes only: at Dynamic size it would inline Eigen's blocked products for nothing.
template <typename Scalar, int Nx>
CTRL_FLATTEN int flattened_doubling_steps(SdaState<Scalar, Nx>& s, int max_iterations,
                                          Scalar tolerance, bool* predicted) {
  return doubling_steps(s, max_iterations, tolerance, predicted);
}

/// Runs the doubling iteration from s until H converges (relative change at most `tolerance`);
/// returns the number of steps, −1 when max_iterations was reached, −2 on a non-finite iterate.
/// With `predicted` non-null the stop may be predicted (see doubling_converged), and *predicted
/// says whether it was. Allocates nothing with fixed sizes.
template <typename Scalar, int Nx>
int sda_iterate(SdaState<Scalar, Nx>& s, int max_iterations, Scalar tolerance,
                bool* predicted = nullptr) {
  if constexpr (Nx != Dynamic)
    return flattened_doubling_steps(s, max_iterations, tolerance, predicted);
  else
    return doubling_steps(s, max_iterations, tolerance, predicted);
}

}  // namespace ctrl::detail
