#pragma once
/// \file
/// The CARE residual and the defect correction that refines a CARE solution: P + Δ solves the
/// CARE when Δ solves the CARE of the same form A_cᵀΔ + ΔA_c − ΔGΔ + Res(P) = 0 in the closed
/// loop A_c = Ā − GP. Once the residual is small, Δ comes from the Lyapunov equation of a
/// Newton–Kleinman step instead (D. L. Kleinman, "On an iterative technique for Riccati equation
/// computations", IEEE Trans. Automat. Control 13, 1968).

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/lyapunov.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/workspace.hpp"
#include "ctrl/lqr/are_options.hpp"
#include "ctrl/lqr/care_transform.hpp"
#include "ctrl/lqr/doubling.hpp"
#include "ctrl/lqr/riccati_reduction.hpp"

namespace ctrl::detail {

/// The CARE residual AᵀP + PA − FR⁻¹Fᵀ + Q, F = PB + S, and the closed loop A − BR⁻¹Fᵀ of the
/// original data in the wider type T, R⁻¹ applied through its Cholesky factor L (FR⁻¹Fᵀ = ZᵀZ
/// with Z = L⁻¹Fᵀ), as care_residual_working does in working precision. Plain loops on
/// run-time views, compiled once per pair of types; workspace: 2n² + 2nm entries of T. Returns the
/// sum of the 1-norms of the residual's terms.
template <typename T, typename Scalar>
Scalar care_residual_wide(ConstMatrixMap<T> A, ConstMatrixMap<T> B, ConstMatrixMap<T> Q,
                          ConstMatrixMap<T> S, ConstMatrixMap<T> L, ConstMatrixMap<Scalar> P,
                          MatrixMap<Scalar> residual, MatrixMap<Scalar> closed, Workspace<T> ws) {
  const Index n = A.rows(), m = B.cols();
  MatrixMap<T> Pw = ws.matrix(n, n), PA = ws.matrix(n, n), Z = ws.matrix(m, n), W = ws.matrix(m, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i)
      Pw(i, j) = T(P(i, j));
  for (Index i = 0; i < n; ++i)  // Z = Fᵀ = BᵀP + Sᵀ (P symmetric)
    for (Index k = 0; k < m; ++k) {
      T s = S.size() != 0 ? S(i, k) : T(0);
      for (Index l = 0; l < n; ++l)
        s += Pw(i, l) * B(l, k);
      Z(k, i) = s;
    }
  lower_solve_in_place(L, Z);  // Z = L⁻¹Fᵀ
  W = Z;
  lower_transpose_solve_in_place(L, W);  // W = R⁻¹Fᵀ
  T pa_norm = T(0), zz_norm = T(0), q_norm = T(0);
  for (Index j = 0; j < n; ++j) {
    T pa_col = T(0), zz_col = T(0), q_col = T(0);
    for (Index i = 0; i < n; ++i) {
      T pa = T(0), zz = T(0);
      for (Index l = 0; l < n; ++l)
        pa += Pw(i, l) * A(l, j);
      for (Index k = 0; k < m; ++k)
        zz += Z(k, i) * Z(k, j);
      PA(i, j) = pa;
      pa_col += std::abs(pa), zz_col += std::abs(zz), q_col += std::abs(Q(i, j));
      residual(i, j) = Scalar(Q(i, j) - zz);
    }
    pa_norm = std::max(pa_norm, pa_col), zz_norm = std::max(zz_norm, zz_col),
    q_norm = std::max(q_norm, q_col);
  }
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      T bw = T(0);
      for (Index k = 0; k < m; ++k)
        bw += B(i, k) * W(k, j);
      closed(i, j) = Scalar(A(i, j) - bw);
      residual(i, j) = Scalar(T(residual(i, j)) + PA(i, j) + PA(j, i));
    }
  return Scalar(T(2) * pa_norm + zz_norm + q_norm);
}

