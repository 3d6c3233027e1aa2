// care, dare, lqr and dlqr on run-time-sized data of up to 5 states and 3 inputs. A success must
// give a finite symmetric P with a small residual, a stabilizing gain, and a pair (A, B) that is
// stabilizable by an SVD rank test. The rank tests use Eigen's SVD. The gain solve and the
// eigenvalues use ctrl's partial-pivoting LU and Hessenberg QR (linalg/lu.hpp and
// linalg/eigenvalues.hpp, tested against closed forms in test_linalg_*.cpp), which the solvers
// compile anyway: Eigen's EigenSolver and LU would double the cost of compiling this file. Neither
// is what the solvers' own certificates rest on (a residual from Cholesky factors and a norm
// bound on a power of the closed loop).
#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "ctrl/linalg/balance.hpp"
#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/linalg/lu.hpp"
#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/lqr.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

using Eigen::MatrixXd;

constexpr const char* kTarget = "fuzz_are";

// Jacobi SVD of square matrices only, so without the QR preconditioner that a rectangular one
// needs (and its compile cost).
using Svd = Eigen::JacobiSVD<MatrixXd, Eigen::NoQRPreconditioner>;

// Products and transposes through plain matrices: one Eigen product for every formula below,
// where each chained product expression would compile its own.
MatrixXd mul(const MatrixXd& a, const MatrixXd& b) {
  return a * b;
}

MatrixXd tr(const MatrixXd& a) {
  return a.transpose();
}

double max_abs(const MatrixXd& a) {
  return a.cwiseAbs().maxCoeff();
}

double norm1(const MatrixXd& a) {
  return a.cwiseAbs().colwise().sum().maxCoeff();
}

// lhs⁻¹ rhs by partial-pivoting LU; false when a pivot is zero or not finite. Both sides are
// first scaled by the power of 2 that brings max |lhs| to [½, 1): a gain system R + BᵀPB of
// diag(DBL_MIN, 8.3e-317) has a denormal pivot whose reciprocal overflows.
bool solve(MatrixXd lhs, MatrixXd rhs, MatrixXd& x) {
  int exponent = 0;
  std::frexp(max_abs(lhs), &exponent);
  for (const int part : {exponent / 2, exponent - exponent / 2})  // 2^1073 alone overflows
    lhs *= std::ldexp(1.0, -part), rhs *= std::ldexp(1.0, -part);
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1> pivots(lhs.rows());
  if (!ctrl::lu_in_place(lhs, pivots)) return false;
  ctrl::lu_solve_in_place(lhs, pivots, rhs);
  x = rhs;
  return true;
}

/// M balanced by ctrl::balance_in_place (an exact similarity by powers of 2): the QR
/// iteration's absolute error of ε‖M‖ becomes that of the balanced matrix. A − BK with entries
/// of 1.7e26 and 8.6e-26 off the diagonal came back unbalanced as its diagonal, (3.75, −4),
/// where its poles are −0.25 and about 0.
template <typename Matrix>
Matrix balanced(Matrix M) {
  ctrl::balance_in_place(M);
  return M;
}

