#pragma once
/// \file
/// Finite-horizon LQR. Discrete time: the time-invariant recursion (eqs. 3.19–3.20), the
/// time-varying one with cross terms (eqs. 3.24–3.26) and the fixed-point iteration of the
/// recursion towards the DARE (eq. 3.22), all as calls of the one affine-quadratic engine of
/// `riccati_recursion.hpp` (whose `solve` is itself the affine case, eqs. 3.27–3.31).
/// Continuous time: the differential Riccati equation (eqs. 3.15–3.16) integrated backward from
/// P(tf) = Qf, with K(t) at any t.
///
/// Costs are ½-weighted (docs/conventions.md): the optimal cost from x0 is the cost-to-go
/// ½x0ᵀP_0x0, half of the book's x0ᵀP_0x0 (eqs. 3.17–3.19 have no ½); P and K are the book's.

#include <Eigen/StdVector>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/stage_index.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/riccati_recursion.hpp"

namespace ctrl {

namespace detail {

/// The first defect of the data of a finite-horizon LQR problem, naming the argument: a size
/// (A nx × nx, B nx × nu, Q and Qf nx × nx, R nu × nu, S nx × nu; S may be null), a non-finite
/// entry, or a non-symmetric Q, R or Qf; null when the data are fine.
template <class DA, class DB, class DQ, class DR, class DS, class DQf>
const char* check_lqr_data(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                           const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                           const Eigen::MatrixBase<DS>* S, const Eigen::MatrixBase<DQf>& Qf) {
  const Index n = A.rows(), m = B.cols();
  if (A.cols() != n) return "A must be square (nx rows and nx columns)";
  if (B.rows() != n) return "B must have nx rows and nu columns";
  if (Q.rows() != n || Q.cols() != n) return "Q must have nx rows and nx columns";
  if (R.rows() != m || R.cols() != m) return "R must have nu rows and nu columns";
  if (S != nullptr && (S->rows() != n || S->cols() != m))
    return "S must have nx rows and nu columns";
  if (Qf.rows() != n || Qf.cols() != n) return "Qf must have nx rows and nx columns";
  if (!all_finite(A)) return "A has a non-finite entry";
  if (!all_finite(B)) return "B has a non-finite entry";
  if (!all_finite(Q)) return "Q has a non-finite entry";
  if (!all_finite(R)) return "R has a non-finite entry";
  if (S != nullptr && !all_finite(*S)) return "S has a non-finite entry";
  if (!all_finite(Qf)) return "Qf has a non-finite entry";
  if (!is_symmetric(Q)) return "Q is not symmetric";
  if (!is_symmetric(R)) return "R is not symmetric";
  if (!is_symmetric(Qf)) return "Qf is not symmetric";
  return nullptr;
}

/// The time-invariant recursion of `finite_horizon_lqr` into an existing recursion of checked
/// data (the allocation-free path of `iterate_riccati`).
template <typename Scalar, int Nx, int Nu>
Outcome finite_horizon_in_place(RiccatiRecursion<Scalar, Nx, Nu>& rec,
                                const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                                const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
                                const Matrix<Scalar, Nx, Nu>& S, const Matrix<Scalar, Nx, Nx>& Qf) {
  auto stage = AffineQuadraticStage<Scalar, Nx, Nu>::zero(A.rows(), B.cols());
  stage.A = A;
  stage.B = B;
  stage.Q = Q;
  stage.R = R;
  stage.S = S;
  const Vector<Scalar, Nx> qf = Vector<Scalar, Nx>::Zero(A.rows());
  return rec.solve([&](Index) -> const AffineQuadraticStage<Scalar, Nx, Nu>& { return stage; }, Qf,
                   qf, Scalar(0));
}

/// The recursion type `finite_horizon_lqr` returns for the argument types DA (A) and DB (B).
template <class DA, class DB>
using RecursionFor =
    RiccatiRecursion<typename DA::Scalar, DA::RowsAtCompileTime, DB::ColsAtCompileTime>;

/// `finite_horizon_lqr` with S null for no cross weight.
template <class DA, class DB, class DQ, class DR, class DS, class DQf>
Result<RecursionFor<DA, DB>> finite_horizon_lqr(Index horizon, const Eigen::MatrixBase<DA>& A,
                                                const Eigen::MatrixBase<DB>& B,
                                                const Eigen::MatrixBase<DQ>& Q,
                                                const Eigen::MatrixBase<DR>& R,
                                                const Eigen::MatrixBase<DS>* S,
                                                const Eigen::MatrixBase<DQf>& Qf) {
  using Rec = RecursionFor<DA, DB>;
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime, Nu = DB::ColsAtCompileTime;
  using Out = Result<Rec>;
  if (horizon < 1) return Out(Status::InvalidInput, "horizon must be at least 1", Rec());
  if (const char* error = check_lqr_data(A, B, Q, R, S, Qf))
    return Out(Status::InvalidInput, error, Rec());
  Rec rec(horizon, A.rows(), B.cols());
  const Matrix<Scalar, Nx, Nx> a = A, q = Q, qf = Qf;
  const Matrix<Scalar, Nx, Nu> b = B;
  const Matrix<Scalar, Nu, Nu> r = R;
  Matrix<Scalar, Nx, Nu> s = Matrix<Scalar, Nx, Nu>::Zero(A.rows(), B.cols());
  if (S != nullptr) s = *S;
  const Outcome out = finite_horizon_in_place(rec, a, b, q, r, s, qf);
  if (!out.ok()) return Out(out.status(), out.message(), std::move(rec));
  return Out(std::move(rec));
}

}  // namespace detail

/// Time-invariant finite-horizon discrete LQR (eqs. 3.18–3.20, with the cross weight S of
/// eq. 3.24, Nx × Nu): minimizes ½x_NᵀQf x_N + Σ_{t<N} ½(xᵀQx + 2xᵀSu + uᵀRu) subject to
/// x_{t+1} = A x_t + B u_t over N = `horizon` stages, and returns the designed recursion: K_t and
/// P_t of eqs. 3.19–3.20 (3.25–3.26 with S), k_t = 0, so u_t = −K_t x_t (`policy(dt)` makes it an
/// `AffinePolicy`) and the optimal cost from x0 is ½x0ᵀP_0x0 (`cost_to_go(0, x0)`; the book's
/// unweighted cost is twice that). The design allocates its storage; re-solving in place without
/// allocation is `RiccatiRecursion::solve`.
///
/// Fails with `InvalidInput` for horizon < 1, a size that does not fit (the message names the
/// argument), a non-finite entry or a non-symmetric Q, R or Qf; with `NotConvex` when
/// R + BᵀP_{t+1}B is not positive definite at some stage (as it is whenever Q, Qf ⪰ 0 and R ≻ 0);
/// with `NumericalFailure` on overflow. On a failure of the recursion the value is the recursion,
/// with `failed_stage()` the stage at fault.
template <class DA, class DB, class DQ, class DR, class DS, class DQf>
Result<detail::RecursionFor<DA, DB>> finite_horizon_lqr(
    Index horizon, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
    const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DS>& S,
    const Eigen::MatrixBase<DQf>& Qf) {
  return detail::finite_horizon_lqr(horizon, A, B, Q, R, &S, Qf);
}

/// `finite_horizon_lqr` without cross weight (S = 0): eqs. 3.19–3.20 exactly. Same statuses.
template <class DA, class DB, class DQ, class DR, class DQf>
Result<detail::RecursionFor<DA, DB>> finite_horizon_lqr(Index horizon,
                                                        const Eigen::MatrixBase<DA>& A,
                                                        const Eigen::MatrixBase<DB>& B,
                                                        const Eigen::MatrixBase<DQ>& Q,
                                                        const Eigen::MatrixBase<DR>& R,
                                                        const Eigen::MatrixBase<DQf>& Qf) {
  return detail::finite_horizon_lqr<DA, DB, DQ, DR, DB, DQf>(horizon, A, B, Q, R, nullptr, Qf);
}

/// Stage data of the time-varying problem of eq. 3.24: x_{t+1} = A x + B u, stage cost
/// ½xᵀQx + ½uᵀRu + xᵀSu.
template <typename Scalar, int Nx, int Nu>
struct LinearQuadraticStage {
  Matrix<Scalar, Nx, Nx> A;  ///< state matrix A_t
  Matrix<Scalar, Nx, Nu> B;  ///< input matrix B_t
  Matrix<Scalar, Nx, Nx> Q;  ///< state weight Q_t
  Matrix<Scalar, Nu, Nu> R;  ///< input weight R_t
  Matrix<Scalar, Nx, Nu> S;  ///< cross weight S_t
};

/// Time-varying finite-horizon discrete LQR with cross terms (eqs. 3.24–3.26) over N = `horizon`
/// stages: `stage(t)` returns (a reference to) the `LinearQuadraticStage` of stage t = 0..N−1;
/// the returned recursion holds the gains
/// K_t = (R_t + B_tᵀP_{t+1}B_t)⁻¹(B_tᵀP_{t+1}A_t + S_tᵀ) and the matrices P_t from P_N = Qf.
/// Only the symmetric parts of Q_t and R_t enter. The optimal cost from x0 is ½x0ᵀP_0x0. The
/// sizes are those of Qf (nx) and of stage(0).B (nu); the design allocates its storage.
///
/// Fails with `InvalidInput` for horizon < 1, a Qf that is not square, and as
/// `RiccatiRecursion::solve` does: `InvalidInput` for non-finite or wrongly sized data,
/// `NotConvex` when R_t + B_tᵀP_{t+1}B_t is not positive definite, `NumericalFailure` on overflow
/// (the value is then the recursion, with `failed_stage()` the stage at fault).
template <class StageFn, class DQf>
auto time_varying_lqr(Index horizon, StageFn&& stage, const Eigen::MatrixBase<DQf>& Qf) {
  using Stage = std::decay_t<decltype(stage(Index(0)))>;
  using InputMatrix = decltype(Stage::B);
  using Scalar = typename InputMatrix::Scalar;
  constexpr int Nx = InputMatrix::RowsAtCompileTime, Nu = InputMatrix::ColsAtCompileTime;
  using Rec = RiccatiRecursion<Scalar, Nx, Nu>;
  using Out = Result<Rec>;
  if (horizon < 1) return Out(Status::InvalidInput, "horizon must be at least 1", Rec());
  if (Qf.rows() != Qf.cols()) return Out(Status::InvalidInput, "Qf must be square", Rec());
  Rec rec(horizon, Qf.rows(), stage(Index(0)).B.cols());
  auto buffer = AffineQuadraticStage<Scalar, Nx, Nu>::zero(rec.nx(), rec.nu());
  const auto as_affine = [&](Index t) -> const AffineQuadraticStage<Scalar, Nx, Nu>& {
    const auto& s = stage(t);
    buffer.A = s.A;
    buffer.B = s.B;
    buffer.Q = s.Q;
    buffer.R = s.R;
    buffer.S = s.S;
    return buffer;
  };
  const Matrix<Scalar, Nx, Nx> qf_matrix = Qf;
  const Vector<Scalar, Nx> qf = Vector<Scalar, Nx>::Zero(rec.nx());
  const Outcome out = rec.solve(as_affine, qf_matrix, qf, Scalar(0));
  if (!out.ok()) return Out(out.status(), out.message(), std::move(rec));
  return Out(std::move(rec));
}

/// P and K of the infinite-horizon discrete LQR obtained by iterating the recursion (3.19) from
/// P = P0 until max|P_k − P_{k−1}| < tolerance (exercise 2), and the iterations it took.
template <typename Scalar, int Nx, int Nu>
struct RiccatiIteration {
  Matrix<Scalar, Nx, Nx> P;  ///< the last iterate P_k (the cost-to-go is ½xᵀPx)
  Matrix<Scalar, Nu, Nx> K;  ///< the gain of the last step, u = −Kx
  Index iterations = 0;      ///< number of recursion steps taken
};

/// Iterates one stage of the recursion (3.19–3.20) at a time, P_{k} from P_{k−1} starting at
/// P0, until the largest entry of |P_k − P_{k−1}| is below `tolerance`; under stabilizability
/// and detectability this converges to the stabilizing DARE solution (eq. 3.22) and K to
/// eq. 3.23 (max_iterations defaults to 100000). Fails with `InvalidInput` for bad data (as
/// `finite_horizon_lqr`, and P0 not nx × nx), tolerance ≤ 0 or max_iterations < 1, `NotConvex` as
/// `finite_horizon_lqr`, and `MaxIterations` (with the last iterate) when the tolerance is not met
/// within max_iterations.
template <class DA, class DB, class DQ, class DR, class DP>
auto iterate_riccati(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                     const Eigen::MatrixBase<DP>& P0, typename DA::Scalar tolerance,
                     Index max_iterations = 100000) {
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime, Nu = DB::ColsAtCompileTime;
  using Out = Result<RiccatiIteration<Scalar, Nx, Nu>>;
  if (!(tolerance > Scalar(0)) || max_iterations < 1)
    return Out(Status::InvalidInput, "tolerance must be positive and max_iterations at least 1");
  if (const char* error = detail::check_lqr_data<DA, DB, DQ, DR, DB, DP>(A, B, Q, R, nullptr, P0))
    return Out(Status::InvalidInput, error);
  const Matrix<Scalar, Nx, Nx> a = A, q = Q;
  const Matrix<Scalar, Nx, Nu> b = B;
  const Matrix<Scalar, Nu, Nu> r = R;
  const Matrix<Scalar, Nx, Nu> s = Matrix<Scalar, Nx, Nu>::Zero(A.rows(), B.cols());
  RiccatiRecursion<Scalar, Nx, Nu> one(1, A.rows(), B.cols());
  RiccatiIteration<Scalar, Nx, Nu> it;
  it.P = P0;
  it.K.setZero(B.cols(), A.rows());
  for (it.iterations = 1; it.iterations <= max_iterations; ++it.iterations) {
    const Outcome out = detail::finite_horizon_in_place(one, a, b, q, r, s, it.P);
    if (!out.ok()) return Out(out.status(), out.message(), it);
    const Scalar change = (one.P(0) - it.P).cwiseAbs().maxCoeff();
    it.P = one.P(0);
    it.K = one.K(0);
    if (change < tolerance) return Out(it);
  }
  it.iterations = max_iterations;
  return Out(Status::MaxIterations, "the Riccati iteration did not converge", it);
}

/// The continuous finite-horizon LQR of eqs. 3.15–3.16: P(t) solving the differential Riccati
/// equation −Ṗ = AᵀP + PA − PBR⁻¹BᵀP + Q on [0, tf] with P(tf) = Qf, and the gain
/// K(t) = R⁻¹BᵀP(t) of the optimal policy u = −K(t)x. The cost-to-go of the cost
/// ½x(tf)ᵀQf x(tf) + ½∫ xᵀQx + uᵀRu dt from x at time t is ½xᵀP(t)x (half the book's, eq. 3.15
/// having no ½).
///
/// The solution is dense: `continuous_finite_horizon_lqr` integrates the equation backward by
/// classical RK4 on a uniform grid of `steps` intervals, symmetrizing P after each step, and
/// stores P and Ṗ at every node; P(t) between nodes is the cubic Hermite interpolant, whose
/// O(h⁴) error matches RK4's. Evaluating P(t), K(t) or the policy allocates nothing with fixed
/// sizes.
template <typename Scalar, int Nx, int Nu>
class ContinuousFiniteHorizonLqr {
 public:
  using StateMatrix = Matrix<Scalar, Nx, Nx>;  ///< P(t)
  using GainMatrix = Matrix<Scalar, Nu, Nx>;   ///< K(t)
  using StateVector = Vector<Scalar, Nx>;      ///< x
  using InputVector = Vector<Scalar, Nu>;      ///< u

