#pragma once
/// \file
/// Algebraic Riccati equations of infinite-horizon LQR.
///
/// Continuous (eq. 3.13, with the cross weight N of the cost 2xᵀNu):
///   AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0,
/// discrete (eq. 3.22, with the cross weight as in eq. 3.26):
///   P = AᵀPA − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q.
/// Both return the stabilizing solution P = Pᵀ ≥ 0.
///
/// Method. The cross term is removed first: with Ā = A − B R⁻¹ Nᵀ and Q̄ = Q − N R⁻¹ Nᵀ the
/// equations become the N = 0 ones in (Ā, B, Q̄, R). Both are then solved by the
/// structure-preserving doubling algorithm (SDA) on G = B R⁻¹ Bᵀ:
///   W_k = I + G_k H_k,
///   A_{k+1} = A_k W_k⁻¹ A_k,  G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹
///   A_k,
/// whose H_k converges quadratically to P (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang,
/// "Structure-preserving algorithms for periodic discrete-time algebraic Riccati equations",
/// Int. J. Control 77, 2004; W.-W. Lin, S.-F. Xu, "Convergence analysis of structure-preserving
/// doubling algorithms for Riccati-type matrix equations", SIAM J. Matrix Anal. Appl. 28, 2006).
/// The DARE starts from (A_0, G_0, H_0) = (Ā, G, Q̄). The CARE starts from its Cayley transform
/// with a shift γ (estimated from the Hamiltonian, or γ > ρ(Ā) when that fails; see
/// hamiltonian_shift) (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling
/// algorithm for continuous-time algebraic Riccati equations", Linear Algebra Appl. 396, 2005):
/// with A_γ = Ā − γI and W_γ = A_γᵀ + Q̄ A_γ⁻¹ G,
///   A_0 = I + 2γ W_γ⁻ᵀ,  G_0 = 2γ A_γ⁻¹ G W_γ⁻¹,  H_0 = 2γ W_γ⁻¹ Q̄ A_γ⁻¹.
/// Each step costs one n×n inversion (or LU factorization) and a few n×n products; with fixed
/// sizes nothing is allocated on the heap. The CARE solution is then refined by up to two
/// defect-correction steps, kept only when they lower the residual: the correction Δ solves a
/// CARE of the same form in the closed loop, by the same iteration, or, once the residual is
/// small, the Lyapunov equation of a Newton–Kleinman step (D. L. Kleinman, "On an iterative
/// technique for Riccati equation computations", IEEE Trans. Automat. Control 13, 1968) by
/// Smith's doubling (R. A. Smith, "Matrix equation XA + BX = C", SIAM J. Appl. Math. 16, 1968).
/// When R is ill-conditioned (cond(R) > 10⁴ by its Cholesky factor) that residual is evaluated
/// from Ā, Q̄ and G formed in the wider type (long double for double): in working precision its
/// error, about cond(R)·ε, would stall the correction (CAREX 2.2, cond(R) ≈ 4·10⁸: residual
/// 1.3e-4 before, 3.0e-8 now).
///
/// Final checks, always run: P is symmetric by construction (every iterate is symmetrized); the
/// closed loop is stable, certified by ρ(M) ≤ ‖M^(2^j)‖^(1/2^j) < 1 for M = A − BK (discrete)
/// or its Cayley transform (continuous); and the residual is small relative to its terms.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/lqr/pbh.hpp"

