#pragma once
/// \file
/// The algebraic Riccati solver behind `care` and `dare`: input and precondition checks, the
/// reduction of the cross term, the doubling iteration, the CARE's defect correction, and the
/// final certificate of every reported solution (finite, exactly symmetric, stabilizing, small
/// residual). The time domain is a template argument, so a program solving only DAREs does not
/// compile the CARE's Cayley transform, defect correction and wide-precision residual.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/time_domain.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/definiteness.hpp"
#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/linalg/inverse.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/stability.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/workspace.hpp"
#include "ctrl/lqr/are_options.hpp"
#include "ctrl/lqr/care_refinement.hpp"
#include "ctrl/lqr/care_transform.hpp"
#include "ctrl/lqr/dare_refinement.hpp"
#include "ctrl/lqr/doubling.hpp"
#include "ctrl/lqr/pbh.hpp"
#include "ctrl/lqr/riccati_reduction.hpp"

namespace ctrl::detail {

/// The checks of the data of `care` and `dare` that need no fixed sizes, on run-time views (so
/// compiled once per scalar type): finiteness (of the data and of ½(Q + Qᵀ), ½(R + Rᵀ)) always;
/// with `check_preconditions` the symmetry of Q and R and the definiteness of R. S may be null.
/// Workspace: 2m² + 2m scalars.
template <typename Scalar>
Outcome check_are_inputs(ConstMatrixMap<Scalar> A, ConstMatrixMap<Scalar> B,
                         ConstMatrixMap<Scalar> Q, ConstMatrixMap<Scalar> R,
                         const ConstMatrixMap<Scalar>* S, const AreOptions<Scalar>& options,
                         Workspace<Scalar> ws) {
  if (!all_finite(A, B, Q, R) || (S != nullptr && !all_finite(*S)))
    return {Status::InvalidInput, "A, B, Q, R or S has a non-finite entry"};
  // The solvers use ½(M + Mᵀ): a pair of entries beyond half the largest finite value overflows.
  const auto symmetric_part_finite = [](ConstMatrixMap<Scalar> M) {
    for (Index j = 0; j < M.cols(); ++j)
      for (Index i = 0; i < j; ++i)
        if (!(std::abs(M(i, j) + M(j, i)) <= std::numeric_limits<Scalar>::max())) return false;
    return true;
  };
  if (!symmetric_part_finite(Q) || !symmetric_part_finite(R))
    return {Status::InvalidInput, "the symmetric part of Q or R overflows"};
  if (options.max_iterations < 0 || !(options.tolerance >= Scalar(0)) ||
      !(options.check_tolerance >= Scalar(0)) || !(options.residual_tolerance >= Scalar(0)))
    return {Status::InvalidInput, "options: max_iterations and the tolerances must be >= 0"};
  if (!(options.stability_margin >= Scalar(0) && options.stability_margin < Scalar(1)))
    return {Status::InvalidInput, "options.stability_margin must lie in [0, 1)"};
  if (!options.check_preconditions) return {};
  const Scalar tol = options.check_tolerance;
  if (!is_symmetric(Q, tol)) return {Status::InvalidInput, "Q is not symmetric"};
  if (!is_symmetric(R, tol)) return {Status::InvalidInput, "R is not symmetric"};
  if (!definite_view(R, tol, true, ws)) return {Status::NotConvex, "R is not positive definite"};
  return {};
}

/// The PBH tests of the reduced equation: (Ā, B) stabilizable and, with Qbar non-null, (Ā, Q̄)
/// detectable. `cross` only words the message. Workspace as pbh_view with p = max(n, m).
template <TimeDomain domain, typename Scalar>
Outcome are_pbh(ConstMatrixMap<Scalar> Abar, ConstMatrixMap<Scalar> B,
                const ConstMatrixMap<Scalar>* Qbar, bool cross, Scalar tol, Workspace<Scalar> ws,
                Workspace<std::complex<Scalar>> complex_ws) {
  if (!pbh_view<domain>(PbhTest::Stabilizability, Abar, B, tol, ws, complex_ws))
    return {Status::NotStabilizable, "(A, B) is not stabilizable"};
  if (Qbar != nullptr &&
      !pbh_view<domain>(PbhTest::Detectability, Abar, *Qbar, tol, ws, complex_ws))
    return {Status::NotDetectable, cross ? "(A - B R^-1 S^T, Q - S R^-1 S^T) is not detectable"
                                         : "(A, Q) is not detectable"};
  return {};
}

/// The precondition checks once Q̄ (exactly symmetric) was not certified definite: Q̄ must be
/// semidefinite by its eigenvalues, and both PBH tests run before the solve.
template <TimeDomain domain, typename Scalar>
Outcome check_semidefinite_are(ConstMatrixMap<Scalar> Abar, ConstMatrixMap<Scalar> B,
                               ConstMatrixMap<Scalar> Qbar, bool cross, Scalar tol,
                               Workspace<Scalar> ws, Workspace<std::complex<Scalar>> complex_ws) {
  if (!all_finite(Qbar) || !definite_by_eigenvalues(Qbar, tol, false, ws))
    return {Status::NotConvex, cross ? "Q - S R^-1 S^T is not positive semidefinite"
                                     : "Q is not positive semidefinite"};
  return are_pbh<domain>(Abar, B, &Qbar, cross, tol, ws, complex_ws);
}

/// One solve of the CARE (domain Continuous) or the DARE (Discrete) for data of checked sizes;
/// S may be null (no cross term). Failures before a solution exists hand back P = 0.
template <TimeDomain domain, typename Scalar, int Nx, int Nu>
class AreSolver {
 public:
  using Square = SquareMatrix<Scalar, Nx>;
  using InputMatrix = Matrix<Scalar, Nx, Nu>;
  using Out = Result<Square>;
  static constexpr bool continuous = domain == TimeDomain::Continuous;

