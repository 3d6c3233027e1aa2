#pragma once
/// \file
/// The two time domains of linear systems and their stable regions.

namespace ctrl {

/// Continuous time (ẋ = Ax + Bu; stable region the open left half-plane, Re λ < 0) or discrete
/// time (x⁺ = Ax + Bu; stable region the open unit disc, |λ| < 1).
enum class TimeDomain { Continuous, Discrete };

}  // namespace ctrl
