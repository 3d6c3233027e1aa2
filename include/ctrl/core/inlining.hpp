#pragma once
/// \file
/// Where a hot loop's helpers are compiled: `CTRL_NOINLINE` keeps a rarely taken branch out of
/// the loop's function, `CTRL_SPEED_INLINE` puts a helper called from several places into each
/// of them when the program is optimized for speed, and keeps one shared copy when it is
/// optimized for size (`-Os`, the firmware).
///
/// GCC inlines a function called once into its caller (`-finline-functions-called-once`), so a
/// helper that runs only on some iterations still grows the loop around it: the dense QP's
/// row-value updates, inlined, cost its shifted MPC steps at N = 20 about 5 % at -O2 even when
/// they did not run. Its full row evaluation, called from four places, is 160 bytes of the
/// firmware's MPC step as one copy, and as a call made the native build's warm steps at N = 20
/// about 10 % slower.

#if defined(__GNUC__) || defined(__clang__)
#define CTRL_NOINLINE __attribute__((noinline))
#if defined(__OPTIMIZE_SIZE__)
#define CTRL_SPEED_INLINE
#else
#define CTRL_SPEED_INLINE __attribute__((always_inline)) inline
#endif
#else
#define CTRL_NOINLINE
#define CTRL_SPEED_INLINE
#endif
