#pragma once
/// \file
/// Stabilizability and detectability by the Popov–Belevitch–Hautus (PBH) rank tests:
/// (A, B) is stabilizable when rank [A − λI, B] = n for every eigenvalue λ of A outside the
/// stable region, and (A, C) is detectable when rank [A − λI; C] = n for those λ. For a weight
/// Q = CᵀC ≥ 0, rank [A − λI; Q] = rank [A − λI; C], so Q can stand for C.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <complex>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// Which stable region a PBH test refers to: the open left half-plane (continuous time, Re λ < 0)
/// or the open unit disc (discrete time, |λ| < 1).
enum class TimeDomain { Continuous, Discrete };

namespace detail {

/// True when λ is outside the stable region or within √ε of its boundary (relative to `scale`
/// in continuous time): such modes are tested, so a mode that is numerically marginal has to
/// be controllable (observable) too.
template <typename Scalar>
bool pbh_needs_test(const std::complex<Scalar>& lambda, TimeDomain domain, Scalar scale) {
  const Scalar margin = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  if (domain == TimeDomain::Continuous) return lambda.real() >= -margin * scale;
  return std::abs(lambda) >= Scalar(1) - margin;
}

/// Most rows a PBH matrix can have: n + max(n, m) (stabilizability stacks m rows of Bᴴ under
/// (A − λI)ᴴ, detectability n rows of Q under A − λI). One matrix type, fixed-capacity when Nx
/// and Nu are fixed, serves both tests, so only one QR is instantiated per state size.
constexpr int pbh_max_rows(int nx, int nu) {
  return nx == Dynamic || nu == Dynamic ? Dynamic : nx + (nx > nu ? nx : nu);
}

template <typename Scalar, int Nx, int Nu>
using PbhMatrix =
    Eigen::Matrix<std::complex<Scalar>, Dynamic, Nx, Eigen::ColMajor, pbh_max_rows(Nx, Nu), Nx>;

/// True when the tall complex matrix [top / top_scale; bottom / bottom_scale] has full column
/// rank: the last pivot of its column-pivoted Householder QR exceeds rel_tol times the first.
/// Each block is normalized by its own scale, which leaves the rank unchanged and makes the test
/// independent of how A and B (or C) are scaled against each other.
template <typename Scalar, int Nx, int Nu, typename DerivedBottom>
bool pbh_full_column_rank(const Matrix<std::complex<Scalar>, Nx, Nx>& top,
                          const Eigen::MatrixBase<DerivedBottom>& bottom, Scalar rel_tol) {
  using Complex = std::complex<Scalar>;
  const Index n = top.cols();
  const Scalar top_scale = top.cwiseAbs().maxCoeff();
  const Scalar bottom_scale = bottom.size() == 0 ? Scalar(0) : bottom.cwiseAbs().maxCoeff();
  PbhMatrix<Scalar, Nx, Nu> stacked(n + bottom.rows(), n);
  stacked.topRows(n) = top / (top_scale > Scalar(0) ? top_scale : Scalar(1));
  stacked.bottomRows(bottom.rows()) =
      bottom.template cast<Complex>() / (bottom_scale > Scalar(0) ? bottom_scale : Scalar(1));
  const Eigen::ColPivHouseholderQR<PbhMatrix<Scalar, Nx, Nu>> qr(stacked);
  const Scalar first = std::abs(qr.matrixQR()(0, 0));
  const Scalar last = std::abs(qr.matrixQR()(n - 1, n - 1));
  return first > Scalar(0) && last > rel_tol * first;
}

/// PBH stabilizability test of (A, B) given the eigenvalues of A.
template <typename Scalar, int Nx, int Nu>
bool pbh_stabilizable(const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                      const Vector<std::complex<Scalar>, Nx>& eigenvalues, TimeDomain domain,
                      Scalar rel_tol) {
  using Complex = std::complex<Scalar>;
  const Scalar scale = scale_of(A) > Scalar(0) ? scale_of(A) : Scalar(1);
  for (Index i = 0; i < eigenvalues.size(); ++i) {
    const Complex lambda = eigenvalues(i);
    if (!pbh_needs_test(lambda, domain, scale)) continue;
    // rank [A − λI, B] = rank of its conjugate transpose [(A − λI)ᴴ; Bᴴ].
    Matrix<Complex, Nx, Nx> top = A.template cast<Complex>().adjoint();
    top.diagonal().array() -= std::conj(lambda);
    if (!pbh_full_column_rank<Scalar, Nx, Nu>(top, B.transpose(), rel_tol)) return false;
  }
  return true;
}

/// PBH detectability test of (A, C) given the eigenvalues of A; C has at most
/// max(Nx, Nu) rows (Nu only sizes the shared matrix type).
template <typename Scalar, int Nx, int Nu, int Np>
bool pbh_detectable(const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Np, Nx>& C,
                    const Vector<std::complex<Scalar>, Nx>& eigenvalues, TimeDomain domain,
                    Scalar rel_tol) {
  using Complex = std::complex<Scalar>;
  const Scalar scale = scale_of(A) > Scalar(0) ? scale_of(A) : Scalar(1);
  for (Index i = 0; i < eigenvalues.size(); ++i) {
    const Complex lambda = eigenvalues(i);
    if (!pbh_needs_test(lambda, domain, scale)) continue;
    Matrix<Complex, Nx, Nx> top = A.template cast<Complex>();
    top.diagonal().array() -= lambda;
    if (!pbh_full_column_rank<Scalar, Nx, Nu>(top, C, rel_tol)) return false;
  }
  return true;
}

}  // namespace detail

