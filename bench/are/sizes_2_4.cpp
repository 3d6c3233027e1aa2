// ctrl's solves of bench_are, instantiated for 2×1, 2×2, 4×1, 4×2.

#include "are/ctrl_solve.hpp"

namespace are_bench {

template void bench_ctrl<2, 1>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<2, 2>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<4, 1>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<4, 2>(benchmark::State&, const Problem&, bool);

}  // namespace are_bench