/// True when some eigenvalue λ of A outside the stable region has a left eigenvector w with
/// wᵀB = 0: an uncontrollable unstable mode, so no stabilizing solution exists. The left
/// eigenspace is the numerical null space of (A − λI)ᵀ relative to ‖A − λI‖, and wᵀB is judged
/// against ‖B‖ alone (B may be tiny next to A). Complex λ = a + ib use the real embedding
/// [[A − aI, bI], [−bI, A − aI]], whose null space has twice the dimension of λ's eigenspace:
/// the null space taken is at most twice the number of eigenvalues clustered at λ, since one
/// large entry of A puts unrelated singular values below the relative threshold (a 2.5e12 next
/// to entries of 1 counted eight for a simple λ). Only a λ that is also a pole of the closed
/// loop A − BK the solution gives (`closed_poles`, empty when unknown) can be uncontrollable.
bool clearly_unstabilizable(
    const MatrixXd& A, const MatrixXd& B, bool discrete,
    const Eigen::Matrix<std::complex<long double>, Eigen::Dynamic, 1>& closed_poles) {
  const Eigen::Index n = A.rows(), m = B.cols();
  // A's eigenvalues in long double, so that stable and unstable are told apart at some thousand
  // roundings of ε_long·‖A‖₁ (a stable mode at −2.7e-11 next to ‖A‖₁ = 300 is 400 roundings of
  // a double eigenvalue, where a mode at exactly 0 computes as a few either side).
  // The scale of their rounding is the balanced matrix's norm: A = [[0, −5.8e303], [2.1e-311,
  // 0]] has eigenvalues ±3.5e-4i, resolved to ε of that.
  const MatrixXd Ab = balanced(A);
  const auto eig = ctrl::eigenvalues(
      Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>(Ab.cast<long double>()));
  if (!eig.ok()) return false;
  const Eigen::VectorXcd lambdas = eig.value().cast<std::complex<double>>();
  // For the imaginary axis the scale is ‖A_bal‖ itself (a stable uncontrollable mode at
  // −6.25e-17 in an A of that size is not on it); the unit circle is at distance 1.
  const long double scale = static_cast<long double>(norm1(Ab));
  const long double boundary = 1e-16L * (discrete ? std::max(1.0L, scale) : scale);
  const double b_norm = B.norm();
  // Eigenvalues are told apart relative to themselves, and to that norm near 0: A with an entry of
  // −3.94 and its others near 1e-11 has distinct eigenvalues −2.6e-11, 7.7e-13 and 1.9e-28, each
  // controllable, which an absolute 1e-6 took for one triple eigenvalue with a three-dimensional
  // left null space and a single input.
  const double floor = 1e-9 * norm1(Ab);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = lambdas(i);
    const std::complex<long double> exact = eig.value()(i);
    const double near = 1e-6 * std::max(std::abs(lambda), floor);
    // The unit circle is an absolute scale: where the rounding of ‖A_bal‖ reaches it (a
    // nilpotent A with an entry of 2.6e64, whose eigenvalues are exactly 0), nothing is clear.
    const bool unstable = discrete ? boundary < 1e-6L && std::abs(exact) >= 1.0L - boundary
                                   : exact.real() >= -boundary;
    if (!unstable) continue;
    // An uncontrollable mode stays a pole under every feedback: where A − BK has no pole near
    // λ, B moves it (an entry of 1.9e-130 is data, not rounding: K of 2e130 takes −4 to −0.25).
    // In long double, as A's eigenvalues: a mode at 1 + 2.2e-14 whose control authority is
    // 6.7e-16 moves to its mirror image 1 − 2.2e-14, one rounding of A − BK in double.
    if (closed_poles.size() > 0 &&
        (closed_poles.array() - exact).abs().minCoeff() > 1e-15L * std::max(std::abs(exact), scale))
      continue;
    Eigen::Index cluster = 0;
    for (Eigen::Index j = 0; j < n; ++j)
      cluster += std::abs(lambdas(j) - lambda) <= near;
    const double a = lambda.real(), b = lambda.imag();
    const MatrixXd I = MatrixXd::Identity(n, n);
    MatrixXd M = MatrixXd::Zero(2 * n, 2 * n);
    M.block(0, 0, n, n) = A - a * I;
    M.block(0, n, n, n) = b * I;
    M.block(n, 0, n, n) = -b * I;
    M.block(n, n, n, n) = A - a * I;
    MatrixXd Bm = MatrixXd::Zero(2 * n, 2 * m);
    Bm.block(0, 0, n, m) = B;
    Bm.block(n, m, n, m) = B;
    const Svd svd(M.transpose(), Eigen::ComputeFullV);
    const Eigen::VectorXd& sigma = svd.singularValues();
    Eigen::Index k = 0;  // dimension of the numerical left null space
    while (k < 2 * cluster && sigma(2 * n - 1 - k) <= 1e-10 * std::max(sigma(0), 1e-300))
      ++k;
    if (k == 0) continue;
    if (k > 2 * m) return true;
    // WBᵀ (2m × k, k ≤ 2m) padded with zero columns to a square matrix: the padding adds only
    // zero singular values, after WB's k.
    MatrixXd WBt = MatrixXd::Zero(2 * m, 2 * m);
    WBt.leftCols(k) = tr(mul(tr(svd.matrixV().rightCols(k)), Bm));
    const Svd reach(WBt);
    if (reach.singularValues()(k - 1) <= 1e-14 * b_norm) return true;
  }
  return false;
}

