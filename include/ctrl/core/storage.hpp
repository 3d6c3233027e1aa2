#pragma once
/// \file
/// Where a solver keeps a member matrix whose size is known at compile time: inline, as an
/// Eigen fixed-size matrix, when it fits Eigen's limit for fixed-size objects
/// (EIGEN_STACK_ALLOCATION_LIMIT bytes, 128 KiB unless the program defines it otherwise), and
/// on the heap otherwise, sized once when its owner is set up. So a long horizon or a large
/// system compiles with Eigen's default settings (a fixed-size member above the limit is a
/// compile error in Eigen), and a step allocates nothing either way.

#include <cstddef>
#include <type_traits>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Whether a rows × cols matrix of Scalar is kept inline: both sizes fixed, and the matrix
/// within EIGEN_STACK_ALLOCATION_LIMIT bytes (any size when the program sets the limit to 0,
/// as Eigen does).
template <typename Scalar>
constexpr bool fits_inline(int rows, int cols) {
  if (rows == Dynamic || cols == Dynamic) return false;
#if EIGEN_STACK_ALLOCATION_LIMIT
  return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * sizeof(Scalar) <=
         static_cast<std::size_t>(EIGEN_STACK_ALLOCATION_LIMIT);
#else
  return true;
#endif
}

namespace detail {
/// The compile-time rows (`rows_dimension`) or columns of a `StorageMatrix`: both as given when
/// the matrix fits inline or already has a run-time size (a run-time column count with a fixed
/// row count keeps the rows fixed, so a column of it is a fixed-size vector); otherwise the
/// larger one becomes run-time, which puts the storage on the heap.
constexpr int storage_dimension(bool fits, int own, int other, bool rows_dimension) {
  if (fits || own == Dynamic || other == Dynamic) return own;
  return own < other || (own == other && rows_dimension) ? own : Dynamic;
}
}  // namespace detail

/// A Rows × Cols member matrix: `Matrix<Scalar, Rows, Cols>` when it fits inline, with its
/// larger dimension run-time sized otherwise (on the heap; the owner sizes it at setup).
template <typename Scalar, int Rows, int Cols>
using StorageMatrix =
    Eigen::Matrix<Scalar,
                  detail::storage_dimension(fits_inline<Scalar>(Rows, Cols), Rows, Cols, true),
                  detail::storage_dimension(fits_inline<Scalar>(Rows, Cols), Cols, Rows, false)>;

/// A member column vector of Rows entries, inline or on the heap as `StorageMatrix` says.
template <typename Scalar, int Rows>
using StorageVector = StorageMatrix<Scalar, Rows, 1>;

/// Workspace of a per-step loop: a local vector for fixed sizes (which the compiler keeps in
/// registers or on the stack) and a reference to the owner's member, sized at setup, for
/// run-time sizes (no allocation). Obtain one with `scratch(member)`.
template <class V>
using Scratch = std::conditional_t<V::SizeAtCompileTime == Dynamic, V&, V>;

/// The workspace of `Scratch`: `member` itself for run-time sizes, a fresh local otherwise.
template <class V>
Scratch<V> scratch(V& member) {
  if constexpr (V::SizeAtCompileTime == Dynamic) {
    return member;
  } else {
    return V();
  }
}

}  // namespace ctrl