namespace ctrl {

/// Options of `care` and `dare`.
template <typename Scalar>
struct AreOptions {
  /// Run the precondition checks (symmetry of Q and R, R > 0, Q − N R⁻¹ Nᵀ ≥ 0, the PBH
  /// stabilizability and detectability tests). Turn off only for data known to satisfy them,
  /// e.g. in a hot loop. Sizes and finiteness are always checked, and the result always
  /// passes the final checks (finite, symmetric, stabilizing, small residual). When
  /// Q − N R⁻¹ Nᵀ is certified positive definite, detectability holds and the stabilizability
  /// test runs only if the solve fails (a certified stabilizing P proves it), so checked solves
  /// of such data cost little more than unchecked ones.
  bool check_preconditions = true;
  /// Bound on the number of doubling steps; each squares the convergence factor, so 64 covers
  /// any closed loop that is stable in floating point.
  int max_iterations = 64;
  /// The iteration stops when the relative change r_k = ‖H_{k+1} − H_k‖₁ / ‖H_{k+1}‖₁ is at
  /// most this, or when the next change, predicted from quadratic convergence, would be (see
  /// doubling_converged).
  Scalar tolerance = Scalar(4) * std::numeric_limits<Scalar>::epsilon();
  /// Relative tolerance of the symmetry, definiteness and PBH rank checks.
  Scalar check_tolerance = default_check_tolerance<Scalar>();
  /// The final check accepts P when ‖residual‖₁ ≤ residual_tolerance times the sum of the
  /// 1-norms of the residual's terms (default ε^(1/3), about 6e-6 for double: loose enough for
  /// the ill-conditioned CAREX examples, tight enough to catch a breakdown).
  Scalar residual_tolerance = std::cbrt(std::numeric_limits<Scalar>::epsilon());
};

namespace detail {

/// Square matrices and the operations of the doubling step, kept in one place so that care and
/// dare share the loop.
template <typename Scalar, int Nx>
struct SdaState {
  SquareMatrix<Scalar, Nx> A, G, H;
};

/// 1-norm (largest absolute column sum) of a matrix.
template <typename Derived>
typename Derived::RealScalar norm1(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

/// M = ½(M + Mᵀ) in place, each pair of entries averaged once. (Assigning the Eigen expression
/// (M + Mᵀ)/2 to M would read entries it has already overwritten.)
template <class Derived>
void symmetrize(Eigen::MatrixBase<Derived>& M) {
  using Scalar = typename Derived::Scalar;
  for (Index j = 0; j < M.cols(); ++j)
    for (Index i = 0; i < j; ++i)
      M(i, j) = M(j, i) = (M(i, j) + M(j, i)) / Scalar(2);
}

/// dst = a·b, or dst += a·b with Accumulate, without aliasing. Fixed sizes up to 16 use Eigen's
/// coefficient-based (lazy) product: at these sizes the blocked GEMM Eigen otherwise picks spends
/// most of its time packing, and the lazy product makes the doubling step about twice as fast.
/// Dynamic sizes keep the blocked product.
template <bool Accumulate = false, class Dst, class Lhs, class Rhs>
void multiply(Dst& dst, const Lhs& a, const Rhs& b) {
  constexpr int rows = Dst::RowsAtCompileTime;
  if constexpr (rows != Dynamic && rows <= 16) {
    if constexpr (Accumulate)
      dst.noalias() += a.lazyProduct(b);
    else
      dst.noalias() = a.lazyProduct(b);
  } else {
    if constexpr (Accumulate)
      dst.noalias() += a * b;
    else
      dst.noalias() = a * b;
  }
}

/// Inverts a fixed-size matrix in place by Gauss–Jordan elimination with partial pivoting: n
/// rank-one updates of the whole matrix (column operations, contiguous in Eigen's column-major
/// storage), about n³ multiply-adds, where LU followed by two triangular solves with n
/// right-hand sides is slower at these sizes. False on a zero pivot or a non-finite result.
template <typename Scalar, int Nx>
bool invert_in_place(SquareMatrix<Scalar, Nx>& M) {
  static_assert(Nx != Dynamic, "fixed sizes only");
  Eigen::Matrix<int, Nx, 1> pivots;
  Vector<Scalar, Nx> multipliers;
  RowVector<Scalar, Nx> pivot_row;
  for (int k = 0; k < Nx; ++k) {
    Index p = k;
    M.col(k).tail(Nx - k).cwiseAbs().maxCoeff(&p);
    p += k;
    pivots(k) = int(p);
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
  for (int k = Nx - 1; k >= 0; --k)
    if (pivots(k) != k) M.col(k).swap(M.col(pivots(k)));
  return all_finite(M);
}

/// inverse = M⁻¹: invert_in_place for fixed sizes up to 16, LU otherwise. False when M is
/// singular or the inverse not finite.
template <typename Scalar, int Nx>
bool invert(const SquareMatrix<Scalar, Nx>& M, SquareMatrix<Scalar, Nx>& inverse) {
  if constexpr (Nx != Dynamic && Nx <= 16) {
    inverse = M;
    return invert_in_place(inverse);
  } else {
    inverse = Eigen::PartialPivLU<SquareMatrix<Scalar, Nx>>(M).inverse();
    return all_finite(inverse);
  }
}

/// Stopping rule of the Riccati doubling, whose relative changes r_k = change / norm shrink
/// quadratically, r_{k+1} ≈ r_k²/C: stop when r_k ≤ tol, or when r_k ≤ √tol and the next change
/// predicted from the last two, r_k³/r_{k−1}², is at most tol (the step it saves would change the
/// result by about rounding). Under linear convergence the prediction is about r_k, so the plain
/// rule decides. `previous` holds r_{k−1} (0 before the first step, which never predicts) and is
/// updated; `predicted` tells which rule stopped. Near the stability boundary the changes can
/// fall quadratically, then grow again as slow modes take over (CAREX 2.8): a predicted stop is
/// therefore continued under the plain rule when its solution fails the final checks.
template <typename Scalar>
bool doubling_converged(Scalar change, Scalar norm, Scalar tol, Scalar& previous, bool& predicted) {
  if (change <= tol * norm) return true;
  const Scalar r = change / norm;
  predicted = r * r <= tol && r * r * r <= tol * previous * previous;
  previous = r;
  return predicted;
}

/// Runs the doubling iteration from s until H converges; returns the number of steps or −1 when
/// the cap was reached, −2 on a non-finite iterate. With `predicted` non-null the stop may be
/// predicted (see doubling_converged), and *predicted says whether it was. For small fixed
/// sizes W = I + G_k H_k is inverted explicitly by invert_in_place, whose inverse and two
/// products cost less than two LU solves with n right-hand sides each (W stays well conditioned
/// along the iteration, G_k, H_k ≥ 0); dynamic sizes solve with the LU factors.
template <typename Scalar, int Nx>
int sda_iterate(SdaState<Scalar, Nx>& s, const AreOptions<Scalar>& options,
                bool* predicted = nullptr) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = s.A.rows();
  Eigen::PartialPivLU<Square> lu(n);
  Square W(n, n), X1(n, n), X2(n, n), HX1(n, n);
  Scalar previous_change = Scalar(0);
  for (int k = 0; k < options.max_iterations; ++k) {
    multiply(W, s.G, s.H);
    W.diagonal().array() += Scalar(1);
    if constexpr (Nx != Dynamic && Nx <= 16) {
      Square Wi(n, n);
      if (!invert(W, Wi)) return -2;
      multiply(X1, Wi, s.A);  // W⁻¹ A_k
      multiply(X2, Wi, s.G);  // W⁻¹ G_k
    } else {
      lu.compute(W);
      X1 = lu.solve(s.A);
      X2 = lu.solve(s.G);
    }
    multiply(HX1, s.H, X1);  // H_k W⁻¹ A_k
    multiply(W, X2, s.A.transpose());
    multiply<true>(s.G, s.A, W);        // G_k + A_k W⁻¹ G_k A_kᵀ
    multiply(W, s.A.transpose(), HX1);  // A_kᵀ H_k W⁻¹ A_k
    multiply(X2, s.A, X1);              // A_k W⁻¹ A_k
    s.A = X2;
    symmetrize(s.G);
    symmetrize(W);
    const Scalar change = norm1(W);
    s.H += W;
    if (!all_finite(change, s.H)) return -2;
    if (predicted == nullptr ? change <= options.tolerance * norm1(s.H)
                             : doubling_converged(change, norm1(s.H), options.tolerance,
                                                  previous_change, *predicted))
      return k + 1;
  }
  return -1;
}

/// The next wider floating-point type (long double for double on most compilers; the type
/// itself when there is none).
template <typename Scalar>
struct Wider {
  using type = Scalar;
};
template <>
struct Wider<float> {
  using type = double;
};
template <>
struct Wider<double> {
  using type = long double;
};

/// The input data after the cross term has been folded in: Ā, Q̄ and G = B R⁻¹ Bᵀ. With an
/// ill-conditioned R, the CARE residual evaluated in working precision carries errors of about
/// cond(R)·ε relative (both in forming G and in applying R⁻¹), which stall the defect correction
/// far from the solution; then `wide` is set and A_wide, Q_wide, G_wide hold the same matrices
/// formed in the wider type, in which care_residual evaluates the residual.
template <typename Scalar, int Nx>
struct ReducedAre {
  using Wide = typename Wider<Scalar>::type;
  SquareMatrix<Scalar, Nx> A, Q, G;
  bool wide = false;
  SquareMatrix<Wide, Nx> A_wide, Q_wide, G_wide;
};

/// Ā = A − B R⁻¹ Nᵀ, Q̄ = Q − N R⁻¹ Nᵀ (symmetrized) and G = B R⁻¹ Bᵀ from the Cholesky factor of
/// R, in the scalar type of `llt`; N may be null.
template <typename Scalar, int Nx, int Nu, typename Real>
void fold_in(const SquareMatrix<Real, Nx>& A, const Matrix<Real, Nx, Nu>& B,
             const SquareMatrix<Real, Nx>& Q, const Matrix<Real, Nx, Nu>* N,
             const Eigen::LLT<SquareMatrix<Scalar, Nu>>& llt, SquareMatrix<Scalar, Nx>& Abar,
             SquareMatrix<Scalar, Nx>& Qbar, SquareMatrix<Scalar, Nx>& G) {
  // With R = LLᵀ, Y = L⁻¹Bᵀ and Z = L⁻¹Nᵀ: G = YᵀY, Ā = A − YᵀZ, Q̄ = Q − ZᵀZ.
  Matrix<Scalar, Nu, Nx> Y = B.transpose().template cast<Scalar>();
  llt.matrixL().solveInPlace(Y);
  G.noalias() = Y.transpose() * Y;
  Abar = A.template cast<Scalar>();
  Qbar = Q.template cast<Scalar>();
  if (N != nullptr) {
    Matrix<Scalar, Nu, Nx> Z = N->transpose().template cast<Scalar>();
    llt.matrixL().solveInPlace(Z);
    Abar.noalias() -= Y.transpose() * Z;
    Qbar.noalias() -= Z.transpose() * Z;
  }
  symmetrize(Qbar);
}

/// True when every eigenvalue of M lies in the open unit disc, by Gelfand's bound
/// ρ(M) ≤ ‖M^(2^j)‖₁^(1/2^j): M is squared until ‖M^(2^j)‖₁ < 1/2. To keep the squares from
/// overflowing or underflowing, M is scaled by a power of two (exactly) whenever its norm leaves
/// [2^−e, 2^e], e a quarter of the exponent range; the scale is carried in the threshold the
/// norm is compared with. Rescaling is rare, so each step costs one product and one norm. False
/// when the bound does not fall below ½ within 64 squarings.
template <typename Scalar, int Nx>
bool powers_vanish(SquareMatrix<Scalar, Nx> M) {
  SquareMatrix<Scalar, Nx> square(M.rows(), M.cols());
  const Scalar high = std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 4);
  const Scalar low = Scalar(1) / high;
  Scalar log2_scale = Scalar(0);  // M^(2^j) = 2^log2_scale · M
  Scalar threshold = Scalar(0.5);  // 2^(−1 − log2_scale): ‖M^(2^j)‖₁ < ½ ⇔ ‖M‖₁ < threshold
  for (int j = 0; j < 64; ++j) {
    const Scalar norm = norm1(M);
    if (!(norm < std::numeric_limits<Scalar>::infinity())) return false;
    if (norm == Scalar(0) || norm < threshold) return true;
    if (norm > high || norm < low) {
      int exponent = 0;
      std::frexp(norm, &exponent);
      M *= std::ldexp(Scalar(1), -exponent);
      log2_scale += Scalar(exponent);
      threshold = std::exp2(Scalar(-1) - log2_scale);
    }
    multiply(square, M, M);
    M = square;
    log2_scale *= Scalar(2);
    threshold = Scalar(2) * threshold * threshold;
  }
  return false;
}

/// Start of the doubling iteration for the CARE AᵀX + XA − XGX + H = 0 from its Cayley
/// transform with shift γ > ρ(A) (Chu, Fan and Lin 2005): with A_γ = A − γI and
/// W_γ = A_γᵀ + H A_γ⁻¹ G, A_0 = I + 2γ W_γ⁻ᵀ, G_0 = 2γ A_γ⁻¹ G W_γ⁻¹, H_0 = 2γ W_γ⁻¹ H A_γ⁻¹.
/// False when the transform is not finite.
template <typename Scalar, int Nx>
bool care_start(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                const SquareMatrix<Scalar, Nx>& H, Scalar gamma, SdaState<Scalar, Nx>& s) {
  using Square = SquareMatrix<Scalar, Nx>;
  Square Ag = A;
  Ag.diagonal().array() -= gamma;
  const Eigen::PartialPivLU<Square> lu_ag(Ag);
  const Square AgiG = lu_ag.solve(G);     // A_γ⁻¹ G
  Square T = lu_ag.transpose().solve(H);  // A_γ⁻ᵀ H
  const Square HAgi = T.transpose();      // H A_γ⁻¹
  Square W = Ag.transpose();
  W.noalias() += H * AgiG;  // W_γ
  const Eigen::PartialPivLU<Square> lu_w(W);
  s.A = lu_w.inverse();
  s.A.transposeInPlace();
  s.A *= Scalar(2) * gamma;
  s.A.diagonal().array() += Scalar(1);           // I + 2γ W_γ⁻ᵀ
  T = lu_w.transpose().solve(AgiG.transpose());  // W_γ⁻ᵀ G A_γ⁻ᵀ
  s.G = (Scalar(2) * gamma) * T.transpose();
  T = lu_w.solve(HAgi);
  s.H = (Scalar(2) * gamma) * T;
  symmetrize(s.G);
  symmetrize(s.H);
  return s.A.allFinite() && s.G.allFinite() && s.H.allFinite();
}

/// Cayley shift for care_start: γ = ‖A‖_F + √(‖G‖_F ‖H‖_F) > ρ(A) keeps A_γ invertible; its size
/// only changes the number of doubling steps logarithmically. Used for the defect correction
/// (where hamiltonian_shift, or the main iteration's shift, cost accuracy on CAREX 2.8 and on
/// random problems) and as the fallback.
template <typename Scalar, int Nx>
Scalar care_shift(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                  const SquareMatrix<Scalar, Nx>& H) {
  const Scalar gamma = A.norm() + std::sqrt(G.norm() * H.norm());
  return gamma > Scalar(0) ? gamma : Scalar(1);
}

/// Cayley shift for the CARE's main iteration: the doubling converges fastest when γ sits near
/// the geometric mean of the extreme moduli of the Hamiltonian's eigenvalues ±λ, estimated by
/// γ = √(‖Ham‖_F / ‖Ham⁻¹‖_F) with Ham = [[A, −G], [−H, −Aᵀ]] (one LU of order 2n, small next to
/// the doubling steps). Falls back to care_shift when Ham is numerically singular.
template <typename Scalar, int Nx>
Scalar hamiltonian_shift(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& G,
                         const SquareMatrix<Scalar, Nx>& H) {
  constexpr int N2 = Nx == Dynamic ? Dynamic : 2 * Nx;
  using Hamiltonian = SquareMatrix<Scalar, N2>;
  const Index n = A.rows();
  Hamiltonian ham(2 * n, 2 * n);
  ham << A, -G, -H, -A.transpose();
  Hamiltonian inverse(2 * n, 2 * n);
  if (!invert(ham, inverse)) return care_shift(A, G, H);
  const Scalar gamma = std::sqrt(ham.norm() / inverse.norm());
  return gamma > Scalar(0) && gamma < std::numeric_limits<Scalar>::infinity() ? gamma
                                                                              : care_shift(A, G, H);
}

/// CARE residual ĀᵀP + PĀ − PGP + Q̄ into `residual`, the closed loop Ā − GP into `closed`;
/// returns the sum of the 1-norms of the residual's terms (the scale of its rounding error).
/// Evaluated in the scalar type T: Scalar, or the wider type of d.A_wide etc.
template <typename T, typename Scalar, int Nx>
Scalar care_residual_in(const SquareMatrix<T, Nx>& A, const SquareMatrix<T, Nx>& G,
                        const SquareMatrix<T, Nx>& Q, const SquareMatrix<Scalar, Nx>& P,
                        SquareMatrix<Scalar, Nx>& residual, SquareMatrix<Scalar, Nx>& closed) {
  using Square = SquareMatrix<T, Nx>;
  const Index n = P.rows();
  const Square Pt = P.template cast<T>();
  Square GP(n, n);
  GP.noalias() = G * Pt;
  closed = (A - GP).template cast<Scalar>();
  Square PA(n, n);
  PA.noalias() = Pt * A;
  Square PGP(n, n);
  PGP.noalias() = Pt * GP;
  const T terms = T(2) * norm1(PA) + norm1(PGP) + norm1(Q);
  residual = (PA + PA.transpose() - PGP + Q).template cast<Scalar>();
  return Scalar(terms);
}

template <typename Scalar, int Nx>
Scalar care_residual(const ReducedAre<Scalar, Nx>& d, const SquareMatrix<Scalar, Nx>& P,
                     SquareMatrix<Scalar, Nx>& residual, SquareMatrix<Scalar, Nx>& closed) {
  if (d.wide) return care_residual_in(d.A_wide, d.G_wide, d.Q_wide, P, residual, closed);
  return care_residual_in(d.A, d.G, d.Q, P, residual, closed);
}

/// Solves the Lyapunov equation AᵀX + XA + Q = 0 for a stable A by Smith's doubling on its Cayley
/// transform: with U = (A − γI)⁻¹(A + γI) (spectrum in the unit disc for γ > 0) X solves the
/// Stein equation X = UᵀXU + X_0, X_0 = 2γ (A − γI)⁻ᵀ Q (A − γI)⁻¹, and
/// X_{k+1} = X_k + U_kᵀ X_k U_k, U_{k+1} = U_k², converges quadratically. Returns the number of
/// steps, −1 at the cap, −2 on a non-finite iterate.
template <typename Scalar, int Nx>
int smith_lyapunov(const SquareMatrix<Scalar, Nx>& A, const SquareMatrix<Scalar, Nx>& Q,
                   Scalar gamma, SquareMatrix<Scalar, Nx>& X, const AreOptions<Scalar>& options) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = A.rows();
  Square Ag = A;
  Ag.diagonal().array() -= gamma;
  Square U(n, n), T(n, n), step(n, n);
  if (!invert(Ag, U)) return -2;  // (A − γI)⁻¹
  multiply(T, Q, U);
  multiply(X, U.transpose(), T);
  X *= Scalar(2) * gamma;
  symmetrize(X);
  U *= Scalar(2) * gamma;
  U.diagonal().array() += Scalar(1);  // I + 2γ(A − γI)⁻¹ = (A − γI)⁻¹(A + γI)
  if (!all_finite(U, X)) return -2;
  for (int k = 0; k < options.max_iterations; ++k) {
    multiply(T, X, U);
    multiply(step, U.transpose(), T);
    multiply(T, U, U);
    U = T;
    symmetrize(step);
    const Scalar change = norm1(step);
    X += step;
    if (!all_finite(change, X)) return -2;
    if (change <= options.tolerance * norm1(X)) return k + 1;
  }
  return -1;
}

template <typename Scalar, int Nx>
using AreResult = Result<SquareMatrix<Scalar, Nx>>;

/// The whole solver for either domain; N may be null (no cross term). The domain is a template
/// argument so that a program solving only DAREs does not compile the CARE's Cayley transform,
/// defect correction and wide-precision residual, and vice versa.
template <TimeDomain domain, typename Scalar, int Nx, int Nu>
AreResult<Scalar, Nx> solve_are(const SquareMatrix<Scalar, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                                const SquareMatrix<Scalar, Nx>& Q,
                                const SquareMatrix<Scalar, Nu>& R, const Matrix<Scalar, Nx, Nu>* N,
                                const AreOptions<Scalar>& options) {
  using Square = SquareMatrix<Scalar, Nx>;
  const Index n = A.rows();
  // Failures before a solution exists hand back P = 0.
  const auto fail = [n](Status status, const char* message) {
    return AreResult<Scalar, Nx>(status, message, Square::Zero(n, n));
  };
  using Out = AreResult<Scalar, Nx>;
  constexpr bool continuous = domain == TimeDomain::Continuous;
  const bool check = options.check_preconditions;
  const Scalar tol = options.check_tolerance;

  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite() ||
      (N != nullptr && !N->allFinite()))
    return fail(Status::InvalidInput, "A, B, Q, R or N has a non-finite entry");
  if (check) {
    if (!is_symmetric(Q, tol)) return fail(Status::InvalidInput, "Q is not symmetric");
    if (!is_symmetric(R, tol)) return fail(Status::InvalidInput, "R is not symmetric");
    if (!is_positive_definite(R, tol)) return fail(Status::NotConvex, "R is not positive definite");
  }

