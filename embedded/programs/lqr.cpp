/// \file
/// Firmware: the LQR design (dlqr in float, on the device) and its closed loop.

#include "runtime/meter.hpp"
#include "scenarios.hpp"

int firmware_main() {
  ctrl_fw::Meter meter;
  const int status = ctrl_embedded::lqr_scenario<float>(ctrl_fw::SemihostingSink{}, meter);
  meter.report();
  return status;
}
