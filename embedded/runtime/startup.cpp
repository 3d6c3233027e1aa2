/// \file
/// Reset and fault handling for the Cortex-M4F of QEMU's mps2-an386: the vector table, a reset
/// handler that enables the FPU, copies .data, zeroes .bss, paints the stack, runs the static
/// constructors and calls the program's `firmware_main`, whose return value becomes QEMU's exit
/// status through semihosting.

#include <cerrno>
#include <cstdint>

#include "runtime/semihosting.hpp"
#include "runtime/stack.hpp"

extern "C" {
extern std::uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_top[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
[[noreturn]] void reset_handler();
[[noreturn]] void fault_handler();
}

/// The program: returns 0 on success, nonzero on a failed check.
int firmware_main();

namespace {

/// CPACR, the coprocessor access control register: CP10 and CP11 (the FPU) get full access.
volatile std::uint32_t& cpacr() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
}

}  // namespace

extern "C" [[noreturn]] void reset_handler() {
  cpacr() |= (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;)
    *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;)
    *dst++ = 0;
  ctrl_fw::paint_stack();
  for (auto init = __preinit_array_start; init < __preinit_array_end; ++init)
    (*init)();
  for (auto init = __init_array_start; init < __init_array_end; ++init)
    (*init)();
  const int status = firmware_main();
  ctrl_fw::exit(status);
}

/// The firmware never returns through exit(): it ends with the semihosting exit call, so the
/// destructors of static objects never run, and registering one keeps nothing.
extern "C" {
void* __dso_handle = nullptr;
int __aeabi_atexit(void*, void (*)(void*), void*) {
  return 0;
}
}

/// The board has no real-time clock: a clock read (std::chrono, as the dense QP's optional
/// time budget does) fails with ENOSYS.
extern "C" int _gettimeofday(struct timeval*, void*) {
  errno = ENOSYS;
  return -1;
}

/// abort (a failed allocation of std::vector, std::terminate): report it and stop with a
/// failure status instead of newlib's signal machinery, which needs an operating system.
extern "C" [[noreturn]] void abort() {
  ctrl_fw::write("abort\n");
  ctrl_fw::exit(5);
}

/// Any fault or unexpected interrupt: report it and stop with a failure status.
extern "C" [[noreturn]] void fault_handler() {
  ctrl_fw::write("fault\n");
  ctrl_fw::exit(3);
}

/// The vector table: the initial stack pointer, the reset handler, and the fault handler for
/// the 14 system exceptions that follow (NMI, HardFault, …, SysTick; SysTick is never enabled
/// as an interrupt).
extern "C" __attribute__((section(".vectors"), used)) void (*const vector_table[16])() = {
    reinterpret_cast<void (*)()>(__stack_top),
    reset_handler,
    fault_handler,
    fault_handler,
    fault_handler,
    fault_handler,
    fault_handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    fault_handler,
    fault_handler,
    nullptr,
    fault_handler,
    fault_handler};
