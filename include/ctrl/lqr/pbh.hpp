#pragma once
/// \file
/// Stabilizability and detectability by the Popov–Belevitch–Hautus (PBH) rank tests:
/// (A, B) is stabilizable when rank [A − λI, B] = n for every eigenvalue λ of A outside the
/// stable region, and (A, C) is detectable when rank [A − λI; C] = n for those λ. For a weight
/// Q = CᵀC ≥ 0, rank [A − λI; Q] = rank [A − λI; C], so Q can stand for C.
///
/// The tests run on run-time sized views of fixed-capacity storage: the eigenvalue and rank
/// kernels are compiled once per scalar type, whatever the sizes, and nothing allocates with
/// fixed sizes. The time domain is a template argument, as everywhere in lqr/.

#include <cmath>
#include <complex>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/time_domain.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/column_rank.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/linalg/workspace.hpp"

namespace ctrl {

namespace detail {

/// True when λ is outside the stable region or within √ε of its boundary (relative to `scale`
/// in continuous time): such modes are tested, so a mode that is numerically marginal has to
/// be controllable (observable) too.
template <TimeDomain domain, typename Scalar>
bool pbh_needs_test(const std::complex<Scalar>& lambda, Scalar scale) {
  const Scalar margin = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  if constexpr (domain == TimeDomain::Continuous)
    return lambda.real() >= -margin * scale;
  else
    return std::abs(lambda) >= Scalar(1) - margin;
}

/// Which PBH matrix to stack: [(A − λI)ᴴ; Bᵀ] for stabilizability (rank [A − λI, B] is the rank
/// of its conjugate transpose), [A − λI; C] for detectability.
enum class PbhTest { Stabilizability, Detectability };

/// The PBH test of (A, bottom) for every eigenvalue of A that needs one. Each stacked matrix is
/// normalized block by block (which leaves the rank unchanged and makes the test independent of
/// how A and B or C are scaled against each other) and has full column rank when the last
/// pivot of its column-pivoted QR exceeds rel_tol times the first. Workspace: n scalars and
/// (n + p)·n complex entries, p the rows of C or the columns of B.
template <TimeDomain domain, typename Scalar>
bool pbh_test(PbhTest test, ConstMatrixMap<Scalar> A, ConstMatrixMap<Scalar> bottom,
              const std::complex<Scalar>* eigenvalues, Scalar rel_tol, Workspace<Scalar> ws,
              Workspace<std::complex<Scalar>> complex_ws) {
  using Complex = std::complex<Scalar>;
  const Index n = A.rows();
  const bool stabilizability = test == PbhTest::Stabilizability;
  const Index p = stabilizability ? bottom.cols() : bottom.rows();
  const Scalar a_scale = scale_of(A);
  const Scalar region_scale = a_scale > Scalar(0) ? a_scale : Scalar(1);
  const Scalar bottom_scale = scale_of(bottom);
  const Scalar bottom_divisor = bottom_scale > Scalar(0) ? bottom_scale : Scalar(1);
  VectorMap<Scalar> norms = ws.vector(n);
  MatrixMap<Complex> stacked = complex_ws.matrix(n + p, n);
  for (Index e = 0; e < n; ++e) {
    const Complex lambda = eigenvalues[e];
    if (!pbh_needs_test<domain>(lambda, region_scale)) continue;
    Scalar top_scale = Scalar(0);
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) {
        Complex t = stabilizability ? Complex(A(j, i)) : Complex(A(i, j));
        if (i == j) t -= stabilizability ? std::conj(lambda) : lambda;
        stacked(i, j) = t;
        top_scale = std::abs(t) > top_scale ? std::abs(t) : top_scale;
      }
    const Scalar top_divisor = top_scale > Scalar(0) ? top_scale : Scalar(1);
    for (Index j = 0; j < n; ++j) {
      for (Index i = 0; i < n; ++i)
        stacked(i, j) /= top_divisor;
      for (Index i = 0; i < p; ++i)
        stacked(n + i, j) = (stabilizability ? bottom(j, i) : bottom(i, j)) / bottom_divisor;
    }
    if (!has_full_column_rank<Complex, Scalar>(stacked, norms, rel_tol)) return false;
  }
  return true;
}

/// The eigenvalues of A, then the PBH test of (A, bottom), on views: false when the eigenvalues
/// cannot be computed or the test fails. Workspace: n² + 3n scalars, (2n + p)·n complex entries.
template <TimeDomain domain, typename Scalar>
bool pbh_view(PbhTest test, ConstMatrixMap<Scalar> A, ConstMatrixMap<Scalar> bottom, Scalar rel_tol,
              Workspace<Scalar> ws, Workspace<std::complex<Scalar>> complex_ws) {
  const Index n = A.rows();
  std::complex<Scalar>* ev = complex_ws.vector(n).data();
  Workspace<Scalar> eigen_ws = ws;
  if (!eigenvalues_view(A, ev, eigen_ws)) return false;
  return pbh_test<domain>(test, A, bottom, ev, rel_tol, ws, complex_ws);
}

/// pbh_view of any A and second block, with fixed-size storage when the sizes are fixed.
template <TimeDomain domain, int Nx, int Np, typename Scalar, class DA, class DB>
bool pbh(PbhTest test, const DA& A, const DB& bottom, Scalar rel_tol) {
  const Index n = A.rows(), p = test == PbhTest::Stabilizability ? bottom.cols() : bottom.rows();
  constexpr int K = Nx == Dynamic || Np == Dynamic ? Dynamic : (Nx > Np ? Nx : Np);
  const Index k = n > p ? n : p;
  WorkspaceBuffer<Scalar, workspace_capacity(K, 1, 3)> buffer(k * k + 3 * k);
  WorkspaceBuffer<std::complex<Scalar>, workspace_capacity(K, 3, 0)> complex_buffer(3 * k * k);
  return pbh_view<domain, Scalar>(test, const_view(A), const_view(bottom), rel_tol,
                                  buffer.workspace(), complex_buffer.workspace());
}

}  // namespace detail

