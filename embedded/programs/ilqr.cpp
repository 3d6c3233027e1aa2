/// \file
/// Firmware: one Ilqr<float, 2, 1> solve of the pendulum swing-up. The solver's storage comes
/// from the construction-time arena (runtime/arena.hpp), frozen before the solve.

#include "runtime/arena.hpp"
#include "runtime/meter.hpp"
#include "scenarios.hpp"

int firmware_main() {
  static ctrl::Ilqr<float, 2, 1> solver(ctrl_embedded::swing_up_horizon);
  ctrl_fw::Meter meter(ctrl_fw::arena_freeze);
  const int status = ctrl_embedded::ilqr_scenario<float>(solver, ctrl_fw::SemihostingSink{}, meter);
  meter.report();
  return status;
}
