#pragma once
/// \file
/// The one rule by which every time-indexed policy of ctrl maps a time t to a stage: stage i
/// covers [i·dt, (i+1)·dt), the first stage also covers t < 0, and the last one is held after
/// the horizon.

#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Stage i = ⌊t/dt⌋ of time t for stages of length dt > 0, clamped to 0..stages−1.
///
/// A time within 64·ε·max(1, t/dt) stages below a boundary counts as the next stage, so that
/// t = k·dt computed in floating point maps to stage k rather than k − 1. A NaN t maps to 0.
/// Precondition: stages ≥ 1.
template <typename Scalar>
Index stage_index(Scalar t, Scalar dt, Index stages) {
  const Scalar s = t / dt;
  if (!(s > Scalar(0))) return 0;
  constexpr Scalar allowance = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  const Scalar position = std::floor(s + allowance * (s > Scalar(1) ? s : Scalar(1)));
  const Index last = stages - 1;
  return position >= Scalar(last) ? last : static_cast<Index>(position);
}

}  // namespace ctrl
