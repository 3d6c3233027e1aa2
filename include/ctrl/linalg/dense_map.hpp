#pragma once
/// \file
/// Run-time sized views of dense storage. The numerical kernels that run at most once per solve
/// (eigenvalues, rank tests, the matrix exponential) take these views, so that they are compiled
/// once per scalar type and shared by every fixed size, instead of once per size. A view of a
/// fixed-size matrix points into that matrix and allocates nothing.

#include <Eigen/Core>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// A writable view of a column-major matrix of run-time size.
template <typename Scalar>
using MatrixMap = Eigen::Map<Matrix<Scalar, Dynamic, Dynamic>>;

/// A read-only view of a column-major matrix of run-time size.
template <typename Scalar>
using ConstMatrixMap = Eigen::Map<const Matrix<Scalar, Dynamic, Dynamic>>;

/// A writable view of a vector of run-time size.
template <typename Scalar>
using VectorMap = Eigen::Map<Vector<Scalar, Dynamic>>;

/// The run-time sized view of a plain Eigen matrix or vector (fixed or dynamic size).
template <class Derived>
MatrixMap<typename Derived::Scalar> dynamic_view(Eigen::PlainObjectBase<Derived>& m) {
  static_assert(!Derived::IsRowMajor || Derived::RowsAtCompileTime == 1,
                "column-major storage only");
  return {m.data(), m.rows(), m.cols()};
}

/// The read-only run-time sized view of a plain Eigen matrix or vector.
template <class Derived>
ConstMatrixMap<typename Derived::Scalar> const_view(const Eigen::PlainObjectBase<Derived>& m) {
  static_assert(!Derived::IsRowMajor || Derived::RowsAtCompileTime == 1,
                "column-major storage only");
  return {m.data(), m.rows(), m.cols()};
}

/// The run-time sized vector view of a plain Eigen vector.
template <class Derived>
VectorMap<typename Derived::Scalar> dynamic_vector_view(Eigen::PlainObjectBase<Derived>& v) {
  return {v.data(), v.size()};
}

}  // namespace ctrl
