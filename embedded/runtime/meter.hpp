#pragma once
/// \file
/// The firmware's meter for `scenarios.hpp`: for each measured step, the instruction-counter
/// ticks (total and worst over its calls) and the worst stack use below the caller.

#include <cstdint>
#include <cstring>

#include "runtime/instructions.hpp"
#include "runtime/semihosting.hpp"
#include "runtime/stack.hpp"

namespace ctrl_fw {

/// Per-key totals of the measured steps, for up to `capacity` keys.
class Meter {
 public:
  /// A meter; `after_setup`, when not null, runs at `setup_done` (the arena's freeze in the
  /// programs that have a heap).
  explicit Meter(void (*after_setup)() = nullptr) : after_setup_(after_setup) {}

  /// Called by a scenario once its controller is constructed and set up, before its steps.
  void setup_done() const {
    if (after_setup_ != nullptr) after_setup_();
  }

  /// Runs f once, counting its ticks and its stack use under `key` (a string literal).
  template <class F>
  void measure(const char* key, F&& f) {
    Entry& e = entry(key);
    std::uint32_t ticks = 0;
    const std::uint32_t stack = stack_used_by([&] {
      const std::uint32_t start = InstructionCounter::now();
      f();
      ticks = InstructionCounter::ticks_since(start);
    });
    ++e.calls;
    e.total += ticks;
    if (ticks > e.worst) e.worst = ticks;
    if (stack > e.stack) e.stack = stack;
  }

  /// Writes `key.calls`, `key.ticks`, `key.worst_ticks` and `key.stack` for every key, and the
  /// calibration `ticks.calibration` (ticks of a loop of `calibration.instructions`).
  void report() const {
    const SemihostingSink sink;
    for (int i = 0; i < used_; ++i) {
      const Entry& e = entries_[i];
      line(e.key, ".calls", static_cast<long>(e.calls));
      line(e.key, ".ticks", static_cast<long>(e.total));
      line(e.key, ".worst_ticks", static_cast<long>(e.worst));
      line(e.key, ".stack", static_cast<long>(e.stack));
    }
    constexpr std::uint32_t iterations = 500000;
    sink.count("calibration.instructions", 0, 2L * iterations);
    sink.count("calibration.ticks", 0,
               static_cast<long>(InstructionCounter::calibration_ticks(iterations)));
  }

 private:
  struct Entry {
    const char* key = nullptr;
    std::uint32_t calls = 0;
    std::uint64_t total = 0;
    std::uint32_t worst = 0;
    std::uint32_t stack = 0;
  };
  static constexpr int capacity = 4;

  Entry& entry(const char* key) {
    for (int i = 0; i < used_; ++i)
      if (std::strcmp(entries_[i].key, key) == 0) return entries_[i];
    if (used_ == capacity) {
      write("meter: too many keys\n");
      exit(2);
    }
    entries_[used_].key = key;
    return entries_[used_++];
  }

  static void line(const char* key, const char* suffix, long n) {
    write(key);
    write(suffix);
    write(" 0 ");
    write_int(n);
    write("\n");
  }

  void (*after_setup_)();
  InstructionCounter counter_;
  Entry entries_[capacity];
  int used_ = 0;
};

}  // namespace ctrl_fw