/// True when (A, B) is stabilizable in the time domain `domain` (the one template argument to
/// give, e.g. `is_stabilizable<TimeDomain::Discrete>(A, B)`): rank [A − λI, B] = n for every
/// eigenvalue λ of A with Re λ ≥ 0 (continuous) or |λ| ≥ 1 (discrete), modes within √ε of the
/// boundary included. The rank is judged by a column-pivoted QR with relative tolerance rel_tol.
/// False when A is not square, B does not have A's rows, an entry is not finite, or the
/// eigenvalues cannot be computed. A pure predicate: it has no failure status.
template <TimeDomain domain, class DerivedA, class DerivedB>
bool is_stabilizable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                     typename DerivedA::RealScalar rel_tol =
                         default_check_tolerance<typename DerivedA::RealScalar>()) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime;
  constexpr int Nu = DerivedB::ColsAtCompileTime;
  if (A.rows() != A.cols() || B.rows() != A.rows() || A.rows() == 0) return false;
  if (!all_finite(A, B)) return false;
  const SquareMatrix<Scalar, Nx> a = A;
  const Matrix<Scalar, Nx, Nu> b = B;
  return detail::pbh<domain, Nx, Nu>(detail::PbhTest::Stabilizability, a, b, rel_tol);
}

/// True when (A, C) is detectable in the time domain `domain` (the one template argument to
/// give, e.g. `is_detectable<TimeDomain::Continuous>(A, C)`): rank [A − λI; C] = n for every
/// eigenvalue λ of A with Re λ ≥ 0 (continuous) or |λ| ≥ 1 (discrete), modes within √ε of the
/// boundary included. A weight Q = CᵀC ≥ 0 may be passed as C. False when A is not square, C
/// does not have A's columns, an entry is not finite, or the eigenvalues cannot be computed. A
/// pure predicate: it has no failure status.
template <TimeDomain domain, class DerivedA, class DerivedC>
bool is_detectable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                   typename DerivedA::RealScalar rel_tol =
                       default_check_tolerance<typename DerivedA::RealScalar>()) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime;
  constexpr int Np = DerivedC::RowsAtCompileTime;
  if (A.rows() != A.cols() || C.cols() != A.cols() || A.rows() == 0) return false;
  if (!all_finite(A, C)) return false;
  const SquareMatrix<Scalar, Nx> a = A;
  const Matrix<Scalar, Np, Nx> c = C;
  return detail::pbh<domain, Nx, Np>(detail::PbhTest::Detectability, a, c, rel_tol);
}

}  // namespace ctrl
