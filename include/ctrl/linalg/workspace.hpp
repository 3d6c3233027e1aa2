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
  /// The workspace over `capacity` scalars at `data`, which the caller owns and keeps alive.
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
  /// Storage of `capacity` scalars (Capacity itself when it is fixed).
  explicit WorkspaceBuffer(Index capacity = Capacity) : data(capacity) {}
  /// The workspace over the whole storage.
  Workspace<Scalar> workspace() { return {data.data(), data.size()}; }
  Vector<Scalar, Capacity> data;  ///< the storage
};

/// Largest fixed workspace, in scalars: 16384 doubles are 128 KiB, Eigen's limit on a fixed-size
/// object.
inline constexpr int max_fixed_workspace = 16384;

/// Capacity c · n² + d · n for a fixed n; `Dynamic` for a dynamic n, and for a fixed one whose
/// buffer would pass `max_fixed_workspace` scalars, whose slow paths then allocate.
constexpr int workspace_capacity(int n, int c, int d) {
  return n == Dynamic || c * n * n + d * n > max_fixed_workspace ? Dynamic : c * n * n + d * n;
}

}  // namespace ctrl
