/// \file
/// The construction-time arena of `arena.hpp`, as the __wrap_ functions that the firmware's
/// link options redirect malloc and its kin to.

#include "runtime/arena.hpp"

#include <cstdint>

#include "runtime/semihosting.hpp"

namespace {

constexpr std::size_t arena_bytes = 32 * 1024;
constexpr std::size_t alignment = 16;
alignas(alignment) unsigned char arena[arena_bytes];
std::size_t arena_top = 0;
bool frozen = false;

[[noreturn]] void refuse(const char* why) {
  ctrl_fw::write(why);
  ctrl_fw::exit(4);
}

void* allocate(std::size_t bytes) {
  if (frozen) refuse("heap: allocation after construction\n");
  const std::size_t start = (arena_top + alignment - 1) & ~(alignment - 1);
  if (bytes > arena_bytes - start) refuse("heap: arena exhausted\n");
  arena_top = start + bytes;
  return arena + start;
}

}  // namespace

namespace ctrl_fw {

std::size_t arena_used() {
  return arena_top;
}
void arena_freeze() {
  SemihostingSink{}.count("heap.setup_bytes", 0, static_cast<long>(arena_top));
  frozen = true;
}

}  // namespace ctrl_fw

/// Memory of the arena is released only at reset: `free` accepts every pointer it handed out
/// and does nothing (construction allocates once, and nothing is freed before the program ends).
extern "C" {
void* __wrap_malloc(std::size_t bytes) {
  return allocate(bytes);
}
void __wrap_free(void*) {}
void* __wrap__malloc_r(void*, std::size_t bytes) {
  return allocate(bytes);
}
void* __wrap_calloc(std::size_t count, std::size_t bytes) {
  if (bytes != 0 && count > static_cast<std::size_t>(-1) / bytes) refuse("heap: calloc overflow\n");
  auto* p = static_cast<unsigned char*>(allocate(count * bytes));
  for (std::size_t i = 0; i < count * bytes; ++i)
    p[i] = 0;
  return p;
}
void __wrap__free_r(void*, void*) {}
}