  /// Q and R are the solver's copies: after the input checks they are replaced by their
  /// symmetric parts, the weights the equation is solved for.
  AreSolver(const Square& A, const InputMatrix& B, Square& Q, SquareMatrix<Scalar, Nu>& R,
            const InputMatrix* S, const AreOptions<Scalar>& options)
      : A_(A),
        B_(B),
        Q_(Q),
        R_(R),
        S_(S),
        options_(options),
        n_(A.rows()),
        k_(std::max(A.rows(), B.cols())),
        max_steps_(static_cast<int>(
            std::clamp<Index>(options.max_iterations, 0, std::numeric_limits<int>::max()))),
        real_buffer_(2 * k_ * k_ + 4 * k_),
        complex_buffer_(3 * k_ * k_) {}

  Out solve() {
    if (const Outcome inputs = check_inputs(); !inputs.ok())
      return fail(inputs.status(), inputs.message());
    // Within the symmetry tolerance Q and R may still differ from their transposes: with
    // cond(R) = 1.4e7, an asymmetry of 4.8e-11 of max|R| gave a solution of the lower triangle's
    // reading (the Cholesky factor's) that leaves 6.1e-5 of the terms in the equation of
    // ½(R + Rᵀ). Every formula (the factor of R, the residuals, the gain) sees the symmetric
    // parts.
    symmetrize(Q_);
    symmetrize(R_);
    if (!reduce_riccati(A_, B_, Q_, R_, S_, d_))
      return fail(Status::NotConvex, "R is not positive definite");
    if (options_.check_preconditions) {
      if (const Outcome pre = check_reduced(); !pre.ok()) return fail(pre.status(), pre.message());
    }
    if (!start())
      return diagnose(
          fail(Status::NumericalFailure, "the Cayley transform of the CARE broke down"));
    bool predicted = false;
    if (const int steps = sda_iterate(s_, max_steps_, options_.tolerance, &predicted); steps < 0)
      return diagnose(stopped(steps));
    bool marginal = false;
    Out out = finish(s_.H, marginal);
    if (!out.ok() && predicted) {
      // The predicted stop may have come before slow modes took over; continue the iteration
      // from where it stopped under the plain rule.
      if (const int steps = sda_iterate(s_, max_steps_, options_.tolerance); steps < 0)
        return diagnose(stopped(steps));
      out = finish(s_.H, marginal);
    }
    // A closed loop certified only near the boundary may owe its margin to rounding: a mode of
    // A at +7e-82 that B reaches only to 2e-74 of its norm, certified at −9.4e-14 in A − BK,
    // where the rounding of BK moved it. Then the PBH test decides, as after a failure.
    return out.ok() && !marginal ? out : diagnose(out);
  }

