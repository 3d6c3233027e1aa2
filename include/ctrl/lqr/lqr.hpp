#pragma once
/// \file
/// Infinite-horizon LQR: the gain K of u = −Kx, the cost-to-go matrix P and the closed-loop
/// eigenvalues, for continuous time (eqs. 3.10–3.14) and discrete time (eqs. 3.21–3.23), with an
/// optional cross weight S (Nx × Nu) of the cost term 2xᵀSu (eq. 3.24).
///
/// Costs follow the library's ½-weighted convention (docs/conventions.md): the designs minimize
/// ½∫ xᵀQx + 2xᵀSu + uᵀRu dt or ½Σ xᵀQx + 2xᵀSu + uᵀRu, whose optimal cost from x0 is the
/// cost-to-go ½x0ᵀPx0. The book's eqs. 3.10 and 3.21 have no ½: the minimizer, K and P are the
/// same, and the book's optimal cost x0ᵀPx0 is twice the one reported here.

#include <Eigen/Core>
#include <complex>

#include "ctrl/core/status.hpp"
#include "ctrl/core/time_domain.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/are.hpp"

namespace ctrl {

/// An infinite-horizon LQR design: u = −Kx, the cost-to-go ½xᵀPx (the optimal cost from x), and
/// the eigenvalues of A − BK.
template <typename Scalar, int Nx, int Nu>
struct LqrSolution {
  Matrix<Scalar, Nu, Nx> K;                      ///< Feedback gain, u = −Kx.
  SquareMatrix<Scalar, Nx> P;                    ///< Stabilizing Riccati solution; V(x) = ½xᵀPx.
  Vector<std::complex<Scalar>, Nx> eigenvalues;  ///< Eigenvalues of A − BK.
};

namespace detail {

/// K from the certified Riccati solution P and the closed-loop eigenvalues, for either domain
/// (a template argument, as in `solve_are`).
/// The stability of A − BK is not decided here: the Riccati solver certified it for the same
/// gain, with a margin the reported eigenvalues, computed with rounding, cannot give.
template <TimeDomain domain, typename Scalar, int Nx, int Nu>
Result<LqrSolution<Scalar, Nx, Nu>> lqr_from_riccati(
    const SquareMatrix<Scalar, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
    const SquareMatrix<Scalar, Nu>& R, const Matrix<Scalar, Nx, Nu>* S,
    const Result<SquareMatrix<Scalar, Nx>>& riccati) {
  using Out = Result<LqrSolution<Scalar, Nx, Nu>>;
  LqrSolution<Scalar, Nx, Nu> s;
  s.K.setZero(B.cols(), A.rows());
  s.P = riccati.value();
  s.eigenvalues.setZero(A.rows());
  if (!riccati.ok()) return Out(riccati.status(), riccati.message(), s);
  // Continuous: K = R⁻¹(BᵀP + Sᵀ) (eq. 3.12); discrete: K = (R + BᵀPB)⁻¹(BᵀPA + Sᵀ) (eq. 3.23).
  Matrix<Scalar, Nu, Nx> rhs = B.transpose() * s.P;
  SquareMatrix<Scalar, Nu> lhs = R;
  if constexpr (domain == TimeDomain::Discrete) {
    lhs.noalias() += rhs * B;
    rhs = rhs * A;
  }
  if (S != nullptr) rhs += S->transpose();
  if (!cholesky_in_place(lhs))
    return Out(Status::NumericalFailure, "the gain equation is not positive definite", s);
  cholesky_solve_in_place(lhs, rhs);
  s.K = rhs;
  SquareMatrix<Scalar, Nx> closed = A;
  closed.noalias() -= B * s.K;
  const auto poles = eigenvalues(closed);
  if (!poles.ok())
    return Out(Status::NumericalFailure, "the closed-loop eigenvalues could not be computed", s);
  s.eigenvalues = poles.value();
  return Out(s);
}

/// `lqr_from_riccati` on plain copies of the data, or zeros of the right sizes when the Riccati
/// solver rejected the input.
template <TimeDomain domain, class DA, class DB, class DR, class DS>
auto lqr_checked(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                 const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DS>* S,
                 const Result<SquareMatrix<typename DA::Scalar, DA::RowsAtCompileTime>>& riccati) {
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime;
  constexpr int Nu = DB::ColsAtCompileTime;
  if (!riccati.ok() && riccati.status() == Status::InvalidInput) {
    // The sizes may be wrong: hand back zeros of A's and B's sizes.
    LqrSolution<Scalar, Nx, Nu> zero;
    zero.K.setZero(B.cols(), A.rows());
    zero.P.setZero(A.rows(), A.rows());
    zero.eigenvalues.setZero(A.rows());
    return Result<LqrSolution<Scalar, Nx, Nu>>(riccati.status(), riccati.message(), zero);
  }
  const SquareMatrix<Scalar, Nx> a = A;
  const Matrix<Scalar, Nx, Nu> b = B;
  SquareMatrix<Scalar, Nu> r = R;
  symmetrize(r);  // the weight the Riccati solver used
  if (S == nullptr) return lqr_from_riccati<domain, Scalar, Nx, Nu>(a, b, r, nullptr, riccati);
  const Matrix<Scalar, Nx, Nu> cross = *S;
  return lqr_from_riccati<domain, Scalar, Nx, Nu>(a, b, r, &cross, riccati);
}

}  // namespace detail

/// Continuous infinite-horizon LQR (eqs. 3.10–3.14): minimizes ½∫ xᵀQx + uᵀRu dt subject to
/// ẋ = Ax + Bu with u = −Kx, K = R⁻¹BᵀP, P from `care`; the optimal cost from x0 is ½x0ᵀPx0
/// (half the book's x0ᵀPx0, whose cost has no ½). Preconditions and failure statuses are those of
/// `care`, whose certificate also proves A − BK Hurwitz. On failure the value holds whatever was
/// computed before the failure (zeros of the right sizes when `care` rejected the input).
template <class DA, class DB, class DQ, class DR>
auto lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
         const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
         const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::lqr_checked<TimeDomain::Continuous, DA, DB, DR, DB>(A, B, R, nullptr,
                                                                     care(A, B, Q, R, options));
}

