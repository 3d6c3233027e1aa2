#pragma once
/// \file
/// Output and exit through ARM semihosting (`bkpt 0xAB`), which QEMU serves on its standard
/// output with `-semihosting-config enable=on,target=native`. Numbers are formatted here, with
/// no allocation: newlib's printf family needs a heap and the system calls this firmware does
/// not have.

#include <cstdint>

namespace ctrl_fw {

/// Writes a NUL-terminated string (SYS_WRITE0).
void write(const char* text);
/// Writes a signed integer in decimal.
void write_int(long value);
/// Writes the IEEE-754 bits of a float as 8 hex digits: exact, so the host compares the very
/// value the firmware computed.
void write_bits(float value);
/// Ends the run with `status` as QEMU's exit status (SYS_EXIT_EXTENDED with
/// ADP_Stopped_ApplicationExit).
[[noreturn]] void exit(int status);

/// The sink the scenarios of `scenarios.hpp` write to: one line `key index value` per result,
/// the value as float bits (`key index 0x…`), or as a decimal integer for counts.
struct SemihostingSink {
  /// One computed value.
  void value(const char* key, long index, float v) const {
    write(key);
    write(" ");
    write_int(index);
    write(" 0x");
    write_bits(v);
    write("\n");
  }
  /// One count (iterations, instructions, bytes).
  void count(const char* key, long index, long n) const {
    write(key);
    write(" ");
    write_int(index);
    write(" ");
    write_int(n);
    write("\n");
  }
};

}  // namespace ctrl_fw
