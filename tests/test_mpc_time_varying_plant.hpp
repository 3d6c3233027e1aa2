#pragma once
// The time-varying plant of the TimeVaryingMpc tests (test_mpc_time_varying_mpc.cpp and its float
// counterpart), in double.

#include <Eigen/Core>
#include <cmath>

namespace ctrl_test {

/// Stage k of a pendulum-like oscillator whose stiffness and input gain drift along the horizon,
/// with a push c (an affine term).
struct TimeVaryingStage {
  Eigen::Matrix2d A;
  Eigen::Vector2d B, c;
};

inline TimeVaryingStage time_varying_stage(int k) {
  const double w = 1.0 + 0.1 * k, b = 0.1 + 0.01 * k;
  TimeVaryingStage s;
  s.A << 1, 0.1, -0.1 * w, 0.98;
  s.B << 0.005, b;
  s.c << 0.002, -0.01 * std::sin(0.5 * k);
  return s;
}

}  // namespace ctrl_test
