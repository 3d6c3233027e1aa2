#pragma once
/// \file
/// Certificate that every eigenvalue of a square matrix lies in the open unit disc (Schur
/// stability), from Gelfand's formula ρ(M) ≤ ‖M^(2^j)‖^(1/2^j): no eigenvalues are computed,
/// only a few squarings, and a `true` is a proof up to the rounding of those products.

#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/balance.hpp"
#include "ctrl/linalg/products.hpp"

namespace ctrl {

/// Most squarings `certified_schur_stable` tries: after j squarings the bound certifies
/// ρ(M) < 2^(−1/2^j), so 64 of them reach ρ within about 2⁻⁶⁴·ln 2 of 1, below the resolution
/// of any floating-point spectral radius; a matrix closer to the boundary is not certified.
inline constexpr int schur_certificate_max_squarings = 64;

/// Squarings after which the bound ‖M^(2^j)‖₁ < ½ still proves ρ(M) ≤ 1 − margin:
/// the largest j with 2^(−1/2^j) ≤ 1 − margin, capped at `schur_certificate_max_squarings`.
template <typename Scalar>
int schur_certificate_squarings(Scalar margin) {
  if (!(margin > Scalar(0))) return schur_certificate_max_squarings;
  if (!(margin < Scalar(1))) return -1;
  const Scalar j = std::floor(std::log2(std::log(Scalar(2)) / -std::log1p(-margin)));
  return j < Scalar(schur_certificate_max_squarings) ? static_cast<int>(j)
                                                     : schur_certificate_max_squarings;
}

/// True when every eigenvalue of M lies in the disc of radius 1 − margin, by
/// ρ(M) ≤ ‖M^(2^j)‖₁^(1/2^j): M is squared until ‖M^(2^j)‖₁ < 1/2, for at most
/// `schur_certificate_squarings(margin)` squarings. To keep the squares from overflowing or
/// underflowing, M is scaled by a power of two (exactly) whenever its norm leaves [2^−e, 2^e], e
/// a quarter of the exponent range; the scale is carried in the threshold the norm is compared
/// with. Rescaling is rare, so each step costs one product and one norm. False when the bound
/// does not fall below ½ in time (ρ(M) above 1 − margin, or, with margin 0, within about
/// 2⁻⁶⁴·ln 2 of 1 or above it), or on a non-finite entry.
///
/// A margin matters where rounding decides: a mode at exactly 1 that no gain moves (an
/// uncontrollable unit eigenvalue) computes as 1 − O(ε) and would pass the unguarded test.
///
/// M is balanced first (`balance_in_place`, an exact similarity), and a rescaling that would
/// push a nonzero entry below the smallest normal number ends in false: scaling
/// [[0, −5.8e303], [3.1e-294, 2.7e-190]] (eigenvalues ±1.35e5i) by its norm flushed the small
/// entry to 0 and left a nilpotent matrix that passed.
template <typename Scalar, int Nx>
bool certified_schur_stable(SquareMatrix<Scalar, Nx> M, Scalar margin = Scalar(0)) {
  const int squarings = schur_certificate_squarings(margin);
  balance_in_place(M);
  SquareMatrix<Scalar, Nx> square(M.rows(), M.cols());
  const Scalar high = std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 4);
  const Scalar low = Scalar(1) / high;
  Scalar log2_scale = Scalar(0);  // M^(2^j) = 2^log2_scale · M
  Scalar threshold = Scalar(0.5);  // 2^(−1 − log2_scale): ‖M^(2^j)‖₁ < ½ ⇔ ‖M‖₁ < threshold
  for (int j = 0; j <= squarings; ++j) {
    const Scalar norm = norm1(M);
    if (!(norm < std::numeric_limits<Scalar>::infinity())) return false;
    if (norm == Scalar(0) || norm < threshold) return true;
    if (j == squarings) return false;
    if (norm > high || norm < low) {
      int exponent = 0;
      std::frexp(norm, &exponent);
      const Scalar factor = std::ldexp(Scalar(1), -exponent);
      for (Index column = 0; column < M.cols(); ++column)
        for (Index row = 0; row < M.rows(); ++row)
          if (M(row, column) != Scalar(0) &&
              std::abs(M(row, column)) * factor < std::numeric_limits<Scalar>::min())
            return false;
      M *= factor;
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