 private:
  Out fail(Status status, const char* message) const {
    return Out(status, message, Square::Zero(n_, n_));
  }

  // The shared input checks on views of the data.
  Outcome check_inputs() {
    if (S_ == nullptr)
      return check_are_inputs<Scalar>(const_view(A_), const_view(B_), const_view(Q_),
                                      const_view(R_), nullptr, options_, workspace());
    const ConstMatrixMap<Scalar> cross = const_view(*S_);
    return check_are_inputs<Scalar>(const_view(A_), const_view(B_), const_view(Q_), const_view(R_),
                                    &cross, options_, workspace());
  }

  // Stabilizability is proven by success (a certified stable A − BK) and needs the eigenvalues
  // of A only to name the failure; a certified Q̄ > 0 makes (Ā, Q̄) detectable at once. So with
  // Q̄ > 0, the common case, the checks cost two small Cholesky factorizations, and the PBH tests
  // run only when the solve fails.
  Outcome check_reduced() {
    Square factor(n_, n_), inverse(n_, n_);
    q_definite_ = certified_positive_definite(d_.Q, options_.check_tolerance, factor, inverse);
    if (q_definite_) return {};
    return check_semidefinite_are<domain, Scalar>(
        const_view(d_.A), const_view(B_), const_view(d_.Q), S_ != nullptr, options_.check_tolerance,
        workspace(), complex_workspace());
  }

  // A failed (or marginally certified) solve of checked data with Q̄ > 0: the PBH test says
  // whether (A, B) was the cause; otherwise the result stands.
  Out diagnose(Out result) {
    if (!q_definite_) return result;
    const Outcome stabilizable =
        are_pbh<domain, Scalar>(const_view(d_.A), const_view(B_), nullptr, S_ != nullptr,
                                options_.check_tolerance, workspace(), complex_workspace());
    return stabilizable.ok() ? result : fail(stabilizable.status(), stabilizable.message());
  }

  Workspace<Scalar> workspace() { return real_buffer_.workspace(); }
  Workspace<std::complex<Scalar>> complex_workspace() { return complex_buffer_.workspace(); }

  Out stopped(int steps) const {
    return steps == -2
               ? fail(Status::NumericalFailure, "the doubling iteration broke down")
               : Out(Status::MaxIterations, "the doubling iteration reached max_iterations", s_.H);
  }

  // The doubling start: (Ā, G, Q̄) for the DARE; for the CARE its Cayley transform, with the
  // estimated shift, or, when that one falls on an eigenvalue of Ā, the conservative γ > ρ(Ā).
  bool start() {
    if constexpr (!continuous) {
      s_.A = d_.A;
      s_.G = d_.G;
      s_.H = d_.Q;
      return true;
    } else {
      gamma_ = hamiltonian_shift(d_.A, d_.G, d_.Q);
      if (care_start(d_.A, d_.G, d_.Q, gamma_, s_)) return true;
      gamma_ = care_shift(d_.A, d_.G, d_.Q);
      return care_start(d_.A, d_.G, d_.Q, gamma_, s_);
    }
  }

