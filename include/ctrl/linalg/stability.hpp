#pragma once
/// \file
/// Certificate that every eigenvalue of a square matrix lies in the open unit disc (Schur
/// stability), from Gelfand's formula ρ(M) ≤ ‖M^(2^j)‖^(1/2^j): no eigenvalues are computed,
/// only a few squarings, and a `true` is a proof up to the rounding of those products.

#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/products.hpp"

namespace ctrl {

/// True when every eigenvalue of M lies in the open unit disc, by ρ(M) ≤ ‖M^(2^j)‖₁^(1/2^j): M is
/// squared until ‖M^(2^j)‖₁ < 1/2. To keep the squares from overflowing or underflowing, M is
/// scaled by a power of two (exactly) whenever its norm leaves [2^−e, 2^e], e a quarter of the
/// exponent range; the scale is carried in the threshold the norm is compared with. Rescaling is
/// rare, so each step costs one product and one norm. False when the bound does not fall below
/// ½ within 64 squarings (ρ(M) within about 2⁻⁶⁴·ln 2 of 1, or above it), or on a non-finite
/// entry.
template <typename Scalar, int Nx>
bool certified_schur_stable(SquareMatrix<Scalar, Nx> M) {
  SquareMatrix<Scalar, Nx> square(M.rows(), M.cols());
  const Scalar high = std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 4);
  const Scalar low = Scalar(1) / high;
  Scalar log2_scale = Scalar(0);  // M^(2^j) = 2^log2_scale · M
  Scalar threshold = Scalar(0.5);  // 2^(−1 − log2_scale): ‖M^(2^j)‖₁ < ½ ⇔ ‖M‖₁ < threshold
  for (int j = 0; j < 64; ++j) {
    const Scalar norm = norm1(M);
    if (!(norm < std::numeric_limits<Scalar>::infinity())) return false;
    if (norm == Scalar(0) || norm < threshold) return true;
    if (norm > high || norm < low) {
      int exponent = 0;
      std::frexp(norm, &exponent);
      M *= std::ldexp(Scalar(1), -exponent);
      log2_scale += Scalar(exponent);
      threshold = std::exp2(Scalar(-1) - log2_scale);
    }
    multiply(square, M, M);
    M = square;
    log2_scale *= Scalar(2);
    threshold = Scalar(2) * threshold * threshold;
  }
  return false;
}

}  // namespace ctrl
