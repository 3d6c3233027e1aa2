#pragma once
// Checks shared by the MPC targets' oracles: a bound met up to rounding, the terminal stage,
// and a reported cost against the cost of the plan recomputed by the oracle.
#include <algorithm>
#include <cmath>

#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace ctrl_fuzz {

/// value > bound beyond rounding: relative to the bound and to the size of the terms that
/// make up the value (a constraint on states of size 1e78 is met to about 1e62, a row with
/// coefficients of 1e40 to about 1e34).
inline bool above(double value, double bound, double terms = 0) {
  const double b = std::isfinite(bound) ? std::abs(bound) : 0.0;
  return value > bound + 1e-6 * std::max({1.0, b, terms});
}

/// value outside [lo, hi] beyond rounding (`above` on either side).
inline bool outside(double value, double lo, double hi, double terms = 0) {
  return above(value, hi, terms) || above(-value, -lo, terms);
}

/// The terminal stage of a plan, with d = x_N − x_ref,N: ‖d‖∞ within the terminal radius up to
/// rounding of the states' size, and ½dᵀQf d added to the recomputed cost (its magnitude to
/// `scale`).
template <class Vector, class Matrix>
void check_terminal(const char* target, const Vector& d, double radius, double states_scale,
                    const Matrix& Qf, double& cost, double& scale) {
  if (above(d.cwiseAbs().maxCoeff(), radius, states_scale))
    wrong_success(target, "the terminal state leaves the terminal set");
  cost += 0.5 * d.dot(Qf * d);
  scale += 0.5 * std::abs(d.dot(Qf * d));
}

/// The plan's cost as the oracle recomputed it against the one the controller reported, to
/// 1e-8 of `scale` (the sum of the terms' magnitudes); the miss is recorded as `measure`.
inline void check_reported_cost(const char* target, const char* measure, double cost, double scale,
                                double reported) {
  if (std::abs(cost - reported) > 1e-8 * scale)
    wrong_success(target, "the reported cost is not the cost of the plan");
  Stats::get().measure(measure, std::abs(cost - reported) / scale);
}

}  // namespace ctrl_fuzz