  // Final checks of P: closed loop certified stable and residual small; P is refined first.
  // `marginal`: the closed loop of the user's gain is certified with the margin of the options
  // but not with √ε.
  Out finish(Square P, bool& marginal) const {
    marginal = false;
    Square closed(n_, n_), residual(n_, n_);
    Scalar terms = Scalar(0), rounding = Scalar(0);
    bool stable = false;
    if constexpr (!continuous) {
      if (dare_residual(d_, B_, R_, P, closed, residual, terms)) {
        // An unrefined P keeps the residual just evaluated; a refined one is evaluated again.
        const bool refined =
            refine_dare(d_, B_, R_, P, closed, residual, terms, max_steps_, options_.tolerance);
        stable = certified_schur_stable(closed, options_.stability_margin) &&
                 (!refined || dare_residual(d_, B_, R_, P, closed, residual, terms));
        // With an ill-conditioned R the residual in the reduced data carries cond(R)·ε; the
        // contract is judged on the original data's, in the wider type.
        if (stable && d_.wide && !dare_residual_accurate(d_, B_, R_, P, residual, terms))
          return Out(Status::NumericalFailure, "R + B'PB is not positive definite at P", P);
      }
    } else {
      terms = care_residual(d_, P, residual, closed);
      terms = refine_care(d_, P, residual, closed, terms, max_steps_, options_.tolerance);
      rounding = care_residual_rounding(d_, P, terms);
      // Near the tolerance the bound, which leaves out the rounding of Z = L⁻¹(BᵀP) itself (BᵀP
      // cancelling from 1e13 to 100 read 6.06e-6 of the terms where the residual is 6.49e-6),
      // is not enough: the residual is evaluated once more in the wider type, which decides.
      if (norm1(residual) + rounding > Scalar(0.01) * options_.residual_tolerance * terms &&
          d_.wide_ready && !d_.wide) {
        terms = care_residual(d_, P, residual, closed, true);
        rounding = Scalar(0);
      }
      stable = hurwitz_by_cayley(closed, options_.stability_margin);
    }
    if (stable) stable = stable_with_user_gain(P, marginal);
    if (!stable)
      return Out(Status::NumericalFailure, "the solution does not stabilize the closed loop", P);
    // Terms that overflow (P₂₂ = 3.2e304 next to A₂₂ = −4) bound nothing: ∞ ≤ ε^⅓ · ∞.
    if (!(terms < std::numeric_limits<Scalar>::infinity()))
      return Out(Status::NumericalFailure, "the residual of the solution overflows", P);
    // The residual as evaluated, plus what its evaluation may have rounded away (the CARE's; the
    // DARE's residual is judged as evaluated).
    if (!(norm1(residual) + rounding <= options_.residual_tolerance * terms))
      return Out(Status::NumericalFailure, "the residual of the solution is too large", P);
    return Out(P);
  }

  // The closed loop above comes from the reduced data of the iteration: with a cross term it is
  // Ā − BK̄ with Ā = A − BR⁻¹Sᵀ, which cancels when BR⁻¹Sᵀ is large next to A (an eigenvalue of
  // 1 − 1e-98 rounded to 1 − 1e-13, inside the margin), and the CARE's reduced closed loop of a
  // pair nearly uncontrollable at 0 certified a pole that is +3.7e-4 in A − BK. The gain the
  // user applies, K = (R + BᵀPB)⁻¹(BᵀPA + Sᵀ) (eq. 3.26) or K = R⁻¹(BᵀP + Sᵀ), gives A − BK
  // itself; it must be certified too.
  // `marginal` as in `finish`.
  bool stable_with_user_gain(const Square& P, bool& marginal) const {
    Matrix<Scalar, Nx, Nu> PB(n_, B_.cols());
    multiply(PB, P, B_);
    SquareMatrix<Scalar, Nu> lhs = R_;
    Matrix<Scalar, Nu, Nx> K(B_.cols(), n_);
    if constexpr (continuous) {
      K = PB.transpose();
    } else {
      multiply<true>(lhs, B_.transpose(), PB);
      multiply(K, PB.transpose(), A_);
    }
    if (S_ != nullptr) K += S_->transpose();
    if (!cholesky_in_place(lhs)) return false;
    cholesky_solve_in_place(lhs, K);
    Square BK(n_, n_);
    multiply(BK, B_, K);
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const auto stable = [&](Scalar scale, Scalar margin) {
      const Square closed = A_ - scale * BK;
      if constexpr (continuous)
        return hurwitz_by_cayley(closed, margin);
      else
        return certified_schur_stable(closed, margin);
    };
    const Scalar margin = options_.stability_margin;
    marginal = !stable(Scalar(1), std::max(margin, std::sqrt(eps)));
    if (marginal && !stable(Scalar(1), margin)) return false;
    // Where an entry of A − BK cancels below √ε of its terms, the verdict may rest on the last
    // digit of K: A₁₂ = 3.3125 against (BK)₁₂ with K₂ = 3.3125/3.125 needs K to 68 digits next
    // to A₂₁ = 5.4e67, and a K rounded one way certified a loop that any other rounding (and
    // the plant, which does not round) leaves unstable. Then A − (1 ± 4ε)BK must pass too.
    bool cancels = false;
    for (Index j = 0; j < n_ && !cancels; ++j)
      for (Index i = 0; i < n_ && !cancels; ++i)
        cancels = std::abs(A_(i, j) - BK(i, j)) <
                  std::sqrt(eps) * (std::abs(A_(i, j)) + std::abs(BK(i, j)));
    return !cancels || (stable(Scalar(1) + Scalar(4) * eps, margin) &&
                        stable(Scalar(1) - Scalar(4) * eps, margin));
  }