/// A small long double matrix (row-major), with plain loops: no Eigen kernel is compiled for
/// long double.
struct LongMatrix {
  Eigen::Index rows, cols;
  std::vector<long double> v;
  LongMatrix(Eigen::Index r, Eigen::Index c) : rows(r), cols(c), v(r * c, 0.0L) {}
  explicit LongMatrix(const MatrixXd& a) : LongMatrix(a.rows(), a.cols()) {
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        (*this)(i, j) = a(i, j);
  }
  long double& operator()(Eigen::Index i, Eigen::Index j) { return v[i * cols + j]; }
  long double operator()(Eigen::Index i, Eigen::Index j) const { return v[i * cols + j]; }
  long double norm1() const {
    long double best = 0;
    for (Eigen::Index j = 0; j < cols; ++j) {
      long double sum = 0;
      for (Eigen::Index i = 0; i < rows; ++i)
        sum += std::fabs((*this)(i, j));
      best = std::max(best, sum);
    }
    return best;
  }
};

LongMatrix operator*(const LongMatrix& a, const LongMatrix& b) {
  LongMatrix c(a.rows, b.cols);
  for (Eigen::Index i = 0; i < a.rows; ++i)
    for (Eigen::Index k = 0; k < a.cols; ++k)
      for (Eigen::Index j = 0; j < b.cols; ++j)
        c(i, j) += a(i, k) * b(k, j);
  return c;
}

LongMatrix transposed(const LongMatrix& a) {
  LongMatrix t(a.cols, a.rows);
  for (Eigen::Index i = 0; i < a.rows; ++i)
    for (Eigen::Index j = 0; j < a.cols; ++j)
      t(j, i) = a(i, j);
  return t;
}

/// a⁻¹b by Gaussian elimination with partial pivoting; false on a zero or non-finite pivot.
bool solve_long(LongMatrix a, LongMatrix b, LongMatrix& x) {
  const Eigen::Index n = a.rows;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::fabs(a(i, k)) > std::fabs(a(p, k))) p = i;
    if (!(std::fabs(a(p, k)) > 0) || !std::isfinite(a(p, k))) return false;
    for (Eigen::Index j = 0; j < n; ++j)
      std::swap(a(k, j), a(p, j));
    for (Eigen::Index j = 0; j < b.cols; ++j)
      std::swap(b(k, j), b(p, j));
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const long double f = a(i, k) / a(k, k);
      for (Eigen::Index j = k; j < n; ++j)
        a(i, j) -= f * a(k, j);
      for (Eigen::Index j = 0; j < b.cols; ++j)
        b(i, j) -= f * b(k, j);
    }
  }
  for (Eigen::Index i = n - 1; i >= 0; --i)
    for (Eigen::Index j = 0; j < b.cols; ++j) {
      long double s = b(i, j);
      for (Eigen::Index k = i + 1; k < n; ++k)
        s -= a(i, k) * b(k, j);
      b(i, j) = s / a(i, i);
    }
  x = b;
  return true;
}

/// Whether some power M^(2^j), j ≤ 80, of M has a 1-norm below 1; an overflow (∞ or NaN norm)
/// ends it, not shown stable.
bool powers_vanish(LongMatrix M) {
  for (int j = 0; j <= 80; ++j) {
    const long double norm = M.norm1();
    if (norm < 1.0L) return true;
    if (!std::isfinite(norm)) return false;
    M = M * M;
  }
  return false;
}

