/// \file
/// A program that allocates: with the firmware's link options it must not link (the undefined
/// reference to __wrap_malloc is the proof that no heap-free program can reach the heap).

#include "runtime/semihosting.hpp"

int firmware_main() {
  volatile int* value = new int(42);
  ctrl_fw::write_int(*value);
  return 0;
}
