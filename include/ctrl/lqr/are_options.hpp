#pragma once
/// \file
/// Options of the algebraic Riccati solvers `care` and `dare`, and the fixed constants of their
/// algorithm.

#include <cmath>
#include <limits>

#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// Options of `care` and `dare`.
template <typename Scalar>
struct AreOptions {
  /// Run the precondition checks (symmetry of Q and R, R > 0, Q − S R⁻¹ Sᵀ ≥ 0, the PBH
  /// stabilizability and detectability tests). Turn off only for data known to satisfy them,
  /// e.g. in a hot loop. Sizes and finiteness are always checked, and the result always
  /// passes the final checks (finite, symmetric, stabilizing, small residual). When
  /// Q − S R⁻¹ Sᵀ is certified positive definite, detectability holds and the stabilizability
  /// test runs only if the solve fails (a certified stabilizing P proves it), so checked solves
  /// of such data cost little more than unchecked ones.
  bool check_preconditions = true;
  /// Bound on the number of doubling steps; each squares the convergence factor, so 64 covers
  /// any closed loop that is stable in floating point.
  Index max_iterations = 64;
  /// The iteration stops when the relative change r_k = ‖H_{k+1} − H_k‖₁ / ‖H_{k+1}‖₁ is at
  /// most this, or when the next change, predicted from quadratic convergence, would be.
  Scalar tolerance = Scalar(4) * std::numeric_limits<Scalar>::epsilon();
  /// Relative tolerance of the symmetry, definiteness and PBH rank checks.
  Scalar check_tolerance = default_check_tolerance<Scalar>();
  /// The final check accepts P when ‖residual‖₁ ≤ residual_tolerance times the sum of the
  /// 1-norms of the residual's terms (default ε^(1/3), about 6e-6 for double: loose enough for
  /// the ill-conditioned CAREX examples, tight enough to catch a breakdown). With a cross term
  /// the terms are those of the form the residual is evaluated in: for the CARE the original
  /// equation; for the DARE the reduced one (Ā = A − BR⁻¹Sᵀ, Q̄ = Q − SR⁻¹Sᵀ), or, with cond(R)
  /// above 10⁴, the original one in a wider type.
  Scalar residual_tolerance = std::cbrt(std::numeric_limits<Scalar>::epsilon());
  /// The final check certifies ρ(A − BK) ≤ 1 − stability_margin (for the CARE, the same bound
  /// on the Cayley transform of A − BK). The default 64ε (1.4e-14 for double) is well above the
  /// rounding that puts an uncontrollable mode at exactly 1 a hair inside the unit circle, so
  /// such a pair is never reported solved, and below the closest genuine margin of the CAREX
  /// and DAREX collections (1.9e-13, CAREX 2.8); a closed loop closer to the boundary than the
  /// margin is reported as `NumericalFailure`. 0 accepts anything certified inside the circle.
  Scalar stability_margin = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
};

namespace detail {

/// The fixed constants of the ARE solver, in one place. They shape the algorithm, not its
/// accuracy contract (that is `AreOptions`), and are not meant to be tuned per problem.
struct AreConstants {
  /// Largest fixed state count for which a doubling step inverts W = I + G_k H_k explicitly by
  /// Gauss–Jordan instead of solving with its LU factors (doubling.hpp).
  static constexpr int explicit_inverse_max_size = 16;
  /// cond(R), estimated by the squared ratio of the extreme diagonal entries of its Cholesky
  /// factor, above which the CARE residual is evaluated in the wider type (riccati_reduction.hpp).
  static constexpr double wide_residual_condition = 1e4;
  /// Most defect-correction steps taken after the doubling (care_refinement.hpp,
  /// dare_refinement.hpp).
  static constexpr int refinement_steps = 2;
  /// A correction step that leaves the residual above this fraction of its previous value has
  /// reached the rounding floor and ends the refinement.
  static constexpr double refinement_floor_ratio = 0.1;
  /// A Newton correction of the CARE that makes the residual more than this factor larger is
  /// taken for inaccurate, and the Riccati correction is tried instead.
  static constexpr double newton_inaccurate_growth = 10;
  /// The DARE is refined when its residual exceeds this many times n·ε of its terms (the
  /// rounding of a sum of n products).
  static constexpr int dare_refine_above_n_eps = 4;
};

}  // namespace detail

}  // namespace ctrl
