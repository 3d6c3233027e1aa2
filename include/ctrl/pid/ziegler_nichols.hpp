#pragma once
/// \file
/// The classic Ziegler–Nichols ultimate-sensitivity table (Ziegler and Nichols, 1942), the
/// heuristic starting point for PID gains that section 3.1.1 mentions. Measure the ultimate
/// gain Ku (the proportional gain at which the loop oscillates steadily) and the period Tu of
/// that oscillation, then read the gains off the table. The result is aggressive (a quarter
/// amplitude decay) and is meant to be refined, not used as is.

#include <cmath>

#include "ctrl/core/status.hpp"
#include "ctrl/pid/pid.hpp"

namespace ctrl {

/// Which rows of the Ziegler–Nichols table to use.
enum class ZieglerNicholsType {
  P,    ///< kp = 0.5 Ku
  PI,   ///< kp = 0.45 Ku, Ti = Tu / 1.2
  PID,  ///< kp = 0.6 Ku, Ti = Tu / 2, Td = Tu / 8
};

/// PID parameters from the ultimate gain ku and period tu by the classic table, in the
/// parallel form of eq. 3.3: ki = kp / Ti and kd = kp Td. The other fields keep their defaults.
/// InvalidInput unless ku > 0 and tu > 0, both finite.
template <typename Scalar>
Result<PidParams<Scalar>> ziegler_nichols(Scalar ku, Scalar tu, ZieglerNicholsType type) {
  if (!std::isfinite(ku) || !std::isfinite(tu) || !(ku > 0) || !(tu > 0))
    return Result<PidParams<Scalar>>(Status::InvalidInput,
                                     "ultimate gain and period must be positive and finite");
  PidParams<Scalar> p;
  switch (type) {
    case ZieglerNicholsType::P:
      p.kp = Scalar(0.5) * ku;
      break;
    case ZieglerNicholsType::PI:
      p.kp = Scalar(0.45) * ku;
      p.ki = p.kp / (tu / Scalar(1.2));
      break;
    case ZieglerNicholsType::PID:
      p.kp = Scalar(0.6) * ku;
      p.ki = p.kp / (tu / Scalar(2));
      p.kd = p.kp * (tu / Scalar(8));
      break;
  }
  return Result<PidParams<Scalar>>(p);
}

}  // namespace ctrl