/// Continuous LQR with the cross weight S (Nx × Nu) of the cost ½∫ xᵀQx + 2xᵀSu + uᵀRu dt:
/// K = R⁻¹(BᵀP + Sᵀ), P from `care(A, B, Q, R, S)`.
template <class DA, class DB, class DQ, class DR, class DS>
auto lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
         const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
         const Eigen::MatrixBase<DS>& S, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::lqr_checked<TimeDomain::Continuous>(A, B, R, &S, care(A, B, Q, R, S, options));
}

/// Discrete infinite-horizon LQR (eqs. 3.21–3.23): minimizes ½Σ xᵀQx + uᵀRu subject to
/// x⁺ = Ax + Bu with u = −Kx, K = (R + BᵀPB)⁻¹BᵀPA, P from `dare`; the optimal cost from x0 is
/// ½x0ᵀPx0 (half the book's x0ᵀPx0). Preconditions and failure statuses are those of `dare`,
/// whose certificate also proves A − BK Schur stable. On failure the value holds whatever was
/// computed before the failure.
template <class DA, class DB, class DQ, class DR>
auto dlqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::lqr_checked<TimeDomain::Discrete, DA, DB, DR, DB>(A, B, R, nullptr,
                                                                   dare(A, B, Q, R, options));
}

/// Discrete LQR with the cross weight S (Nx × Nu) of the stage cost ½(xᵀQx + 2xᵀSu + uᵀRu)
/// (eqs. 3.24–3.26 in the time-invariant limit): K = (R + BᵀPB)⁻¹(BᵀPA + Sᵀ), P from
/// `dare(A, B, Q, R, S)`.
template <class DA, class DB, class DQ, class DR, class DS>
auto dlqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DS>& S, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::lqr_checked<TimeDomain::Discrete>(A, B, R, &S, dare(A, B, Q, R, S, options));
}

}  // namespace ctrl
