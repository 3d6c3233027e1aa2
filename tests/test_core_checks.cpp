// The finiteness and scale checks: Eigen's allFinite and the branch-free all_finite agree.
#include <catch2/catch.hpp>
#include <limits>

#include "ctrl/core/checks.hpp"

using Eigen::Matrix3d;
using Eigen::Vector3d;

TEST_CASE("all_finite finds a NaN or an infinity anywhere, in matrices and scalars", "[core]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double big = std::numeric_limits<double>::max();
  // Entries near the overflow threshold: 0·x stays 0, unlike a plain sum.
  Matrix3d m = Matrix3d::Constant(big);
  CHECK(ctrl::all_finite(m));
  CHECK(ctrl::all_finite(m, Vector3d::Zero(), 1.0, 2.0f));
  for (int i = 0; i < 9; ++i)
    for (const double bad : {nan, inf, -inf}) {
      Matrix3d b = m;
      b(i) = bad;
      CHECK_FALSE(ctrl::all_finite(b));
      CHECK_FALSE(ctrl::all_finite(Vector3d::Zero(), b));
      CHECK(ctrl::all_finite(b) == b.allFinite());
    }
  CHECK_FALSE(ctrl::all_finite(m, nan));
  CHECK_FALSE(ctrl::all_finite(inf, m));
  CHECK_FALSE(ctrl::all_finite(m, std::numeric_limits<float>::infinity()));
  CHECK(ctrl::all_finite());
}

TEST_CASE("scale_of is the largest absolute entry", "[core]") {
  Matrix3d m = Matrix3d::Zero();
  CHECK(ctrl::scale_of(m) == 0.0);
  m(1, 2) = -7.5;
  m(2, 0) = 3;
  CHECK(ctrl::scale_of(m) == 7.5);
  CHECK(ctrl::scale_of(Eigen::MatrixXd(0, 0)) == 0.0);
}
