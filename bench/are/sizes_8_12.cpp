// ctrl's solves of bench_are, instantiated for 8×2, 12×1, 12×2.

#include "are/ctrl_solve.hpp"

namespace are_bench {

template void bench_ctrl<8, 2>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<12, 1>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<12, 2>(benchmark::State&, const Problem&, bool);

}  // namespace are_bench
