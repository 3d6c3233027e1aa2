#pragma once
/// \file
/// The DARE residual and the Newton refinement of a DARE solution (G. A. Hewer, "An iterative
/// technique for the computation of the steady state gains for the discrete optimal regulator",
/// IEEE Trans. Automat. Control 16, 1971): the derivative of the residual
/// F(P) = ĀᵀPĀ − ĀᵀPB(R + BᵀPB)⁻¹BᵀPĀ + Q̄ − P at P is Δ ↦ A_cᵀΔA_c − Δ, so the Newton step Δ
/// solves the Stein equation Δ = A_cᵀΔA_c + F(P) in the closed loop A_c.

#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/lyapunov.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/workspace.hpp"
#include "ctrl/lqr/are_options.hpp"
#include "ctrl/lqr/riccati_reduction.hpp"

namespace ctrl::detail {

/// The DARE residual ĀᵀP A_c + Q̄ − P with the closed loop A_c = A − BK = Ā − B(R + BᵀPB)⁻¹BᵀPĀ
/// (the cross term is folded into Ā): an m × m Cholesky factorization instead of an n × n
/// inverse. `terms` is the sum of the 1-norms of the residual's terms. False when R + BᵀPB is not
/// numerically positive definite.
template <typename Scalar, int Nx, int Nu>
bool dare_residual(const ReducedRiccati<Scalar, Nx, Nu>& d, const Matrix<Scalar, Nx, Nu>& B,
                   const SquareMatrix<Scalar, Nu>& R, const SquareMatrix<Scalar, Nx>& P,
                   SquareMatrix<Scalar, Nx>& closed, SquareMatrix<Scalar, Nx>& residual,
                   Scalar& terms) {
  const Index n = P.rows(), m = B.cols();
  Matrix<Scalar, Nx, Nu> PB(n, m);
  multiply(PB, P, B);
  SquareMatrix<Scalar, Nu> S = R;
  multiply<true>(S, B.transpose(), PB);  // S = R + BᵀPB
  if (!cholesky_in_place(S)) return false;
  Matrix<Scalar, Nu, Nx> K(m, n);
  multiply(K, PB.transpose(), d.A);
  cholesky_solve_in_place(S, K);  // K = S⁻¹F, F = BᵀPĀ
  SquareMatrix<Scalar, Nx> BK(n, n), PAc(n, n);
  multiply(BK, B, K);
  closed = d.A - BK;
  multiply(PAc, P, closed);
  multiply(residual, d.A.transpose(), PAc);
  terms = norm1(residual) + norm1(d.Q) + norm1(P);
  residual += d.Q - P;
  return true;
}

/// The DARE residual AᵀPA − FᵀH⁻¹F + Q − P, F = BᵀPA + Nᵀ, H = R + BᵀPB, of data in the type T:
/// the original data in the wider type, for an ill-conditioned R, where forming Ā = A − BR⁻¹Nᵀ,
/// Q̄ = Q − NR⁻¹Nᵀ or H in working precision costs about cond(R)·ε; otherwise the reduced data
/// (Ā, B, Q̄, R, no N) in working precision. H⁻¹ goes through its Cholesky factor L:
/// FᵀH⁻¹F = ZᵀZ, Z = L⁻¹F. N is empty (0 × 0) without a cross term. The terms
/// cancel in T; only the residual is rounded to Scalar. Plain loops on run-time views, compiled
/// once per pair of types; workspace: 2n² + 2nm + m² entries of T. False when H is not
/// numerically positive definite; `terms` is the sum of the 1-norms of the residual's terms.
template <typename T, typename Scalar>
bool dare_residual_factored(ConstMatrixMap<T> A, ConstMatrixMap<T> B, ConstMatrixMap<T> Q,
                            ConstMatrixMap<T> N, ConstMatrixMap<T> R, ConstMatrixMap<Scalar> P,
                            MatrixMap<Scalar> residual, Scalar& terms, Workspace<T> ws) {
  const Index n = A.rows(), m = B.cols();
  MatrixMap<T> Pw = ws.matrix(n, n), PA = ws.matrix(n, n), PB = ws.matrix(n, m);
  MatrixMap<T> H = ws.matrix(m, m), Z = ws.matrix(m, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i)
      Pw(i, j) = T(P(i, j));
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      T pa = T(0);
      for (Index l = 0; l < n; ++l)
        pa += Pw(i, l) * A(l, j);
      PA(i, j) = pa;
    }
  for (Index k = 0; k < m; ++k)
    for (Index i = 0; i < n; ++i) {
      T pb = T(0);
      for (Index l = 0; l < n; ++l)
        pb += Pw(i, l) * B(l, k);
      PB(i, k) = pb;
    }
  for (Index k = 0; k < m; ++k) {
    for (Index i = 0; i < m; ++i) {  // H = R + BᵀPB
      T h = R(i, k);
      for (Index l = 0; l < n; ++l)
        h += B(l, i) * PB(l, k);
      H(i, k) = h;
    }
    for (Index j = 0; j < n; ++j) {  // F = BᵀPA + Nᵀ = (PB)ᵀA + Nᵀ
      T f = N.size() != 0 ? N(j, k) : T(0);
      for (Index l = 0; l < n; ++l)
        f += PB(l, k) * A(l, j);
      Z(k, j) = f;
    }
  }
  if (!cholesky_in_place(H)) return false;
  lower_solve_in_place(H, Z);  // Z = L⁻¹F
  T apa_norm = T(0), zz_norm = T(0), q_norm = T(0), p_norm = T(0);
  for (Index j = 0; j < n; ++j) {
    T apa_col = T(0), zz_col = T(0), q_col = T(0), p_col = T(0);
    for (Index i = 0; i < n; ++i) {
      T apa = T(0), zz = T(0);
      for (Index l = 0; l < n; ++l)
        apa += A(l, i) * PA(l, j);
      for (Index k = 0; k < m; ++k)
        zz += Z(k, i) * Z(k, j);
      residual(i, j) = Scalar(apa - zz + Q(i, j) - Pw(i, j));
      apa_col += std::abs(apa), zz_col += std::abs(zz);
      q_col += std::abs(Q(i, j)), p_col += std::abs(Pw(i, j));
    }
    apa_norm = std::max(apa_norm, apa_col), zz_norm = std::max(zz_norm, zz_col);
    q_norm = std::max(q_norm, q_col), p_norm = std::max(p_norm, p_col);
  }
  terms = Scalar(apa_norm + zz_norm + q_norm + p_norm);
  return true;
}

