#pragma once
/// \file
/// Stack use measured at run time by painting: words of the unused stack are filled with a
/// pattern, and the lowest word that no longer holds it marks the deepest point reached.

#include <cstdint>

extern "C" std::uint32_t __stack_limit[];

namespace ctrl_fw {

/// The pattern painted into unused stack words.
constexpr std::uint32_t stack_paint = 0xC0FFEE5Au;

/// The current stack pointer.
inline std::uintptr_t stack_pointer() {
  std::uintptr_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

/// Paints the stack from its limit up to just below the current stack pointer.
inline void paint_stack() {
  volatile std::uint32_t* p = __stack_limit;
  const auto end = reinterpret_cast<volatile std::uint32_t*>(stack_pointer() - 16);
  while (p < end)
    *p++ = stack_paint;
}

/// The lowest address whose word is no longer the paint.
inline std::uintptr_t lowest_touched() {
  const volatile std::uint32_t* p = __stack_limit;
  while (*p == stack_paint)
    ++p;
  return reinterpret_cast<std::uintptr_t>(p);
}

/// Bytes of stack that `f()` uses below the caller's stack pointer (the paint is renewed
/// first, so earlier calls do not count).
template <class F>
std::uint32_t stack_used_by(F&& f) {
  const std::uintptr_t top = stack_pointer();
  paint_stack();
  f();
  return static_cast<std::uint32_t>(top - lowest_touched());
}

}  // namespace ctrl_fw