/// A − BK with the gain of P, K = (R + BᵀPB)⁻¹(BᵀPA + Sᵀ) or R⁻¹(BᵀP + Sᵀ), formed and solved
/// in long double; false when the gain system is singular.
bool closed_loop_long(const MatrixXd& A, const MatrixXd& B, const MatrixXd& R, const MatrixXd& S,
                      const MatrixXd& P, bool discrete, LongMatrix& M) {
  const LongMatrix Al(A), Bl(B), Rl(R), St(tr(S)), BtP = transposed(Bl) * LongMatrix(P);
  LongMatrix lhs = BtP * Bl, rhs = discrete ? BtP * Al : BtP, K(0, 0);
  for (std::size_t i = 0; i < lhs.v.size(); ++i)  // R + BᵀPB, or R
    lhs.v[i] = (discrete ? lhs.v[i] : 0.0L) + Rl.v[i];
  for (std::size_t i = 0; i < rhs.v.size(); ++i)  // BᵀPA + Sᵀ, or BᵀP + Sᵀ
    rhs.v[i] += St.v[i];
  if (!solve_long(lhs, rhs, K)) return false;
  M = Bl * K;
  for (std::size_t i = 0; i < M.v.size(); ++i)
    M.v[i] = Al.v[i] - M.v[i];
  return true;
}

/// Whether A − BK with the gain of P is stable when formed and solved in long double. A
/// nearly defective pole pair moves by the square root of the rounding of A − BK: a double
/// integrator with Q/R = 1e-30 has ρ = 1 − 3e-9 (100 digits), which double places at or
/// beyond 1 and long double (ε = 1e-19, a move of 3e-10) does not. Stable means that powers of
/// M = A − BK (discrete) or of its Cayley transform (I − hM)⁻¹(I + hM), h = 1/‖M‖₁
/// (continuous) vanish. Where K nearly cancels A (a = −4.2e71, b = −4.3e71: A − BK is −4.9e55
/// in double and 4e52 in long double, while a·r/(r + b²p) = −7e-215), the discrete closed
/// loop is also formed as (I + GP)⁻¹Ā, G = BR⁻¹Bᵀ, Ā = A − BR⁻¹Sᵀ (Woodbury), without that
/// cancellation.
bool stable_in_long_double(const MatrixXd& A, const MatrixXd& B, const MatrixXd& R,
                           const MatrixXd& S, const MatrixXd& P, bool discrete) {
  const LongMatrix Al(A), Bl(B), Rl(R), Pl(P), St(tr(S));
  LongMatrix M(0, 0);
  if (!closed_loop_long(A, B, R, S, P, discrete, M)) return false;
  if (!discrete) {
    const long double h = 1.0L / std::max(M.norm1(), 1e-300L);
    LongMatrix minus(M.rows, M.cols), plus(M.rows, M.cols);
    for (Eigen::Index i = 0; i < M.rows; ++i)
      for (Eigen::Index j = 0; j < M.cols; ++j) {
        minus(i, j) = (i == j) - h * M(i, j);
        plus(i, j) = (i == j) + h * M(i, j);
      }
    return solve_long(minus, plus, M) && powers_vanish(M);
  }
  if (powers_vanish(M)) return true;
  LongMatrix RinvBt(0, 0), RinvSt(0, 0);
  if (!solve_long(Rl, transposed(Bl), RinvBt) || !solve_long(Rl, St, RinvSt)) return false;
  LongMatrix IGP = Bl * RinvBt * Pl, Abar = Bl * RinvSt;
  for (Eigen::Index i = 0; i < IGP.rows; ++i)
    IGP(i, i) += 1.0L;
  for (std::size_t i = 0; i < Abar.v.size(); ++i)
    Abar.v[i] = Al.v[i] - Abar.v[i];
  return solve_long(IGP, Abar, M) && powers_vanish(M);
}