/// The DARE residual in its standard form ĀᵀPĀ − FᵀS⁻¹F + Q̄ − P, F = BᵀPĀ, S = R + BᵀPB, and
/// the sum of the 1-norms of its terms, by dare_residual_factored: from the original data in the
/// wider type when d.wide is set, else from the reduced data in working precision. Costlier than
/// dare_residual, but its terms bound its rounding error honestly: the closed loop A_c = Ā − BK
/// of the other form can lose digits to cancellation (when K nearly cancels Ā), which that
/// residual does not show in its terms. It runs only to refine P or with an ill-conditioned R,
/// so it runs on views, compiled once per scalar type. False when R + BᵀPB is not numerically
/// positive definite.
template <typename Scalar, int Nx, int Nu>
bool dare_residual_accurate(const ReducedRiccati<Scalar, Nx, Nu>& d,
                            const Matrix<Scalar, Nx, Nu>& B, const SquareMatrix<Scalar, Nu>& R,
                            const SquareMatrix<Scalar, Nx>& P, SquareMatrix<Scalar, Nx>& residual,
                            Scalar& terms) {
  const Index n = P.rows(), m = B.cols();
  constexpr int K = Nx == Dynamic || Nu == Dynamic ? Dynamic : (Nx > Nu ? Nx : Nu);
  const Index k = n > m ? n : m;
  if (!d.wide) {
    WorkspaceBuffer<Scalar, workspace_capacity(K, 5, 0)> buffer(5 * k * k);
    return dare_residual_factored<Scalar, Scalar>(
        const_view(d.A), const_view(B), const_view(d.Q), ConstMatrixMap<Scalar>(nullptr, 0, 0),
        const_view(R), const_view(P), dynamic_view(residual), terms, buffer.workspace());
  }
  using Wide = typename ReducedRiccati<Scalar, Nx, Nu>::Wide;
  WorkspaceBuffer<Wide, workspace_capacity(K, 5, 0)> buffer(5 * k * k);
  const ConstMatrixMap<Wide> N =
      d.S_data != nullptr ? const_view(d.S_wide) : ConstMatrixMap<Wide>(nullptr, 0, 0);
  return dare_residual_factored<Wide, Scalar>(
      const_view(d.A_wide), const_view(d.B_wide), const_view(d.Q_wide), N, const_view(d.R_wide),
      const_view(P), dynamic_view(residual), terms, buffer.workspace());
}

/// Newton refinement of the DARE solution P when its residual exceeds 4nε of its terms, above
/// the rounding of its own evaluation (sums of n products): the common, well-conditioned case
/// never gets past that first comparison, made with the cheap residual of dare_residual. Otherwise
/// the residual is re-evaluated in the standard form, whose terms tell rounding noise from a real
/// defect (the refinement of noise would move P off the solution), and up to two steps Δ = A_cᵀΔA_c
/// + F(P) by Smith's doubling are taken, each kept only when it lowers that residual. Updates P and
/// its closed loop; returns whether P changed.
template <typename Scalar, int Nx, int Nu>
bool refine_dare(const ReducedRiccati<Scalar, Nx, Nu>& d, const Matrix<Scalar, Nx, Nu>& B,
                 const SquareMatrix<Scalar, Nu>& R, SquareMatrix<Scalar, Nx>& P,
                 SquareMatrix<Scalar, Nx>& closed, const SquareMatrix<Scalar, Nx>& residual,
                 Scalar terms, int max_iterations, Scalar tolerance) {
  const Index n = P.rows();
  const Scalar refine_above =
      Scalar(AreConstants::dare_refine_above_n_eps * n) * std::numeric_limits<Scalar>::epsilon();
  if (!(norm1(residual) > refine_above * terms)) return false;
  SquareMatrix<Scalar, Nx> res(n, n), U(n, n), delta(n, n), corrected(n, n), closed2(n, n),
      res2(n, n), unused(n, n);
  if (!dare_residual_accurate(d, B, R, P, res, terms)) return false;
  bool changed = false;
  for (int step = 0; step < AreConstants::refinement_steps && norm1(res) > refine_above * terms;
       ++step) {
    U = closed;
    symmetric_part(res, delta);
    if (smith_stein(U, delta, max_iterations, tolerance) < 0) return changed;
    corrected = P + delta;  // exactly symmetric, as P and Δ are
    Scalar terms2 = Scalar(0), unused_terms = Scalar(0);
    if (!dare_residual_accurate(d, B, R, corrected, res2, terms2) || !(norm1(res2) < norm1(res)) ||
        !dare_residual(d, B, R, corrected, closed2, unused, unused_terms))
      return changed;
    const bool at_floor = norm1(res2) > Scalar(AreConstants::refinement_floor_ratio) * norm1(res);
    P = corrected;
    closed = closed2;
    res = res2;
    terms = terms2;
    changed = true;
    if (at_floor) return changed;
  }
  return changed;
}

}  // namespace ctrl::detail