  // Fold R and N in.
  const Eigen::LLT<SquareMatrix<Scalar, Nu>> llt(R);
  if (llt.info() != Eigen::Success) return fail(Status::NotConvex, "R is not positive definite");
  ReducedAre<Scalar, Nx> d;
  fold_in(A, B, Q, N, llt, d.A, d.Q, d.G);
  using Wide = typename ReducedAre<Scalar, Nx>::Wide;
  if constexpr (continuous &&
                std::numeric_limits<Wide>::digits > std::numeric_limits<Scalar>::digits) {
    // cond(R) ≥ (max Lᵢᵢ / min Lᵢᵢ)²; from 10⁴ on, the residual's rounding matters.
    const auto diagonal = llt.matrixLLT().diagonal().cwiseAbs();
    const Scalar ratio = diagonal.maxCoeff() / diagonal.minCoeff();
    if (ratio * ratio > Scalar(1e4)) {
      const Eigen::LLT<SquareMatrix<Wide, Nu>> llt_wide(R.template cast<Wide>());
      if (llt_wide.info() == Eigen::Success) {
        fold_in(A, B, Q, N, llt_wide, d.A_wide, d.Q_wide, d.G_wide);
        d.wide = true;
      }
    }
  }

  // Stabilizability is proven by success (a certified stable A − BK) and needs the eigenvalues
  // of A only to name the failure; a certified Q̄ > 0 makes (Ā, Q̄) detectable at once. So with
  // Q̄ > 0, the common case, the checks cost two small Cholesky factorizations, and the PBH tests
  // run only when the solve fails.
  const char* detect_message = N != nullptr ? "(A - B R^-1 N^T, Q - N R^-1 N^T) is not detectable"
                                            : "(A, Q) is not detectable";
  const auto pbh_failure = [&](bool test_detectability) -> Status {
    const Eigen::EigenSolver<Square> eig(d.A, false);
    if (eig.info() != Eigen::Success) return Status::NumericalFailure;
    const Vector<std::complex<Scalar>, Nx> ev = eig.eigenvalues();
    if (!pbh_stabilizable(d.A, B, ev, domain, tol)) return Status::NotStabilizable;
    if (test_detectability && !pbh_detectable<Scalar, Nx, Nu, Nx>(d.A, d.Q, ev, domain, tol))
      return Status::NotDetectable;
    return Status::Ok;
  };
  const auto pbh_message = [&](Status status) {
    return status == Status::NotStabilizable ? "(A, B) is not stabilizable"
           : status == Status::NotDetectable ? detect_message
                                             : "the eigenvalues of A could not be computed";
  };
  const bool q_definite = check && detail::certified_positive_definite(d.Q, tol);
  if (check && !q_definite) {
    // Q̄ is exactly symmetric and was just found not certifiably definite: the eigenvalues
    // decide.
    if (n > 0 && (!all_finite(d.Q) || !detail::semidefinite_by_eigenvalues(d.Q, tol)))
      return fail(Status::NotConvex, N != nullptr ? "Q - N R^-1 N^T is not positive semidefinite"
                                                  : "Q is not positive semidefinite");
    const Status pbh = pbh_failure(true);
    if (pbh != Status::Ok) return fail(pbh, pbh_message(pbh));
  }
  // A failed solve of checked data with Q̄ > 0: the PBH test says whether (A, B) was the cause.
  const auto diagnose = [&](Out failed) {
    if (q_definite) {
      const Status pbh = pbh_failure(false);
      if (pbh != Status::Ok) return fail(pbh, pbh_message(pbh));
    }
    return failed;
  };