/// True when (A, B) is stabilizable: rank [A − λI, B] = n for every eigenvalue λ of A with
/// Re λ ≥ 0 (continuous) or |λ| ≥ 1 (discrete), modes within √ε of the boundary included. The
/// rank is judged by a column-pivoted QR with relative tolerance rel_tol. False when A is not
/// square, B does not have A's rows, an entry is not finite, or the eigenvalues cannot be
/// computed.
template <class DerivedA, class DerivedB>
bool is_stabilizable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                     TimeDomain domain,
                     typename DerivedA::RealScalar rel_tol =
                         default_check_tolerance<typename DerivedA::RealScalar>()) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime;
  constexpr int Nu = DerivedB::ColsAtCompileTime;
  if (A.rows() != A.cols() || B.rows() != A.rows() || A.rows() == 0) return false;
  if (!A.allFinite() || !B.allFinite()) return false;
  const Matrix<Scalar, Nx, Nx> a = A;
  const Matrix<Scalar, Nx, Nu> b = B;
  const Eigen::EigenSolver<Matrix<Scalar, Nx, Nx>> eig(a, false);
  if (eig.info() != Eigen::Success) return false;
  const Vector<std::complex<Scalar>, Nx> ev = eig.eigenvalues();
  return detail::pbh_stabilizable(a, b, ev, domain, rel_tol);
}

/// True when (A, C) is detectable: rank [A − λI; C] = n for every eigenvalue λ of A with
/// Re λ ≥ 0 (continuous) or |λ| ≥ 1 (discrete), modes within √ε of the boundary included. A
/// weight Q = CᵀC ≥ 0 may be passed as C. False when A is not square, C does not have A's
/// columns, an entry is not finite, or the eigenvalues cannot be computed.
template <class DerivedA, class DerivedC>
bool is_detectable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                   TimeDomain domain,
                   typename DerivedA::RealScalar rel_tol =
                       default_check_tolerance<typename DerivedA::RealScalar>()) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime;
  constexpr int Np = DerivedC::RowsAtCompileTime;
  if (A.rows() != A.cols() || C.cols() != A.cols() || A.rows() == 0) return false;
  if (!A.allFinite() || !C.allFinite()) return false;
  const Matrix<Scalar, Nx, Nx> a = A;
  const Matrix<Scalar, Np, Nx> c = C;
  const Eigen::EigenSolver<Matrix<Scalar, Nx, Nx>> eig(a, false);
  if (eig.info() != Eigen::Success) return false;
  const Vector<std::complex<Scalar>, Nx> ev = eig.eigenvalues();
  return detail::pbh_detectable<Scalar, Nx, Np, Np>(a, c, ev, domain, rel_tol);
}

}  // namespace ctrl
