#pragma once
/// \file
/// Instruction counts from the SysTick timer under QEMU's `-icount shift=0`: with icount, QEMU's
/// virtual clock advances by exactly 1 ns per executed guest instruction, and SysTick, clocked
/// from the 25 MHz system clock of mps2-an386, counts down once per 40 ns, that is once per 40
/// instructions. `calibrate` measures the ratio on a loop of known length instead of assuming
/// it, so the counts stay right if QEMU's clock or the shift change.

#include <cstdint>

namespace ctrl_fw {

/// SysTick as a free-running 24-bit down-counter.
class InstructionCounter {
 public:
  /// Starts SysTick from the processor clock, without its interrupt.
  InstructionCounter() {
    reg(0x14) = 0x00FFFFFFu;  // SYST_RVR: the full 24-bit range
    reg(0x18) = 0;            // SYST_CVR: restart
    reg(0x10) = 0x5u;         // SYST_CSR: ENABLE | CLKSOURCE (processor clock), no TICKINT
  }
  /// Ticks elapsed since `start` (at most 2^24 − 1 of them).
  static std::uint32_t ticks_since(std::uint32_t start) { return (start - now()) & 0x00FFFFFFu; }
  /// The counter's current value.
  static std::uint32_t now() { return reg(0x18); }

  /// Ticks taken by a loop of exactly `2 * iterations` instructions (subs, bne).
  static std::uint32_t calibration_ticks(std::uint32_t iterations) {
    const std::uint32_t start = now();
    asm volatile(
        "1: subs %0, %0, #1\n"
        "   bne 1b\n"
        : "+r"(iterations)
        :
        : "cc");
    return ticks_since(start);
  }

 private:
  static volatile std::uint32_t& reg(std::uint32_t offset) {
    return *reinterpret_cast<volatile std::uint32_t*>(0xE000E000u + offset);
  }
};

}  // namespace ctrl_fw