  // Re λ < 0 for every eigenvalue of A_c exactly when the Cayley transform
  // (γI − A_c)⁻¹(γI + A_c) = 2γ(γI − A_c)⁻¹ − I has its spectrum in the unit disc.
  bool hurwitz_by_cayley(const Square& closed, Scalar margin) const {
    const Scalar shift = std::max(gamma_, norm1(closed));
    Square minus = -closed, cayley(n_, n_);
    minus.diagonal().array() += shift;
    if (!invert(minus, cayley)) return false;
    cayley *= Scalar(2) * shift;
    cayley.diagonal().array() -= Scalar(1);
    return certified_schur_stable(cayley, margin);
  }

  const Square& A_;
  const InputMatrix& B_;
  Square& Q_;
  SquareMatrix<Scalar, Nu>& R_;
  const InputMatrix* S_;
  const AreOptions<Scalar>& options_;
  const Index n_;
  const Index k_;        // max(n, m), the order the workspaces are sized for
  const int max_steps_;  // options.max_iterations in the iteration kernels' type
  static constexpr int WorkOrder = Nx == Dynamic || Nu == Dynamic ? Dynamic : (Nx > Nu ? Nx : Nu);
  WorkspaceBuffer<Scalar, workspace_capacity(WorkOrder, 2, 4)> real_buffer_;
  WorkspaceBuffer<std::complex<Scalar>, workspace_capacity(WorkOrder, 3, 0)> complex_buffer_;
  ReducedRiccati<Scalar, Nx, Nu> d_;
  SdaState<Scalar, Nx> s_;
  Scalar gamma_ = Scalar(0);
  bool q_definite_ = false;
};

/// The first size mismatch among A (nx × nx), B (nx × nu), Q (nx × nx), R (nu × nu) and S
/// (nx × nu), naming the wrong argument, or null when the sizes fit (nx, nu ≥ 1).
template <class DA, class DB, class DQ, class DR, class DS>
const char* are_size_error(const DA& A, const DB& B, const DQ& Q, const DR& R, const DS* S) {
  const Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) return "A must be square (nx rows and nx columns, nx >= 1)";
  if (B.rows() != n || m == 0) return "B must have nx rows and nu >= 1 columns";
  if (Q.rows() != n || Q.cols() != n) return "Q must have nx rows and nx columns";
  if (R.rows() != m || R.cols() != m) return "R must have nu rows and nu columns";
  if (S != nullptr && (S->rows() != n || S->cols() != m))
    return "S must have nx rows and nu columns";
  return nullptr;
}

/// Checks the sizes, copies the inputs into plain matrices and solves.
template <TimeDomain domain, class DA, class DB, class DQ, class DR, class DS>
auto solve_are(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
               const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
               const Eigen::MatrixBase<DS>* S, const AreOptions<typename DA::Scalar>& options) {
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime;
  constexpr int Nu = DB::ColsAtCompileTime;
  using Solver = AreSolver<domain, Scalar, Nx, Nu>;
  if (const char* error = are_size_error(A, B, Q, R, S))
    return typename Solver::Out(Status::InvalidInput, error,
                                SquareMatrix<Scalar, Nx>::Zero(A.rows(), A.rows()));
  const SquareMatrix<Scalar, Nx> a = A;
  const Matrix<Scalar, Nx, Nu> b = B;
  SquareMatrix<Scalar, Nx> q = Q;
  SquareMatrix<Scalar, Nu> r = R;
  if (S == nullptr) return Solver(a, b, q, r, nullptr, options).solve();
  const Matrix<Scalar, Nx, Nu> cross = *S;
  return Solver(a, b, q, r, &cross, options).solve();
}

}  // namespace ctrl::detail
