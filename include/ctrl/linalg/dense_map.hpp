#pragma once
/// \file
/// Run-time sized views of dense storage. The numerical kernels that run at most once per solve
/// (eigenvalues, rank tests, the matrix exponential) take these views, so that they are compiled
/// once per scalar type and shared by every fixed size, instead of once per size. A view of a
/// fixed-size matrix points into that matrix and allocates nothing.

#include <Eigen/Core>
#include <type_traits>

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

/// A read-only view of a vector of run-time size.
template <typename Scalar>
using ConstVectorMap = Eigen::Map<const Vector<Scalar, Dynamic>>;

/// A read-only view of a column-major matrix, or of a block of one, with any column stride.
template <typename Scalar>
using ConstStridedMap = Eigen::Map<const Matrix<Scalar, Dynamic, Dynamic>, 0, Eigen::OuterStride<>>;

/// A writable view of a column-major matrix, or of a block of one, with any column stride.
template <typename Scalar>
using StridedMap = Eigen::Map<Matrix<Scalar, Dynamic, Dynamic>, 0, Eigen::OuterStride<>>;

/// Distance in memory between consecutive columns of m. For a column-major matrix or block it is
/// the outer stride; a single row (a row vector, or a row of a column-major matrix) is flagged
/// row-major by Eigen, and its columns are its inner stride apart.
template <class Derived>
Index column_stride(const Eigen::DenseBase<Derived>& m) {
  return Derived::IsRowMajor ? m.derived().innerStride() : m.derived().outerStride();
}

/// The strided view of a matrix, map or block with direct access (column-major, or one row).
template <class Derived>
ConstStridedMap<typename Derived::Scalar> strided_view(const Eigen::DenseBase<Derived>& m) {
  static_assert(!Derived::IsRowMajor || Derived::RowsAtCompileTime == 1,
                "column-major storage only");
  return {m.derived().data(), m.rows(), m.cols(), Eigen::OuterStride<>(column_stride(m))};
}

/// The writable strided view of a matrix, map or block with direct access (column-major, or one
/// row);
/// takes blocks, which are temporaries, as well as matrices.
template <class M>
StridedMap<typename std::decay_t<M>::Scalar> writable_strided_view(M&& m) {
  static_assert(!std::decay_t<M>::IsRowMajor || std::decay_t<M>::RowsAtCompileTime == 1,
                "column-major storage only");
  return {m.data(), m.rows(), m.cols(), Eigen::OuterStride<>(column_stride(m))};
}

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

/// The read-only run-time sized vector view of a plain Eigen vector.
template <class Derived>
ConstVectorMap<typename Derived::Scalar> const_vector_view(
    const Eigen::PlainObjectBase<Derived>& v) {
  return {v.data(), v.size()};
}

}  // namespace ctrl