  SdaState<Scalar, Nx> s;
  Scalar gamma = Scalar(0);
  if constexpr (!continuous) {
    s.A = d.A;
    s.G = d.G;
    s.H = d.Q;
  } else {
    // The estimated shift may fall on an eigenvalue of Ā; the conservative one, γ > ρ(Ā),
    // cannot.
    gamma = hamiltonian_shift(d.A, d.G, d.Q);
    if (!care_start(d.A, d.G, d.Q, gamma, s)) {
      gamma = care_shift(d.A, d.G, d.Q);
      if (!care_start(d.A, d.G, d.Q, gamma, s))
        return diagnose(
            fail(Status::NumericalFailure, "the Cayley transform of the CARE broke down"));
    }
  }

  // Final checks of P: closed loop stable and residual small. Continuous: A − BK = Ā − GP;
  // discrete: A − BK = (I + GP)⁻¹Ā. The CARE's P is refined first.
  const auto finish = [&](Square P) -> Out {
    Square closed(n, n);
    Square residual(n, n);
    Scalar terms = Scalar(0);
    bool stable = false;
    if constexpr (!continuous) {
      // A − BK = (I + GP)⁻¹Ā = Ā − B(R + BᵀPB)⁻¹BᵀPĀ (the cross term is folded into Ā): an m × m
      // Cholesky factorization instead of an n × n inversion.
      Matrix<Scalar, Nx, Nu> PB(n, B.cols());
      multiply(PB, P, B);
      SquareMatrix<Scalar, Nu> S = R;
      multiply<true>(S, B.transpose(), PB);
      const Eigen::LLT<SquareMatrix<Scalar, Nu>> llt_s(S);
      if (llt_s.info() == Eigen::Success) {
        Matrix<Scalar, Nu, Nx> K(B.cols(), n);
        multiply(K, PB.transpose(), d.A);
        llt_s.solveInPlace(K);
        Square BK(n, n), PAc(n, n);
        multiply(BK, B, K);
        closed = d.A - BK;
        multiply(PAc, P, closed);
        multiply(residual, d.A.transpose(), PAc);
        terms = norm1(residual) + norm1(d.Q) + norm1(P);
        residual += d.Q - P;
        stable = powers_vanish(closed);
      }
    } else {
      // Residuals above this fraction of their terms' size are refined; below the second the
      // correction is a Newton–Kleinman step (see below).
      const Scalar refine_above = std::numeric_limits<Scalar>::epsilon();
      const Scalar newton_below = std::sqrt(refine_above);
      terms = care_residual(d, P, residual, closed);
      // Defect correction: P + Δ solves the CARE when Δ solves the CARE of the same form
      // A_cᵀΔ + ΔA_c − ΔGΔ + Res(P) = 0 with A_c = Ā − GP. When the residual is below √ε of its
      // terms, Δ is taken from the Lyapunov equation A_cᵀΔ + ΔA_c + Res(P) = 0 instead (a
      // Newton–Kleinman step, whose new residual −ΔGΔ is quadratically small), by Smith's
      // doubling, which costs a third of the Riccati doubling. Otherwise, or when Smith's
      // iteration fails (A_c not stable in floating point), Δ comes from the CARE for Δ by the
      // doubling iteration. A correction is kept only when it lowers the residual.
      Square delta(n, n), corrected(n, n), residual2(n, n), closed2(n, n);
      for (int step = 0; step < 2 && norm1(residual) > refine_above * terms; ++step) {
        const Scalar correction_shift = care_shift(closed, d.G, residual);
        bool solved = norm1(residual) <= newton_below * terms &&
                      smith_lyapunov(closed, residual, correction_shift, delta, options) >= 0;
        if (!solved) {
          SdaState<Scalar, Nx> c;
          solved = care_start(closed, d.G, residual, correction_shift, c) &&
                   sda_iterate(c, options) >= 0;
          delta = c.H;
        }
        if (!solved) break;
        corrected = P + delta;
        const Scalar terms2 = care_residual(d, corrected, residual2, closed2);
        if (!(norm1(residual2) < norm1(residual))) break;
        // A step that gains less than a factor 10 has reached the rounding floor.
        const bool at_floor = norm1(residual2) > Scalar(0.1) * norm1(residual);
        P = corrected;
        residual = residual2;
        closed = closed2;
        terms = terms2;
        if (at_floor) break;
      }
      // Re λ < 0 for every eigenvalue of A_c exactly when the Cayley transform
      // (γI − A_c)⁻¹(γI + A_c) = 2γ(γI − A_c)⁻¹ − I has its spectrum in the unit disc.
      const Scalar shift = std::max(gamma, norm1(closed));
      Square minus = -closed;
      minus.diagonal().array() += shift;
      Square cayley(n, n);
      if (invert(minus, cayley)) {
        cayley *= Scalar(2) * shift;
        cayley.diagonal().array() -= Scalar(1);
        stable = powers_vanish(cayley);
      }
    }
    if (!stable)
      return Out(Status::NumericalFailure, "the solution does not stabilize the closed loop", P);
    if (!(norm1(residual) <= options.residual_tolerance * terms))
      return Out(Status::NumericalFailure, "the residual of the solution is too large", P);
    return Out(P);
  };

