// ctrl's solves of bench_are, instantiated for 5×1, 5×2, 8×1.

#include "are/ctrl_solve.hpp"

namespace are_bench {

template void bench_ctrl<5, 1>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<5, 2>(benchmark::State&, const Problem&, bool);
template void bench_ctrl<8, 1>(benchmark::State&, const Problem&, bool);

}  // namespace are_bench
