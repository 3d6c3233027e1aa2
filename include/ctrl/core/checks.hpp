#pragma once
/// \file
/// Input checks shared by every solver: finiteness, symmetry and (semi)definiteness. Every
/// tolerance is relative to the scale of the matrix (its largest absolute entry), so the
/// answer does not change when a problem is rescaled.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace ctrl {

/// Relative tolerance of the symmetry and definiteness checks for scalar type T:
/// 1e-10 for double, about 1e-4 for float.
template <typename T>
constexpr T default_check_tolerance() {
  return std::numeric_limits<T>::epsilon() >= T(1e-10) ? T(1e-4) : T(1e-10);
}

namespace detail {

/// Σ 0·x over the entries of m (0 when all are finite, NaN otherwise); for scalars, 0·x.
template <typename Derived>
double zero_times_sum(const Eigen::DenseBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  return static_cast<double>((m.derived().array() * Scalar(0)).sum());
}
template <typename T, typename = std::enable_if_t<std::is_arithmetic_v<T>>>
double zero_times_sum(T x) {
  return static_cast<double>(x * T(0));
}

}  // namespace detail

/// True when every entry of every argument (Eigen matrices or arithmetic scalars) is finite.
/// Branch-free for hot loops: 0·x is 0 for finite x and NaN for ±∞ and NaN, so the sum of all
/// 0·x is 0 exactly when every entry is finite, and it cannot overflow. Eigen's `allFinite`
/// gives the same answer with a compare and an early-exit branch per entry.
template <typename... Args>
bool all_finite(const Args&... args) {
  return (detail::zero_times_sum(args) + ... + 0.0) == 0.0;
}

/// Largest absolute entry of m, the scale every relative tolerance here refers to; 0 for an
/// empty matrix.
template <typename Derived>
typename Derived::RealScalar scale_of(const Eigen::DenseBase<Derived>& m) {
  using Real = typename Derived::RealScalar;
  return m.size() == 0 ? Real(0) : m.derived().array().abs().maxCoeff();
}

/// True when m is square and max|m − mᵀ| ≤ rel_tol · max|m|.
template <typename Derived>
bool is_symmetric(const Eigen::MatrixBase<Derived>& m,
                  typename Derived::RealScalar rel_tol =
                      default_check_tolerance<typename Derived::RealScalar>()) {
  if (m.rows() != m.cols()) return false;
  if (!m.allFinite()) return false;
  const auto s = scale_of(m);
  if (s == 0) return true;
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= rel_tol * s;
}

/// Eigenvalues of the symmetric part ½(m + mᵀ) of a square, finite matrix, ascending.
template <typename Derived>
auto symmetric_eigenvalues(const Eigen::MatrixBase<Derived>& m) {
  using Plain = typename Derived::PlainObject;
  const Plain sym = (m + m.transpose()) / typename Derived::Scalar(2);
  Eigen::SelfAdjointEigenSolver<Plain> solver(sym, Eigen::EigenvaluesOnly);
  return typename Eigen::SelfAdjointEigenSolver<Plain>::RealVectorType(solver.eigenvalues());
}

namespace detail {

/// Cheap sufficient test for λ_min(m) > rel_tol · λ_max(m) of a symmetric m: a Cholesky factor
/// gives m⁻¹, and λ_min ≥ 1/‖m⁻¹‖_F, λ_max ≤ ‖m‖_F. About n³ flops against the ~9n³ of the
/// eigenvalues; false means "not certified" (the caller falls back to the eigenvalues), never
/// "indefinite".
template <typename Derived>
bool certified_positive_definite(const Eigen::MatrixBase<Derived>& m,
                                 typename Derived::RealScalar rel_tol) {
  using Plain = typename Derived::PlainObject;
  using Real = typename Derived::RealScalar;
  const Plain sym = (m + m.transpose()) / Real(2);
  const Eigen::LLT<Plain> llt(sym);
  if (llt.info() != Eigen::Success) return false;
  const Plain inverse = llt.solve(Plain::Identity(m.rows(), m.cols()));
  const Real inverse_norm = inverse.norm();
  return inverse.allFinite() && inverse_norm > Real(0) &&
         Real(1) / inverse_norm > rel_tol * sym.norm();
}

/// The eigenvalue test of `is_positive_semidefinite` alone, for a symmetric, non-empty m that
/// certified_positive_definite did not certify.
template <typename Derived>
bool semidefinite_by_eigenvalues(const Eigen::MatrixBase<Derived>& m,
                                 typename Derived::RealScalar rel_tol) {
  const auto ev = symmetric_eigenvalues(m);
  const auto s = ev.cwiseAbs().maxCoeff();
  return ev.minCoeff() >= -rel_tol * s;
}

}  // namespace detail

/// True when m is symmetric (see `is_symmetric`) and its smallest eigenvalue is at least
/// −rel_tol times its largest absolute eigenvalue. An empty matrix counts as semidefinite.
template <typename Derived>
bool is_positive_semidefinite(const Eigen::MatrixBase<Derived>& m,
                              typename Derived::RealScalar rel_tol =
                                  default_check_tolerance<typename Derived::RealScalar>()) {
  if (!is_symmetric(m, rel_tol)) return false;
  if (m.size() == 0 || detail::certified_positive_definite(m, rel_tol)) return true;
  return detail::semidefinite_by_eigenvalues(m, rel_tol);
}

/// True when m is symmetric and its smallest eigenvalue exceeds rel_tol times its largest
/// absolute eigenvalue (so a matrix whose condition number passes 1/rel_tol is rejected).
/// An empty matrix is not definite.
template <typename Derived>
bool is_positive_definite(const Eigen::MatrixBase<Derived>& m,
                          typename Derived::RealScalar rel_tol =
                              default_check_tolerance<typename Derived::RealScalar>()) {
  if (m.size() == 0 || !is_symmetric(m, rel_tol)) return false;
  if (detail::certified_positive_definite(m, rel_tol)) return true;
  const auto ev = symmetric_eigenvalues(m);
  const auto s = ev.cwiseAbs().maxCoeff();
  return s > 0 && ev.minCoeff() > rel_tol * s;
}

}  // namespace ctrl