/// The CARE residual AᵀP + PA − ZᵀZ + Q, Z = L⁻¹(BᵀP + Sᵀ) with R = LLᵀ, and the closed loop
/// A − BL⁻ᵀZ of the original data recorded in d, in working precision with fixed-size products:
/// never through G = BR⁻¹Bᵀ, whose rounding PGP carries times ‖P‖² (see ReducedRiccati).
/// Returns the sum of the 1-norms of the residual's terms.
template <typename Scalar, int Nx, int Nu>
Scalar care_residual_working(const ReducedRiccati<Scalar, Nx, Nu>& d,
                             const SquareMatrix<Scalar, Nx>& P, SquareMatrix<Scalar, Nx>& residual,
                             SquareMatrix<Scalar, Nx>& closed) {
  const SquareMatrix<Scalar, Nx>& A = *d.A_data;
  const Matrix<Scalar, Nx, Nu>& B = *d.B_data;
  const Index n = P.rows(), m = B.cols();
  Matrix<Scalar, Nu, Nx> Z(m, n), W(m, n);
  multiply(Z, B.transpose(), P);  // Fᵀ = BᵀP + Sᵀ (P symmetric)
  if (d.S_data != nullptr) Z += d.S_data->transpose();
  lower_solve_in_place(d.L, Z);  // Z = L⁻¹Fᵀ
  W = Z;
  lower_transpose_solve_in_place(d.L, W);  // W = R⁻¹Fᵀ
  SquareMatrix<Scalar, Nx> PA(n, n), ZZ(n, n);
  multiply(PA, P, A);
  multiply(ZZ, Z.transpose(), Z);
  multiply(closed, B, W);
  closed = A - closed;
  residual = PA + PA.transpose() - ZZ + *d.Q_data;
  return Scalar(2) * norm1(PA) + norm1(ZZ) + norm1(*d.Q_data);
}

/// The CARE residual of P and its closed loop for the data recorded in d, in the wider type
/// when d.wide is set (see ReducedRiccati), or when `force_wide` asks for it and the wider
/// copies are there.
template <typename Scalar, int Nx, int Nu>
Scalar care_residual(const ReducedRiccati<Scalar, Nx, Nu>& d, const SquareMatrix<Scalar, Nx>& P,
                     SquareMatrix<Scalar, Nx>& residual, SquareMatrix<Scalar, Nx>& closed,
                     bool force_wide = false) {
  if (!d.wide && !(force_wide && d.wide_ready))
    return care_residual_working(d, P, residual, closed);
  using Wide = typename ReducedRiccati<Scalar, Nx, Nu>::Wide;
  const Index n = P.rows(), m = d.L.rows();
  constexpr int K = Nx == Dynamic || Nu == Dynamic ? Dynamic : (Nx > Nu ? Nx : Nu);
  const Index k = n > m ? n : m;
  WorkspaceBuffer<Wide, workspace_capacity(K, 4, 0)> buffer(4 * k * k);
  return care_residual_wide<Wide, Scalar>(
      const_view(d.A_wide), const_view(d.B_wide), const_view(d.Q_wide), const_view(d.S_wide),
      const_view(d.L_wide), const_view(P), dynamic_view(residual), dynamic_view(closed),
      buffer.workspace());
}

/// Bound of the rounding of care_residual_working's evaluation to first order given Z,
/// (n + 2)ε(2‖|P||A|‖₁ + terms); 0 when d.wide is set (the wider type's rounding is far below
/// the tolerance). Where PA cancels (entries of 2e22 in P against terms of 3.5e12) it is as
/// large as the tolerance the residual is judged by.
template <typename Scalar, int Nx, int Nu>
Scalar care_residual_rounding(const ReducedRiccati<Scalar, Nx, Nu>& d,
                              const SquareMatrix<Scalar, Nx>& P, Scalar terms) {
  if (d.wide) return Scalar(0);
  const Index n = P.rows();
  SquareMatrix<Scalar, Nx> magnitude(n, n);
  multiply(magnitude, P.cwiseAbs(), d.A_data->cwiseAbs());
  return Scalar(n + 2) * std::numeric_limits<Scalar>::epsilon() *
         (Scalar(2) * norm1(magnitude) + terms);
}