/// ‖residual‖₁ of P and the sum of its terms' 1-norms, AᵀPA − P − FK + Q (F = AᵀPB + S, K =
/// (R + BᵀPB)⁻¹Fᵀ) or AᵀP + PA − FK + Q (F = PB + S, K = R⁻¹Fᵀ), in long double: in double the
/// products' own rounding can exceed the contract (A₁₄ = 1e8 and P₄₄ = 2.3e16 leave Aᵀ(PA) with
/// an error of 1.8e-5 of terms of 1e21, where the exact residual is 1.5e-8 of them). False when
/// the gain system is singular.
bool long_double_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                          const MatrixXd& R, const MatrixXd& S, const MatrixXd& P, bool discrete,
                          long double& norm, long double& terms) {
  const LongMatrix Al(A), Bl(B), Pl(P), Sl(S), Ql(Q), AtP = transposed(Al) * Pl;
  LongMatrix F = discrete ? AtP * Bl : Pl * Bl, lhs(R);
  for (std::size_t i = 0; i < F.v.size(); ++i)
    F.v[i] += Sl.v[i];
  if (discrete) {
    const LongMatrix BtPB = transposed(Bl) * Pl * Bl;
    for (std::size_t i = 0; i < lhs.v.size(); ++i)
      lhs.v[i] += BtPB.v[i];
  }
  LongMatrix K(0, 0);
  if (!solve_long(lhs, transposed(F), K)) return false;
  const LongMatrix FK = F * K, first = discrete ? AtP * Al : AtP;
  const LongMatrix second = discrete ? Pl : Pl * Al;  // −P, or +PA
  LongMatrix residual = first;
  for (std::size_t i = 0; i < residual.v.size(); ++i)
    residual.v[i] += (discrete ? -second.v[i] : second.v[i]) - FK.v[i] + Ql.v[i];
  norm = residual.norm1();
  terms = first.norm1() + second.norm1() + FK.norm1() + Ql.norm1();
  return true;
}