  /// An empty solution (what a failed `continuous_finite_horizon_lqr` hands back).
  ContinuousFiniteHorizonLqr() = default;

  /// The solution of eqs. 3.15–3.16 by backward RK4 over `steps` intervals; see
  /// `continuous_finite_horizon_lqr`, which calls it, for the preconditions and statuses.
  template <class DA, class DB, class DQ, class DR, class DQf>
  static Result<ContinuousFiniteHorizonLqr> integrate(const Eigen::MatrixBase<DA>& A,
                                                      const Eigen::MatrixBase<DB>& B,
                                                      const Eigen::MatrixBase<DQ>& Q,
                                                      const Eigen::MatrixBase<DR>& R,
                                                      const Eigen::MatrixBase<DQf>& Qf, Scalar tf,
                                                      Index steps) {
    using Out = Result<ContinuousFiniteHorizonLqr>;
    if (const char* error =
            detail::check_lqr_data<DA, DB, DQ, DR, DB, DQf>(A, B, Q, R, nullptr, Qf))
      return Out(Status::InvalidInput, error);
    if (!(tf > Scalar(0)) || !std::isfinite(tf))
      return Out(Status::InvalidInput, "tf must be positive and finite");
    if (steps < 1) return Out(Status::InvalidInput, "steps must be at least 1");
    Matrix<Scalar, Nu, Nu> factor = R;
    if (B.cols() == 0 || !cholesky_in_place(factor))
      return Out(Status::NotConvex, "R is not positive definite");
    ContinuousFiniteHorizonLqr sol;
    sol.tf_ = tf;
    sol.RinvBt_ = B.transpose();
    cholesky_solve_in_place(factor, sol.RinvBt_);
    const StateMatrix a = A, q = Q, qf = Qf;
    const StateMatrix G = B * sol.RinvBt_;  // B R⁻¹ Bᵀ
    if (!sol.integrate_backward(a, G, q, qf, steps))
      return Out(Status::NumericalFailure, "the Riccati solution became non-finite");
    return Out(std::move(sol));
  }

