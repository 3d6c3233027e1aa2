#pragma once
/// \file
/// Symmetry: the relative symmetry test of input weights, and exact symmetrization of the
/// iterates of the Riccati and Lyapunov solvers.

#include <Eigen/Core>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// True when m is square, finite and max|m − mᵀ| ≤ rel_tol · max|m|.
template <typename Derived>
bool is_symmetric(const Eigen::MatrixBase<Derived>& m,
                  typename Derived::RealScalar rel_tol =
                      default_check_tolerance<typename Derived::RealScalar>()) {
  using Real = typename Derived::RealScalar;
  using std::abs;
  if (m.rows() != m.cols() || !all_finite(m)) return false;
  const Real scale = scale_of(m);
  Real asymmetry = Real(0);
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < j; ++i)
      asymmetry = abs(m(i, j) - m(j, i)) > asymmetry ? abs(m(i, j) - m(j, i)) : asymmetry;
  return asymmetry <= rel_tol * scale;
}

/// M = ½(M + Mᵀ) in place, each pair of entries averaged once, so M is exactly symmetric
/// afterwards. (Assigning the expression (M + Mᵀ)/2 to M would read entries already overwritten.)
template <class M>
void symmetrize(M&& m) {
  using Scalar = typename std::decay_t<M>::Scalar;
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < j; ++i)
      m(i, j) = m(j, i) = (m(i, j) + m(j, i)) / Scalar(2);
}

/// dst = ½(src + srcᵀ), exactly symmetric; src and dst must be distinct square matrices.
template <class Src, class Dst>
void symmetric_part(const Src& src, Dst&& dst) {
  using Scalar = typename std::decay_t<Dst>::Scalar;
  const Index n = src.rows();
  for (Index j = 0; j < n; ++j) {
    dst(j, j) = src(j, j);
    for (Index i = 0; i < j; ++i)
      dst(i, j) = dst(j, i) = (src(i, j) + src(j, i)) / Scalar(2);
  }
}

}  // namespace ctrl
