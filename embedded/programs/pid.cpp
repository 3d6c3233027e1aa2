/// \file
/// Firmware: the PID position loop of `scenarios.hpp` in float.

#include "runtime/meter.hpp"
#include "scenarios.hpp"

int firmware_main() {
  ctrl_fw::Meter meter;
  const int status = ctrl_embedded::pid_scenario<float>(ctrl_fw::SemihostingSink{}, meter);
  meter.report();
  return status;
}
