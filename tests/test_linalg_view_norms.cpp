// The norms on run-time sized views that the QP and the MPC checks use: the largest entry, the
// ∞-norm, and the overflow-safe Euclidean norm of a row, against closed forms and Eigen.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/linalg/view_norms.hpp"

using Eigen::MatrixXd;

TEST_CASE("max_abs and norm_inf read a view of any shape", "[linalg]") {
  MatrixXd m(2, 3);
  m << 1, -7, 2, -3, 4, -5;
  CHECK(ctrl::max_abs<double>(ctrl::const_view(m)) == 7);
  CHECK(ctrl::norm_inf<double>(ctrl::const_view(m)) == 12);  // |−3| + 4 + |−5|
  const MatrixXd empty(0, 3);
  CHECK(ctrl::max_abs<double>(ctrl::const_view(empty)) == 0);
  CHECK(ctrl::norm_inf<double>(ctrl::const_view(empty)) == 0);
}

TEST_CASE("row_norm is the Euclidean norm of a row without overflow or underflow", "[linalg]") {
  const double tiny = std::numeric_limits<double>::denorm_min();
  MatrixXd m(5, 2);
  m << 3, -4,              // 5
      3e200, 4e200,        // 5e200, whose squares overflow
      3e-170, -4e-170,     // 5e-170, whose squares underflow
      3 * tiny, 4 * tiny,  // 5 denormals: the reciprocal of the scale overflows
      0, 0;
  const auto norm = [&](Eigen::Index i) { return ctrl::row_norm<double>(ctrl::const_view(m), i); };
  CHECK(norm(0) == Approx(5).epsilon(1e-15));
  CHECK(norm(1) == Approx(5e200).epsilon(1e-15));
  CHECK(norm(2) == Approx(5e-170).epsilon(1e-15));
  CHECK(norm(3) == 5 * tiny);
  CHECK(norm(4) == 0);
  for (Eigen::Index i = 0; i < 4; ++i)  // Eigen's blocked, scaled norm agrees
    CHECK(norm(i) == Approx(m.row(i).stableNorm()).epsilon(1e-15));
  const MatrixXd wide = MatrixXd::Random(1, 50);
  CHECK(ctrl::row_norm<double>(ctrl::const_view(wide), 0) == Approx(wide.norm()).epsilon(1e-14));
}
