#pragma once
/// \file
/// Algebraic Riccati equations of infinite-horizon LQR.
///
/// Continuous (eq. 3.13, with the cross weight S, Nx × Nu, of the cost term 2xᵀSu of eq. 3.24):
///   AᵀP + PA − (PB + S) R⁻¹ (BᵀP + Sᵀ) + Q = 0,
/// discrete (eq. 3.22, with the cross weight as in eq. 3.26):
///   P = AᵀPA − (AᵀPB + S)(R + BᵀPB)⁻¹(BᵀPA + Sᵀ) + Q.
/// Both return the stabilizing solution P = Pᵀ ≥ 0. Q and R enter through their symmetric parts
/// ½(Q + Qᵀ) and ½(R + Rᵀ) (with `check_preconditions`, asymmetry beyond `check_tolerance` is
/// rejected first).
///
/// Method. The cross term is removed first: with Ā = A − B R⁻¹ Sᵀ and Q̄ = Q − S R⁻¹ Sᵀ the
/// equations become the S = 0 ones in (Ā, B, Q̄, R) (riccati_reduction.hpp). Both are then solved
/// by the structure-preserving doubling algorithm on G = B R⁻¹ Bᵀ (doubling.hpp): the DARE from
/// (Ā, G, Q̄), the CARE from its Cayley transform (care_transform.hpp). Each step costs one n×n
/// inversion and a few n×n products; with fixed sizes nothing is allocated on the heap. The
/// CARE solution is then refined by up to two defect-correction steps (care_refinement.hpp),
/// kept only when they lower the residual; when R is ill-conditioned (cond(R) > 10⁴ by its
/// Cholesky factor, `detail::AreConstants`) that residual is evaluated in the wider type (long
/// double for double).
///
/// Final checks, always run (are_solver.hpp): P is symmetric by construction; the closed loop is
/// stable, certified by ρ(M) ≤ ‖M^(2^j)‖^(1/2^j) < 1 for M = A − BK (discrete) or its Cayley
/// transform (continuous); and the residual is small relative to its terms. A closed loop
/// certified with `stability_margin` but not with √ε (a pole that close to the boundary may be
/// placed there by rounding) gets the PBH stabilizability test when the preconditions are
/// checked.

#include <Eigen/Core>

#include "ctrl/core/status.hpp"
#include "ctrl/core/time_domain.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/lqr/are_options.hpp"
#include "ctrl/lqr/are_solver.hpp"

namespace ctrl {

/// Stabilizing solution P of the continuous-time algebraic Riccati equation (eq. 3.13)
///   AᵀP + PA − PBR⁻¹BᵀP + Q = 0,
/// the matrix of the cost-to-go ½xᵀPx of infinite-horizon continuous LQR (K = R⁻¹BᵀP, eq. 3.12).
/// Preconditions: Q = Qᵀ ≥ 0, R = Rᵀ > 0, (A, B) stabilizable, (A, Q) detectable.
/// Fails with `InvalidInput` (a size, naming the argument; a non-finite entry; Q or R not
/// symmetric, or its symmetric part overflows), `NotConvex` (R not positive definite, Q not
/// positive semidefinite), `NotStabilizable`, `NotDetectable`, `MaxIterations` (value: the last
/// iterate) or `NumericalFailure` (breakdown, or a result that is not stabilizing, leaves a large
/// residual or one that overflows; value: that result).
template <class DA, class DB, class DQ, class DR>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are<TimeDomain::Continuous, DA, DB, DQ, DR, DB>(A, B, Q, R, nullptr,
                                                                       options);
}

/// CARE with the cross weight S (Nx × Nu; scipy's `s`) of the cost ½(xᵀQx + 2xᵀSu + uᵀRu):
///   AᵀP + PA − (PB + S)R⁻¹(BᵀP + Sᵀ) + Q = 0, with K = R⁻¹(BᵀP + Sᵀ).
/// Preconditions as `care` without S, with Q − SR⁻¹Sᵀ ≥ 0 in place of Q ≥ 0 and detectability
/// of (A − BR⁻¹Sᵀ, Q − SR⁻¹Sᵀ). Same failure statuses.
template <class DA, class DB, class DQ, class DR, class DS>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DS>& S, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are<TimeDomain::Continuous>(A, B, Q, R, &S, options);
}

/// Stabilizing solution P of the discrete-time algebraic Riccati equation (eq. 3.22)
///   P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q,
/// the matrix of the cost-to-go ½xᵀPx of infinite-horizon discrete LQR
/// (K = (R + BᵀPB)⁻¹BᵀPA, eq. 3.23).
/// Preconditions: Q = Qᵀ ≥ 0, R = Rᵀ > 0, (A, B) stabilizable, (A, Q) detectable (A may be
/// singular). Fails with the statuses listed for `care`.
template <class DA, class DB, class DQ, class DR>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are<TimeDomain::Discrete, DA, DB, DQ, DR, DB>(A, B, Q, R, nullptr, options);
}

/// DARE with the cross weight S (Nx × Nu; scipy's `s`) of the stage cost ½(xᵀQx + 2xᵀSu + uᵀRu)
/// (eqs. 3.24–3.26):
///   P = AᵀPA − (AᵀPB + S)(R + BᵀPB)⁻¹(BᵀPA + Sᵀ) + Q, with K = (R + BᵀPB)⁻¹(BᵀPA + Sᵀ).
/// Preconditions and failures as `care` with S.
template <class DA, class DB, class DQ, class DR, class DS>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DS>& S, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are<TimeDomain::Discrete>(A, B, Q, R, &S, options);
}

}  // namespace ctrl