  const auto stopped = [&](int steps) {
    return steps == -2
               ? fail(Status::NumericalFailure, "the doubling iteration broke down")
               : Out(Status::MaxIterations, "the doubling iteration reached max_iterations", s.H);
  };
  bool predicted = false;
  if (const int steps = sda_iterate(s, options, &predicted); steps < 0)
    return diagnose(stopped(steps));
  Out out = finish(s.H);
  if (!out.ok() && predicted) {
    // The predicted stop may have come before slow modes took over; continue the iteration
    // from where it stopped under the plain rule.
    if (const int steps = sda_iterate(s, options); steps < 0) return diagnose(stopped(steps));
    out = finish(s.H);
  }
  return out.ok() ? out : diagnose(out);
}

/// Copies the inputs into plain matrices after checking their sizes; calls solve_are.
template <TimeDomain domain, class DA, class DB, class DQ, class DR, class DN>
auto solve_are_checked(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                       const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                       const Eigen::MatrixBase<DN>* N,
                       const AreOptions<typename DA::Scalar>& options) {
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime;
  constexpr int Nu = DB::ColsAtCompileTime;
  const Index n = A.rows();
  const Index m = B.cols();
  if (n == 0 || m == 0 || A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n ||
      R.rows() != m || R.cols() != m || (N != nullptr && (N->rows() != n || N->cols() != m)))
    return AreResult<Scalar, Nx>(
        Status::InvalidInput,
        "sizes differ: need A n-by-n, B n-by-m, Q n-by-n, R m-by-m, N n-by-m, n, m >= 1",
        SquareMatrix<Scalar, Nx>::Zero(n, n));
  const SquareMatrix<Scalar, Nx> a = A;
  const Matrix<Scalar, Nx, Nu> b = B;
  const SquareMatrix<Scalar, Nx> q = Q;
  const SquareMatrix<Scalar, Nu> r = R;
  if (N == nullptr) return solve_are<domain, Scalar, Nx, Nu>(a, b, q, r, nullptr, options);
  const Matrix<Scalar, Nx, Nu> cross = *N;
  return solve_are<domain, Scalar, Nx, Nu>(a, b, q, r, &cross, options);
}

}  // namespace detail

