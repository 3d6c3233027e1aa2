#pragma once
/// \file
/// Options of the algebraic Riccati solvers `care` and `dare`.

#include <cmath>
#include <limits>

#include "ctrl/core/tolerance.hpp"

namespace ctrl {

/// Options of `care` and `dare`.
template <typename Scalar>
struct AreOptions {
  /// Run the precondition checks (symmetry of Q and R, R > 0, Q − N R⁻¹ Nᵀ ≥ 0, the PBH
  /// stabilizability and detectability tests). Turn off only for data known to satisfy them,
  /// e.g. in a hot loop. Sizes and finiteness are always checked, and the result always
  /// passes the final checks (finite, symmetric, stabilizing, small residual). When
  /// Q − N R⁻¹ Nᵀ is certified positive definite, detectability holds and the stabilizability
  /// test runs only if the solve fails (a certified stabilizing P proves it), so checked solves
  /// of such data cost little more than unchecked ones.
  bool check_preconditions = true;
  /// Bound on the number of doubling steps; each squares the convergence factor, so 64 covers
  /// any closed loop that is stable in floating point.
  int max_iterations = 64;
  /// The iteration stops when the relative change r_k = ‖H_{k+1} − H_k‖₁ / ‖H_{k+1}‖₁ is at
  /// most this, or when the next change, predicted from quadratic convergence, would be.
  Scalar tolerance = Scalar(4) * std::numeric_limits<Scalar>::epsilon();
  /// Relative tolerance of the symmetry, definiteness and PBH rank checks.
  Scalar check_tolerance = default_check_tolerance<Scalar>();
  /// The final check accepts P when ‖residual‖₁ ≤ residual_tolerance times the sum of the
  /// 1-norms of the residual's terms (default ε^(1/3), about 6e-6 for double: loose enough for
  /// the ill-conditioned CAREX examples, tight enough to catch a breakdown).
  Scalar residual_tolerance = std::cbrt(std::numeric_limits<Scalar>::epsilon());
};

}  // namespace ctrl