  /// Final time tf.
  Scalar final_time() const { return tf_; }
  /// Number of RK4 intervals.
  Index steps() const { return static_cast<Index>(P_.size()) - 1; }

  /// P(t) for t in [0, tf] (clamped to the interval), by Hermite interpolation on the RK4
  /// interval `stage_index(t, h, steps)`; zero for an empty solution.
  StateMatrix P(Scalar t) const {
    if (P_.size() < 2) return StateMatrix::Zero(RinvBt_.cols(), RinvBt_.cols());
    const Index n = steps();
    const Scalar h = tf_ / Scalar(n);
    const Scalar tc = std::min(std::max(t, Scalar(0)), tf_);
    const Index i = stage_index(tc, h, n);
    const Scalar s = (tc - Scalar(i) * h) / h;
    const Scalar s2 = s * s, s3 = s2 * s;
    const auto a = static_cast<std::size_t>(i), b = a + 1;
    return (Scalar(2) * s3 - Scalar(3) * s2 + Scalar(1)) * P_[a] +
           (s3 - Scalar(2) * s2 + s) * h * dP_[a] + (Scalar(3) * s2 - Scalar(2) * s3) * P_[b] +
           (s3 - s2) * h * dP_[b];
  }

  /// K(t) = R⁻¹BᵀP(t) (eq. 3.16).
  GainMatrix K(Scalar t) const {
    GainMatrix k = RinvBt_ * P(t);
    return k;
  }

