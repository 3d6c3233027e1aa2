// The Schur-stability certificate of the Riccati solvers: Gelfand's bound on the spectral radius
// by repeated squaring, at every scale of M.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/linalg/balance.hpp"
#include "ctrl/linalg/stability.hpp"

using M2 = Eigen::Matrix2d;

TEST_CASE("the stability certificate decides by the spectral radius, whatever the scale of M",
          "[linalg]") {
  const auto stable = [](double a, double b, double d) {
    M2 M;
    M << a, b, 0, d;
    return ctrl::certified_schur_stable<double, 2>(M);
  };
  CHECK(stable(0, 0, 0));
  CHECK(stable(0.5, 0.3, -0.9));
  CHECK(stable(0.999, 1, 0.999));  // 14 squarings: ‖M^k‖ ≈ k·0.999^k
  CHECK_FALSE(stable(1, 0, 0.5));
  CHECK_FALSE(stable(-1.001, 1, 0));
  // Norms whose squares overflow, which the power-of-two rescaling absorbs (without it the first
  // two would fail), and a tiny one.
  CHECK(stable(0.5, 1e80, 0.5));
  CHECK(stable(0.5, 1e200, 0.25));
  CHECK_FALSE(stable(1.0001, 1e80, 0.5));
  CHECK(stable(1e-200, 1e-200, 1e-200));
  M2 big;
  big << 1e200, 0, 0, -0.5e200;
  CHECK_FALSE(ctrl::certified_schur_stable<double, 2>(big));
  CHECK_FALSE(stable(std::numeric_limits<double>::quiet_NaN(), 0, 0));
}

TEST_CASE("with a margin the certificate proves rho(M) <= 1 - margin and no more", "[linalg]") {
  // The squaring budget: 2^(-1/2^j) <= 1 - margin, so ln 2 / 2^j >= -ln(1 - margin).
  CHECK(ctrl::schur_certificate_squarings(0.0) == ctrl::schur_certificate_max_squarings);
  CHECK(ctrl::schur_certificate_squarings(0.5) == 0);   // 2^-1 = 1 - 0.5
  CHECK(ctrl::schur_certificate_squarings(0.25) == 1);  // 2^-1/2 = 0.707 <= 0.75 < 2^-1/4
  for (const double margin : {1e-3, 1e-6, 1.5e-8, 1e-12}) {
    const int j = ctrl::schur_certificate_squarings(margin);
    CHECK(std::pow(2.0, -1.0 / std::ldexp(1.0, j)) <= 1 - margin);
    CHECK(std::pow(2.0, -1.0 / std::ldexp(1.0, j + 1)) > 1 - margin);
  }
  CHECK(ctrl::schur_certificate_squarings(1.0) == -1);  // nothing is in a disc of radius 0
  const auto certified = [](double rho, double margin) {
    M2 M;
    M << rho, 0.25, 0, 0.5 * rho;  // spectral radius rho, with a nonnormal part
    return ctrl::certified_schur_stable<double, 2>(M, margin);
  };
  // Well inside the margin: certified; on the wrong side: not, though rho < 1.
  CHECK(certified(0.99, 1e-3));
  CHECK_FALSE(certified(1 - 1e-4, 1e-3));
  CHECK(certified(1 - 1e-6, 1.5e-8));
  // A mode that rounding put a hair inside the unit circle (the unstabilizable DARE of the fuzz
  // finding): the unguarded certificate accepts it, the DARE's default margin of 64 eps does not,
  // while a genuine margin of 1e-13 (CAREX 2.8 has 1.9e-13) still passes it.
  CHECK(certified(1 - 1e-14, 0.0));
  const double margin = 64 * std::numeric_limits<double>::epsilon();
  CHECK_FALSE(certified(1 - 1e-15, margin));
  CHECK(certified(1 - 1e-13, margin));
}

TEST_CASE("entries spanning the exponent range are balanced, not flushed (fuzz finding)",
          "[linalg]") {
  // Eigenvalues ±i·√(5.8e303 · 3.1e-294) = ±1.35e5i: unstable. Rescaling by the norm flushed
  // 3.1e-294 to 0 and left a nilpotent matrix, which the certificate accepted.
  M2 M;
  M << 0, -5.8290068230832785e+303, 3.132204800834629e-294, 2.7292063797921126e-190;
  CHECK_FALSE(ctrl::certified_schur_stable<double, 2>(M));
  // Scaled down by 1e6 in the product of the off-diagonal pair: ±1.35e-1i, stable.
  M(1, 0) *= 1e-12;
  CHECK(ctrl::certified_schur_stable<double, 2>(M));
  // The balancing itself: an exact similarity (trace and determinant kept to rounding) with
  // off-diagonal entries within a factor of 4 of each other.
  M2 B = M;
  ctrl::balance_in_place(B);
  CHECK(B(0, 0) == M(0, 0));
  CHECK(B(1, 1) == M(1, 1));
  CHECK(B(0, 1) * B(1, 0) == Approx(M(0, 1) * M(1, 0)).epsilon(1e-15));
  CHECK(std::abs(B(0, 1) / B(1, 0)) <= 4);
  CHECK(std::abs(B(0, 1) / B(1, 0)) >= 0.25);
}
