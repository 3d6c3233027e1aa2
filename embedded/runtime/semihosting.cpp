/// \file
/// The semihosting calls of `semihosting.hpp`.

#include "runtime/semihosting.hpp"

#include <cstring>

namespace ctrl_fw {
namespace {

constexpr std::uint32_t sys_write0 = 0x04;
constexpr std::uint32_t sys_exit_extended = 0x20;
constexpr std::uint32_t adp_stopped_application_exit = 0x20026;

/// One semihosting call: operation in r0, argument in r1, result in r0.
std::uint32_t semihost(std::uint32_t operation, const void* argument) {
  register std::uint32_t r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) {
  semihost(sys_write0, text);
}

void write_int(long value) {
  char buffer[24];
  char* p = buffer + sizeof buffer;
  *--p = '\0';
  unsigned long magnitude = value < 0 ? 0ul - static_cast<unsigned long>(value) : value;
  do {
    *--p = static_cast<char>('0' + magnitude % 10);
    magnitude /= 10;
  } while (magnitude != 0);
  if (value < 0) *--p = '-';
  write(p);
}

void write_bits(float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  char buffer[9];
  for (int i = 0; i < 8; ++i)
    buffer[i] = "0123456789abcdef"[(bits >> (28 - 4 * i)) & 0xFu];
  buffer[8] = '\0';
  write(buffer);
}

void exit(int status) {
  const std::uint32_t block[2] = {adp_stopped_application_exit, static_cast<std::uint32_t>(status)};
  for (;;)
    semihost(sys_exit_extended, block);
}

}  // namespace ctrl_fw