/// Stabilizing solution P of the continuous-time algebraic Riccati equation (eq. 3.13)
///   AᵀP + PA − PBR⁻¹BᵀP + Q = 0,
/// the cost-to-go matrix of infinite-horizon continuous LQR (K = R⁻¹BᵀP, eq. 3.12).
/// Preconditions: Q = Qᵀ ≥ 0, R = Rᵀ > 0, (A, B) stabilizable, (A, Q) detectable.
/// Fails with `InvalidInput` (sizes, a non-finite entry, Q or R not symmetric), `NotConvex`
/// (R not positive definite, Q not positive semidefinite), `NotStabilizable`, `NotDetectable`,
/// `MaxIterations` (value: the last iterate) or `NumericalFailure` (breakdown, or a result that
/// is not stabilizing or leaves a large residual; value: that result).
template <class DA, class DB, class DQ, class DR>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are_checked<TimeDomain::Continuous, DA, DB, DQ, DR, DB>(A, B, Q, R, nullptr,
                                                                               options);
}

/// CARE with the cross weight N of the cost xᵀQx + 2xᵀNu + uᵀRu:
///   AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q = 0, with K = R⁻¹(BᵀP + Nᵀ).
/// Preconditions as `care` without N, with Q − NR⁻¹Nᵀ ≥ 0 in place of Q ≥ 0 and detectability
/// of (A − BR⁻¹Nᵀ, Q − NR⁻¹Nᵀ). Same failure statuses.
template <class DA, class DB, class DQ, class DR, class DN>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DN>& N, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are_checked<TimeDomain::Continuous>(A, B, Q, R, &N, options);
}

/// Stabilizing solution P of the discrete-time algebraic Riccati equation (eq. 3.22)
///   P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q,
/// the cost-to-go matrix of infinite-horizon discrete LQR (K = (R + BᵀPB)⁻¹BᵀPA, eq. 3.23).
/// Preconditions: Q = Qᵀ ≥ 0, R = Rᵀ > 0, (A, B) stabilizable, (A, Q) detectable (A may be
/// singular). Fails with the statuses listed for `care`.
template <class DA, class DB, class DQ, class DR>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are_checked<TimeDomain::Discrete, DA, DB, DQ, DR, DB>(A, B, Q, R, nullptr,
                                                                             options);
}

/// DARE with the cross weight N of the stage cost xᵀQx + 2xᵀNu + uᵀRu (eqs. 3.24–3.26):
///   P = AᵀPA − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q, with K = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ).
/// Preconditions and failures as `care` with N.
template <class DA, class DB, class DQ, class DR, class DN>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DN>& N, const AreOptions<typename DA::Scalar>& options = {}) {
  return detail::solve_are_checked<TimeDomain::Discrete>(A, B, Q, R, &N, options);
}

}  // namespace ctrl
