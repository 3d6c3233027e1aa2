#pragma once
/// \file
/// `CTRL_FLATTEN`: inline the whole call tree of a hot fixed-size loop into it.
///
/// GCC stops inlining in a translation unit once the unit has grown by a set fraction
/// (`--param inline-unit-growth`). A program that instantiates a solver at several sizes reaches
/// that limit, and the small fixed-size helpers of the hot loops (Eigen's product and copy
/// loops, `symmetrize`) then stay calls: the 12-state DARE ran 25 % slower in a program with
/// four sizes than in one with a single size. Flattening the few hot loops makes their speed
/// independent of what else the translation unit holds.

#if defined(__GNUC__) || defined(__clang__)
#define CTRL_FLATTEN __attribute__((flatten))
#else
#define CTRL_FLATTEN
#endif