  /// The policy u = −K(t)x, callable by `simulate`.
  template <class X>
  InputVector operator()(Scalar t, const X& x) const {
    return -(K(t) * x);
  }

 private:
  // F(P) = AᵀP + PA − P G P + Q = −Ṗ, exactly symmetric.
  static StateMatrix riccati_rate(const StateMatrix& A, const StateMatrix& G, const StateMatrix& Q,
                                  const StateMatrix& P) {
    const StateMatrix AtP = A.transpose() * P;
    StateMatrix f = AtP + AtP.transpose() - P * G * P + Q;
    symmetrize(f);
    return f;
  }

  // Classical RK4 backward in time, dP/dτ = F(P) with τ = tf − t, from P(tf) = Qf, storing P and
  // Ṗ = −F(P) at every node; P is symmetrized after each step. False when P becomes non-finite.
  bool integrate_backward(const StateMatrix& A, const StateMatrix& G, const StateMatrix& Q,
                          const StateMatrix& Qf, Index steps) {
    const Index n = A.rows();
    const auto count = static_cast<std::size_t>(steps);
    P_.assign(count + 1, StateMatrix::Zero(n, n));
    dP_.assign(count + 1, StateMatrix::Zero(n, n));
    const Scalar h = tf_ / Scalar(steps);
    StateMatrix P(n, n);
    symmetric_part(Qf, P);
    StateMatrix k1 = riccati_rate(A, G, Q, P);
    P_[count] = P;
    dP_[count] = -k1;
    for (std::size_t i = count; i-- > 0;) {
      const StateMatrix k2 = riccati_rate(A, G, Q, P + Scalar(0.5) * h * k1);
      const StateMatrix k3 = riccati_rate(A, G, Q, P + Scalar(0.5) * h * k2);
      const StateMatrix k4 = riccati_rate(A, G, Q, P + h * k3);
      P += (h / Scalar(6)) * (k1 + Scalar(2) * (k2 + k3) + k4);
      symmetrize(P);
      k1 = riccati_rate(A, G, Q, P);
      if (!all_finite(P, k1)) return false;
      P_[i] = P;
      dP_[i] = -k1;
    }
    return true;
  }

