#pragma once
/// \file
/// The heap of the MPC and iLQR programs, whose controllers reach the heap in code: `Ilqr`
/// keeps its trajectories in std::vector, allocated once at construction, and
/// `LinearMpc::setup` and the dense QP use run-time-sized Eigen matrices and Eigen's GEMV,
/// whose temporaries fall back to the heap above EIGEN_STACK_ALLOCATION_LIMIT. The allocator is a
/// bump arena over a static buffer; `freeze` ends construction, and any allocation after it stops
/// the program with a failure, so the run proves that a solve allocates nothing.

#include <cstddef>

namespace ctrl_fw {

/// Bytes of the arena in use.
std::size_t arena_used();
/// Writes `heap.setup_bytes 0 <bytes in use>`; from then on an allocation stops the program
/// with exit status 4.
void arena_freeze();

}  // namespace ctrl_fw
