/// \file
/// Firmware: the exercise-4 LinearMpc<float, 2, 1, 3> closed loop. Setup may use the
/// construction-time arena (runtime/arena.hpp), frozen before the first step.

#include "runtime/arena.hpp"
#include "runtime/meter.hpp"
#include "scenarios.hpp"

int firmware_main() {
  static ctrl_embedded::ExerciseMpc<float> mpc;
  ctrl_fw::Meter meter(ctrl_fw::arena_freeze);
  const int status = ctrl_embedded::mpc_scenario<float>(mpc, ctrl_fw::SemihostingSink{}, meter);
  meter.report();
  return status;
}