  Scalar tf_ = 0;
  GainMatrix RinvBt_;
  std::vector<StateMatrix, Eigen::aligned_allocator<StateMatrix>> P_;
  std::vector<StateMatrix, Eigen::aligned_allocator<StateMatrix>> dP_;
};

/// Integrates the differential Riccati equation of eqs. 3.15–3.16 backward from P(tf) = Qf over
/// `steps` RK4 intervals (see `ContinuousFiniteHorizonLqr`). The step must resolve the fastest
/// closed-loop time constant (RK4 is stable for h·|λ| up to about 2.8); the error is O(h⁴).
///
/// Fails with `InvalidInput` for a size that does not fit (the message names the argument),
/// non-finite entries, a non-symmetric Q, R or Qf, tf ≤ 0 or steps < 1; with `NotConvex` when R is
/// not positive definite; with `NumericalFailure` when P becomes non-finite (an indefinite Q or Qf
/// can make the solution escape to infinity in finite time, as can too large a step).
template <class DA, class DB, class DQ, class DR, class DQf>
auto continuous_finite_horizon_lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                   const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                                   const Eigen::MatrixBase<DQf>& Qf, typename DA::Scalar tf,
                                   Index steps = 1000) {
  using Solution =
      ContinuousFiniteHorizonLqr<typename DA::Scalar, DA::RowsAtCompileTime, DB::ColsAtCompileTime>;
  return Solution::integrate(A, B, Q, R, Qf, tf, steps);
}

}  // namespace ctrl