/// The two ways of computing a correction Δ of P.
enum class CareCorrection {
  /// The Lyapunov equation A_cᵀΔ + ΔA_c + Res = 0 of a Newton–Kleinman step, whose new residual
  /// −ΔGΔ is quadratically small, by Smith's doubling (a third of the cost of the Riccati
  /// doubling). Only for a residual below √ε of its terms.
  Newton,
  /// The CARE for Δ, A_cᵀΔ + ΔA_c − ΔGΔ + Res = 0, by the Riccati doubling.
  Riccati
};

/// One correction Δ of P by `method`; false when its iteration fails (for Newton, A_c not
/// stable in floating point).
template <typename Scalar, int Nx, int Nu>
bool care_correction(CareCorrection method, const ReducedRiccati<Scalar, Nx, Nu>& d,
                     const SquareMatrix<Scalar, Nx>& closed,
                     const SquareMatrix<Scalar, Nx>& residual, int max_iterations, Scalar tolerance,
                     SquareMatrix<Scalar, Nx>& delta) {
  const Scalar shift = care_shift(closed, d.G, residual);
  if (method == CareCorrection::Newton)
    return smith_lyapunov(closed, residual, shift, delta, max_iterations, tolerance) >= 0;
  SdaState<Scalar, Nx> c;
  if (!care_start(closed, d.G, residual, shift, c) || sda_iterate(c, max_iterations, tolerance) < 0)
    return false;
  delta = c.H;
  return true;
}

/// Defect correction of the CARE solution P: up to two corrections while the residual exceeds
/// ε of its terms, each kept only when it lowers the residual. A step is a Newton step when the
/// residual is below √ε of its terms and a Riccati correction otherwise. When Smith's iteration
/// fails, or the Newton step makes the residual more than 10 times larger (near the stability
/// boundary Smith's iteration converges slowly and can lose its accuracy: CAREX 2.8), the
/// Riccati correction is tried instead. A step that gains less than a factor 10 has reached the
/// rounding floor and ends the refinement. Updates P, its residual and closed loop, and returns
/// the residual's terms.
template <typename Scalar, int Nx, int Nu>
Scalar refine_care(const ReducedRiccati<Scalar, Nx, Nu>& d, SquareMatrix<Scalar, Nx>& P,
                   SquareMatrix<Scalar, Nx>& residual, SquareMatrix<Scalar, Nx>& closed,
                   Scalar terms, int max_iterations, Scalar tolerance) {
  const Index n = P.rows();
  const Scalar refine_above = std::numeric_limits<Scalar>::epsilon();
  const Scalar newton_below = std::sqrt(refine_above);
  SquareMatrix<Scalar, Nx> delta(n, n), corrected(n, n), residual2(n, n), closed2(n, n);
  // Δ by `method`, P + Δ into corrected with its residual and closed loop; false when the
  // correction's iteration fails.
  const auto correct = [&](CareCorrection method, Scalar& terms2) {
    if (!care_correction(method, d, closed, residual, max_iterations, tolerance, delta))
      return false;
    corrected = P + delta;
    terms2 = care_residual(d, corrected, residual2, closed2);
    return true;
  };
  for (int step = 0;
       step < AreConstants::refinement_steps && norm1(residual) > refine_above * terms; ++step) {
    const Scalar before = norm1(residual);
    Scalar terms2 = Scalar(0);
    bool computed = false;
    if (before <= newton_below * terms) {
      computed = correct(CareCorrection::Newton, terms2);
      if (computed && norm1(residual2) > Scalar(AreConstants::newton_inaccurate_growth) * before)
        computed = false;  // inaccurate
    }
    if (!computed && !correct(CareCorrection::Riccati, terms2)) break;
    if (!(norm1(residual2) < before)) break;
    P = corrected;
    residual = residual2;
    closed = closed2;
    terms = terms2;
    if (norm1(residual) > Scalar(AreConstants::refinement_floor_ratio) * before)
      break;  // at the rounding floor
  }
  return terms;
}

}  // namespace ctrl::detail
