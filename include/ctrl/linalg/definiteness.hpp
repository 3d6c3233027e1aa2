#pragma once
/// \file
/// Positive (semi)definiteness of symmetric input weights, relative to their scale. A Cholesky
/// factorization with an inverse-norm bound certifies most definite matrices cheaply; only when
/// it is inconclusive are the eigenvalues computed, on run-time sized views (compiled once per
/// scalar type).

#include <Eigen/Core>
#include <cmath>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/symmetric_eigenvalues.hpp"
#include "ctrl/linalg/workspace.hpp"

namespace ctrl {

namespace detail {

/// Cheap sufficient test for λ_min(m) > rel_tol · λ_max(m) of a symmetric m: a Cholesky factor
/// gives m⁻¹, and λ_min ≥ 1/‖m⁻¹‖_F, λ_max ≤ ‖m‖_F. About n³ flops against the ~9n³ of the
/// eigenvalues; false means "not certified" (the caller falls back to the eigenvalues), never
/// "indefinite". `factor` and `inverse` are workspace of m's size (matrices or views).
template <class M, class W>
bool certified_positive_definite(const M& m, typename M::RealScalar rel_tol, W& factor,
                                 W& inverse) {
  using Real = typename M::RealScalar;
  symmetric_part(m, factor);
  const Real norm = factor.norm();
  if (!cholesky_in_place(factor)) return false;
  inverse.setIdentity();
  cholesky_solve_in_place(factor, inverse);
  const Real inverse_norm = inverse.norm();
  return all_finite(inverse) && inverse_norm > Real(0) && Real(1) / inverse_norm > rel_tol * norm;
}

/// The eigenvalue test of definiteness for a finite, non-empty m: λ_min ≥ −rel_tol · max|λ|
/// (semidefinite), or λ_min > rel_tol · max|λ| with `strict`. Workspace: n² + 2n scalars.
template <typename Real>
bool definite_by_eigenvalues(ConstMatrixMap<Real> m, Real rel_tol, bool strict,
                             Workspace<Real> ws) {
  const Index n = m.rows();
  MatrixMap<Real> a = ws.matrix(n, n);
  symmetric_part(m, a);
  VectorMap<Real> d = ws.vector(n), e = ws.vector(n);
  if (!symmetric_eigenvalues_in_place(a, d, e)) return false;
  const Real largest = d.cwiseAbs().maxCoeff();
  return strict ? largest > Real(0) && d(0) > rel_tol * largest : d(0) >= -rel_tol * largest;
}

/// is_positive_definite (strict) or is_positive_semidefinite of a run-time view, with the
/// symmetry check at symmetry_tol (`is_symmetric`) and the eigenvalue test at rel_tol.
/// Workspace: 2n² + 2n scalars.
template <typename Real>
bool definite_view(ConstMatrixMap<Real> m, Real symmetry_tol, Real rel_tol, bool strict,
                   Workspace<Real> ws) {
  if (!is_symmetric(m, symmetry_tol)) return false;
  if (m.size() == 0) return !strict;
  const Index n = m.rows();
  Workspace<Real> certificate = ws;
  MatrixMap<Real> factor = certificate.matrix(n, n), inverse = certificate.matrix(n, n);
  if (certified_positive_definite(m, rel_tol, factor, inverse)) return true;
  return definite_by_eigenvalues(m, rel_tol, strict, ws);
}

/// definite_view with one tolerance for both tests.
template <typename Real>
bool definite_view(ConstMatrixMap<Real> m, Real rel_tol, bool strict, Workspace<Real> ws) {
  return definite_view(m, rel_tol, rel_tol, strict, ws);
}

/// definite_view of any matrix expression, with fixed-size storage when its size is fixed.
template <typename Derived>
bool definite(const Eigen::MatrixBase<Derived>& m, typename Derived::RealScalar rel_tol,
              bool strict) {
  using Real = typename Derived::RealScalar;
  constexpr int N = Derived::RowsAtCompileTime == Dynamic || Derived::ColsAtCompileTime == Dynamic
                        ? Dynamic
                        : Derived::RowsAtCompileTime;
  if (m.rows() != m.cols()) return false;
  const SquareMatrix<Real, N> copy = m;
  WorkspaceBuffer<Real, workspace_capacity(N, 2, 2)> buffer(2 * m.rows() * m.rows() + 2 * m.rows());
  return definite_view<Real>(const_view(copy), rel_tol, strict, buffer.workspace());
}

}  // namespace detail

/// True when m is symmetric (see `is_symmetric`) and its smallest eigenvalue is at least
/// −rel_tol times its largest absolute eigenvalue. An empty matrix counts as semidefinite.
/// Allocates nothing with fixed sizes.
template <typename Derived>
bool is_positive_semidefinite(const Eigen::MatrixBase<Derived>& m,
                              typename Derived::RealScalar rel_tol =
                                  default_check_tolerance<typename Derived::RealScalar>()) {
  return detail::definite(m, rel_tol, false);
}

/// True when m is symmetric and its smallest eigenvalue exceeds rel_tol times its largest
/// absolute eigenvalue (so a matrix whose condition number passes 1/rel_tol is rejected).
/// An empty matrix is not definite. Allocates nothing with fixed sizes.
template <typename Derived>
bool is_positive_definite(const Eigen::MatrixBase<Derived>& m,
                          typename Derived::RealScalar rel_tol =
                              default_check_tolerance<typename Derived::RealScalar>()) {
  return detail::definite(m, rel_tol, true);
}

}  // namespace ctrl
