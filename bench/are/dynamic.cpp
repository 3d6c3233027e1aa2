// ctrl's solves of bench_are, instantiated for dynamic sizes.

#include "are/ctrl_solve.hpp"

namespace are_bench {

template void bench_ctrl<Eigen::Dynamic, Eigen::Dynamic>(benchmark::State&, const Problem&, bool);

}  // namespace are_bench
