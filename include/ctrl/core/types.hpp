#pragma once
/// \file
/// Eigen aliases used throughout ctrl. Sizes are template parameters; `ctrl::Dynamic`
/// selects run-time sizes.

#include <Eigen/Core>

namespace ctrl {

/// Run-time size marker, the same value as `Eigen::Dynamic`.
inline constexpr int Dynamic = Eigen::Dynamic;

/// Index type of every Eigen container.
using Index = Eigen::Index;

/// Column vector of N scalars of type T.
template <typename T, int N>
using Vector = Eigen::Matrix<T, N, 1>;

/// Row vector of N scalars of type T.
template <typename T, int N>
using RowVector = Eigen::Matrix<T, 1, N>;

/// R-by-C matrix of scalars of type T (column-major, row-major only for a single row).
template <typename T, int R, int C>
using Matrix = Eigen::Matrix<T, R, C>;

/// N-by-N matrix.
template <typename T, int N>
using SquareMatrix = Eigen::Matrix<T, N, N>;

/// a + b for compile-time sizes, `Dynamic` when either is `Dynamic` (e.g. the stacked (x, u)).
constexpr int size_sum(int a, int b) {
  return a == Dynamic || b == Dynamic ? Dynamic : a + b;
}

/// max(a, b) for compile-time sizes, `Dynamic` when either is `Dynamic`.
constexpr int size_max(int a, int b) {
  return a == Dynamic || b == Dynamic ? Dynamic : (a > b ? a : b);
}

/// k·a for a compile-time size, `Dynamic` when a is `Dynamic`.
constexpr int size_times(int k, int a) {
  return a == Dynamic ? Dynamic : k * a;
}

/// a·b for compile-time sizes, `Dynamic` when either is `Dynamic` (e.g. N stages of Nu inputs).
constexpr int size_product(int a, int b) {
  return a == Dynamic || b == Dynamic ? Dynamic : a * b;
}

/// Double-precision column vector of run-time size.
using VectorXd = Eigen::VectorXd;
/// Double-precision matrix of run-time size.
using MatrixXd = Eigen::MatrixXd;

/// A column of indices of run-time length (states or actions of a discrete policy, pivots).
using IndexVector = Eigen::Matrix<Index, Eigen::Dynamic, 1>;

namespace detail {
/// Blocks template argument deduction for a parameter, so that, for example, a double step
/// size or an Eigen expression is accepted where the scalar or vector type is fixed by another
/// argument.
template <typename T>
struct NonDeduced {
  using type = T;
};
}  // namespace detail

}  // namespace ctrl