/// ½(M + Mᵀ), each average formed in long double and rounded once: (a + b)/2 in double would
/// overflow for two weights of 1e308, and a/2 + b/2 flush an R of 5e-324 to 0.
MatrixXd symmetric_part(const MatrixXd& M) {
  MatrixXd out(M.rows(), M.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      out(i, j) = static_cast<double>((static_cast<long double>(M(i, j)) + M(j, i)) / 2);
  return out;
}

void check_solution(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd& S, const MatrixXd& P, bool discrete) {
  if (!P.allFinite()) ctrl_fuzz::wrong_success(kTarget, "P is not finite");
  const double p_scale = std::max(1e-300, max_abs(P));
  if (max_abs(P - tr(P)) > 1e-8 * p_scale) ctrl_fuzz::wrong_success(kTarget, "P is not symmetric");
  MatrixXd K, closed;
  const MatrixXd Bt = tr(B), St = tr(S);
  const MatrixXd BtP = mul(Bt, P);
  const MatrixXd gain_lhs = discrete ? MatrixXd(R + mul(BtP, B)) : R;
  if (!solve(gain_lhs, (discrete ? mul(BtP, A) : BtP) + St, K) || !K.allFinite())
    ctrl_fuzz::wrong_success(kTarget, "the gain is singular or not finite");
  long double residual = 0, wide_terms = 0;
  if (!long_double_residual(A, B, Q, R, S, P, discrete, residual, wide_terms) ||
      !std::isfinite(residual))
    ctrl_fuzz::wrong_success(kTarget, "the residual is not finite or its gain system singular");
  double terms = static_cast<double>(wide_terms);
  // The same residual split as the solver checks it, in the reduced data Ā = A − BR⁻¹Sᵀ,
  // Q̄ = Q − SR⁻¹Sᵀ: ĀᵀP + PĀ − PBR⁻¹BᵀP + Q̄, or ĀᵀPĀ − P − ĀᵀPB K̄ + Q̄ and ĀᵀP(Ā − BK̄) − P + Q̄
  // with K̄ = (R + BᵀPB)⁻¹BᵀPĀ. Those terms are as legitimate a scale: they differ where S cancels
  // part of A or Q (a CARE residual of 6.26e-6 of the first split's terms was within the
  // 6.06e-6 contract in the second's).
  MatrixXd RinvSt, Kbar;
  if (solve(R, St, RinvSt)) {
    const MatrixXd Abar = A - mul(B, RinvSt), Qbar = Q - mul(S, RinvSt);
    const MatrixXd PAbar = mul(P, Abar);
    if (!discrete) {
      MatrixXd RinvBtP;
      if (solve(R, BtP, RinvBtP))
        terms = std::max(terms, 2 * norm1(PAbar) + norm1(mul(mul(P, B), RinvBtP)) + norm1(Qbar));
    } else if (solve(gain_lhs, mul(BtP, Abar), Kbar)) {
      const MatrixXd AbartPAbar = mul(tr(Abar), PAbar);
      const MatrixXd feedback = mul(mul(tr(Abar), mul(P, B)), Kbar);
      terms = std::max({terms, norm1(AbartPAbar) + norm1(feedback) + norm1(Qbar) + norm1(P),
                        norm1(AbartPAbar - feedback) + norm1(Qbar) + norm1(P)});
    }
  }
  // The documented contract (AreOptions::residual_tolerance): ‖residual‖₁ at most ε^⅓ of the
  // sum of its terms' 1-norms. Ill-conditioned data reach only that: a CARE whose closed loop
  // spans −7e6 to −6e-4 leaves 1e-6 here, and scipy's Schur method 1.7e-5.
  const double relative = static_cast<double>(residual) / std::max(terms, 1e-300);
  if (relative > ctrl::AreOptions<double>().residual_tolerance)
    ctrl_fuzz::wrong_success(kTarget, "the Riccati residual is large");
  ctrl_fuzz::Stats::get().measure("are: |residual|_1 / terms", relative);
  closed = A - mul(B, K);
  const auto eig = ctrl::eigenvalues(balanced(closed));
  if (eig.ok()) {
    const auto& poles = eig.value();
    const bool stable =
        discrete ? poles.cwiseAbs().maxCoeff() < 1.0 : poles.real().maxCoeff() < 0.0;
    if (!stable && !stable_in_long_double(A, B, R, S, P, discrete))
      ctrl_fuzz::wrong_success(kTarget, "the closed loop is not stable");
  }
  Eigen::Matrix<std::complex<long double>, Eigen::Dynamic, 1> closed_poles;
  LongMatrix closed_long(0, 0);
  if (closed_loop_long(A, B, R, S, P, discrete, closed_long)) {
    Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> M(A.rows(), A.cols());
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j)
        M(i, j) = closed_long(i, j);
    const auto poles = ctrl::eigenvalues(balanced(M));
    if (poles.ok()) closed_poles = poles.value();
  }
  if (clearly_unstabilizable(A, B, discrete, closed_poles))
    ctrl_fuzz::wrong_success(kTarget, "solved a pair with an uncontrollable unstable mode");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  const int mode = in.byte();
  const bool discrete = (mode & 1) != 0;
  const bool cross = (mode & 2) != 0;
  const bool through_lqr = (mode & 4) != 0;
  const Eigen::Index n = in.integer(1, 5), m = in.integer(1, 3);
  const MatrixXd A = in.matrix(n, n);
  const MatrixXd B = in.matrix(n, m);
  const MatrixXd Q = in.weight(n, 1e-3);
  const MatrixXd R = in.weight(m, 1.0);
  const MatrixXd S = cross ? in.matrix(n, m) : MatrixXd::Zero(n, m);

  MatrixXd P;
  bool ok = false;
  if (through_lqr) {
    const auto r = discrete ? (cross ? ctrl::dlqr(A, B, Q, R, S) : ctrl::dlqr(A, B, Q, R))
                            : (cross ? ctrl::lqr(A, B, Q, R, S) : ctrl::lqr(A, B, Q, R));
    ctrl_fuzz::Stats::get().outcome(discrete ? "dlqr" : "lqr", ctrl::to_string(r.status()));
    ok = r.ok();
    if (ok) P = r.value().P;
  } else {
    const auto r = discrete ? (cross ? ctrl::dare(A, B, Q, R, S) : ctrl::dare(A, B, Q, R))
                            : (cross ? ctrl::care(A, B, Q, R, S) : ctrl::care(A, B, Q, R));
    ctrl_fuzz::Stats::get().outcome(discrete ? "dare" : "care", ctrl::to_string(r.status()));
    ok = r.ok();
    if (ok) P = r.value();
  }
  // The solvers document that Q and R enter through their symmetric parts; within the symmetry
  // tolerance the two readings of an ill-conditioned R give different equations.
  if (ok) check_solution(A, B, symmetric_part(Q), symmetric_part(R), S, P, discrete);
  return 0;
}
