#pragma once
/// \file
/// The argument check shared by every QP and MPC entry point: the one rule for a pair of
/// bounds.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl::detail {

/// The rule for a pair of bounds lo ≤ v ≤ hi of the QPs and MPCs: neither is NaN, lo ≤ hi, lo
/// is not +∞ and hi is not −∞ (infinite bounds on the open side are allowed: no constraint).
template <typename Scalar>
bool valid_bound_pair(Scalar lo, Scalar hi) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  return !std::isnan(lo) && !std::isnan(hi) && lo <= hi && lo != inf && hi != -inf;
}

/// `InvalidInput` with `message` (which names the arguments) unless every pair (lo_i, hi_i)
/// passes `valid_bound_pair`; the sizes must agree (the caller checks them). Run-time views, so
/// that it is compiled once per scalar type.
template <typename Scalar>
Outcome check_bounds(ConstVectorMap<Scalar> lo, ConstVectorMap<Scalar> hi, const char* message) {
  for (Index i = 0; i < lo.size(); ++i)
    if (!valid_bound_pair(lo(i), hi(i))) return {Status::InvalidInput, message};
  return {};
}

}  // namespace ctrl::detail
