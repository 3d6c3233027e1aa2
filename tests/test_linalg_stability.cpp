// The Schur-stability certificate of the Riccati solvers: Gelfand's bound on the spectral radius
// by repeated squaring, at every scale of M.
#include <catch2/catch.hpp>
#include <limits>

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
