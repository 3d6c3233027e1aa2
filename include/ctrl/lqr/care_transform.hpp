#pragma once
/// \file
/// The start of the doubling iteration for the CARE AᵀX + XA − XGX + H = 0: its Cayley transform
/// with a shift γ (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling algorithm
/// for continuous-time algebraic Riccati equations", Linear Algebra Appl. 396, 2005), and the
/// two ways of choosing γ.

#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/inverse.hpp"
#include "ctrl/linalg/lu.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/doubling.hpp"

namespace ctrl::detail {

/// Start of the doubling iteration for the CARE AᵀX + XA − XGX + H = 0 from its Cayley
/// transform with shift γ > 0: with A_γ = A − γI and W_γ = A_γᵀ + H A_γ⁻¹ G,
///   A₀ = I + 2γ W_γ⁻ᵀ,  G₀ = 2γ A_γ⁻¹ G W_γ⁻¹,  H₀ = 2γ W_γ⁻¹ H A_γ⁻¹.
/// False when A_γ or W_γ is singular or the transform is not finite.
template <typename Scalar, int Nx>
bool care_start(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                const SquareMatrix<Scalar, Nx>& H, Scalar gamma, SdaState<Scalar, Nx>& s) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = A.rows();
  Vector<Index, Nx> pivots(n);
  Square Ag = A;
  Ag.diagonal().array() -= gamma;
  Square lu_ag = Ag;
  if (!lu_in_place(lu_ag, pivots)) return false;
  Square AgiG = G;  // A_γ⁻¹ G
  lu_solve_in_place(lu_ag, pivots, AgiG);
  Square T = H;  // A_γ⁻ᵀ H, whose transpose is H A_γ⁻¹
  lu_transpose_solve_in_place(lu_ag, pivots, T);
  const Square HAgi = T.transpose();
  Square W = Ag.transpose();
  W.noalias() += H * AgiG;  // W_γ
  if (!lu_in_place(W, pivots)) return false;
  s.A.setIdentity(n, n);  // W_γ⁻ᵀ
  lu_transpose_solve_in_place(W, pivots, s.A);
  s.A *= Scalar(2) * gamma;
  s.A.diagonal().array() += Scalar(1);  // I + 2γ W_γ⁻ᵀ
  T = AgiG.transpose();
  lu_transpose_solve_in_place(W, pivots, T);  // W_γ⁻ᵀ G A_γ⁻ᵀ
  s.G = (Scalar(2) * gamma) * T.transpose();
  T = HAgi;
  lu_solve_in_place(W, pivots, T);
  s.H = (Scalar(2) * gamma) * T;
  symmetrize(s.G);
  symmetrize(s.H);
  return all_finite(s.A, s.G, s.H);
}

/// Cayley shift for care_start: γ = ‖A‖_F + √(‖G‖_F ‖H‖_F) > ρ(A) keeps A_γ invertible; its size
/// only changes the number of doubling steps logarithmically. Used for the defect correction
/// (where hamiltonian_shift, or the main iteration's shift, cost accuracy on CAREX 2.8 and on
/// random problems) and as the fallback.
template <typename Scalar, int Nx>
Scalar care_shift(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                  const SquareMatrix<Scalar, Nx>& H) {
  const Scalar gamma = A.norm() + std::sqrt(G.norm() * H.norm());
  return gamma > Scalar(0) ? gamma : Scalar(1);
}

/// Cayley shift for the CARE's main iteration: the doubling converges fastest when γ sits near
/// the geometric mean of the extreme moduli of the Hamiltonian's eigenvalues ±λ, estimated by
/// γ = √(‖Ham‖_F / ‖Ham⁻¹‖_F) with Ham = [[A, −G], [−H, −Aᵀ]] (one inversion of order 2n, small
/// next to the doubling steps). Falls back to care_shift when Ham is numerically singular.
template <typename Scalar, int Nx>
Scalar hamiltonian_shift(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                         const SquareMatrix<Scalar, Nx>& H) {
  constexpr int N2 = Nx == Dynamic ? Dynamic : 2 * Nx;
  using Hamiltonian = SquareMatrix<Scalar, N2>;
  const Index n = A.rows();
  Hamiltonian ham(2 * n, 2 * n);
  ham << A, -G, -H, -A.transpose();
  Hamiltonian inverse(2 * n, 2 * n);
  if (!invert(ham, inverse)) return care_shift(A, G, H);
  const Scalar gamma = std::sqrt(ham.norm() / inverse.norm());
  return gamma > Scalar(0) && gamma < std::numeric_limits<Scalar>::infinity() ? gamma
                                                                              : care_shift(A, G, H);
}

}  // namespace ctrl::detail
