#pragma once
/// \file
/// Explicit inverse of a square matrix, for the doubling iterations of the Riccati and Lyapunov
/// solvers, whose steps each need an inverse times a few matrices: Gauss–Jordan elimination at
/// small fixed sizes, LU otherwise.

#include "ctrl/core/checks.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/lu.hpp"

namespace ctrl {

/// Inverts M in place by Gauss–Jordan elimination with partial pivoting: n rank-one updates of
/// the whole matrix (column operations, contiguous in column-major storage), about n³
/// multiply-adds, where an LU factorization followed by two triangular solves with n right-hand
/// sides is slower at small sizes. False on a zero pivot or a non-finite result (M is then
/// overwritten). Fixed or dynamic sizes; allocates nothing with fixed sizes.
template <typename Scalar, int Nx>
bool invert_in_place(SquareMatrix<Scalar, Nx>& M) {
  const Index n = M.rows();
  Eigen::Matrix<Index, Nx, 1> pivots(n);
  Vector<Scalar, Nx> multipliers(n);
  RowVector<Scalar, Nx> pivot_row(n);
  for (Index k = 0; k < n; ++k) {
    Index p = k;
    M.col(k).tail(n - k).cwiseAbs().maxCoeff(&p);
    p += k;
    pivots(k) = p;
    if (M(p, k) == Scalar(0)) return false;
    if (p != k) M.row(k).swap(M.row(p));
    const Scalar d = Scalar(1) / M(k, k);
    pivot_row = d * M.row(k);
    pivot_row(k) = d;
    multipliers = M.col(k);
    multipliers(k) = Scalar(0);
    M.col(k).setZero();
    M.noalias() -= multipliers * pivot_row;
    M.row(k) = pivot_row;
  }
  for (Index k = n - 1; k >= 0; --k)
    if (pivots(k) != k) M.col(k).swap(M.col(pivots(k)));
  return all_finite(M);
}

/// Largest fixed order `invert` inverts by Gauss–Jordan in place; larger and run-time orders go
/// through an LU factorization, whose blocked triangular solves win beyond it.
inline constexpr int gauss_jordan_max_order = 16;

/// inverse = M⁻¹: Gauss–Jordan (`invert_in_place`) for fixed sizes up to
/// `gauss_jordan_max_order`, otherwise an LU factorization solved against the identity. False
/// when M is singular or the inverse is not finite.
template <typename Scalar, int Nx>
bool invert(const SquareMatrix<Scalar, Nx>& M, SquareMatrix<Scalar, Nx>& inverse) {
  if constexpr (Nx != Dynamic && Nx <= gauss_jordan_max_order) {
    inverse = M;
    return invert_in_place(inverse);
  } else {
    SquareMatrix<Scalar, Nx> lu = M;
    Vector<Index, Nx> pivots(M.rows());
    if (!lu_in_place(lu, pivots)) return false;
    inverse.setIdentity(M.rows(), M.cols());
    lu_solve_in_place(lu, pivots, inverse);
    return all_finite(inverse);
  }
}

}  // namespace ctrl
