#pragma once
/// \file
/// Scratch memory for the run-time sized kernels. A solver with fixed sizes owns a fixed-size
/// buffer (on the stack or in the object) and hands the kernels a `Workspace` over it, from which
/// they take the matrices and vectors they need; so the kernels are compiled once per scalar
/// type and shared by every size, and nothing is allocated on the heap.

#include <Eigen/Core>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"

namespace ctrl {

/// Hands out consecutive pieces of a caller-owned buffer as matrix and vector views. Taking more
/// than the buffer holds is a programming error (an Eigen assertion).
template <typename Scalar>
class Workspace {
 public:
  Workspace(Scalar* data, Index capacity) : data_(data), capacity_(capacity) {}

  /// A rows × cols matrix view of the next free entries (uninitialized).
  MatrixMap<Scalar> matrix(Index rows, Index cols) { return {take(rows * cols), rows, cols}; }
  /// A vector view of the next `size` free entries (uninitialized).
  VectorMap<Scalar> vector(Index size) { return {take(size), size}; }

 private:
  Scalar* take(Index count) {
    eigen_assert(used_ + count <= capacity_ && "workspace too small");
    Scalar* p = data_ + used_;
    used_ += count;
    return p;
  }

  Scalar* data_;
  Index capacity_;
  Index used_ = 0;
};

/// Storage of `Capacity` scalars (run-time sized when Capacity is `Dynamic`) with the workspace
/// over it.
template <typename Scalar, int Capacity>
struct WorkspaceBuffer {
  explicit WorkspaceBuffer(Index capacity = Capacity) : data(capacity) {}
  Workspace<Scalar> workspace() { return {data.data(), data.size()}; }
  Vector<Scalar, Capacity> data;
};

/// Capacity c · n² + d · n for a fixed n; `Dynamic` for a dynamic n, and for a fixed one whose
/// buffer would pass 16384 scalars (Eigen's limit on fixed-size objects is 128 KiB), whose slow
/// paths then allocate.
constexpr int workspace_capacity(int n, int c, int d) {
  return n == Dynamic || c * n * n + d * n > 16384 ? Dynamic : c * n * n + d * n;
}

}  // namespace ctrl
