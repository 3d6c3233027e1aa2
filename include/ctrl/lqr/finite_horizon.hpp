#pragma once
/// \file
/// Finite-horizon LQR. Discrete time: the time-invariant recursion (eqs. 3.19–3.20), the
/// time-varying one with cross terms (eqs. 3.24–3.26) and the fixed-point iteration of the
/// recursion towards the DARE (eq. 3.22), all as calls of the one affine-quadratic engine of
/// `riccati_recursion.hpp` (whose `solve` is itself the affine case, eqs. 3.27–3.31).
/// Continuous time: the differential Riccati equation (eqs. 3.15–3.16) integrated backward from
/// P(tf) = Qf, with K(t) at any t.

#include <Eigen/StdVector>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/riccati_recursion.hpp"

namespace ctrl {

namespace detail {

template <typename Scalar, int Nx, int Nu>
const char* check_lqr_data(const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                           const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
                           const Matrix<Scalar, Nx, Nu>& S, const Matrix<Scalar, Nx, Nx>& Qf) {
  const Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m || S.rows() != n || S.cols() != m || Qf.rows() != n || Qf.cols() != n)
    return "the matrices have inconsistent sizes";
  if (!all_finite(A, B, Q, R, S, Qf)) return "a matrix has a non-finite entry";
  if (!is_symmetric(Q)) return "Q is not symmetric";
  if (!is_symmetric(R)) return "R is not symmetric";
  if (!is_symmetric(Qf)) return "Qf is not symmetric";
  return nullptr;
}

}  // namespace detail

/// Time-invariant finite-horizon discrete LQR (eqs. 3.18–3.20, with the optional cross weight
/// S of eq. 3.24): minimizes xᵀ_N Qf x_N + Σ_{t<N} xᵀQx + uᵀRu + 2xᵀSu subject to
/// x_{t+1} = A x_t + B u_t over `rec.horizon()` stages, writing K_t and P_t into `rec`
/// (u_t = −K_t x_t, k_t = 0). The ½ of eq. 3.24 scales the cost and not P or K, so P_t is the P_t
/// of eq. 3.19 and the optimal cost of the problem without ½ is x0ᵀP_0x0. With fixed sizes
/// nothing allocates.
///
/// Fails with `InvalidInput` for inconsistent sizes, non-finite entries or a non-symmetric Q,
/// R or Qf; with `NotConvex` when R + BᵀP_{t+1}B is not positive definite at some stage (as it
/// is whenever Q, Qf ⪰ 0 and R ≻ 0); with `NumericalFailure` on overflow.
template <typename Scalar, int Nx, int Nu>
Outcome finite_horizon_lqr(RiccatiRecursion<Scalar, Nx, Nu>& rec, const Matrix<Scalar, Nx, Nx>& A,
                           const Matrix<Scalar, Nx, Nu>& B, const Matrix<Scalar, Nx, Nx>& Q,
                           const Matrix<Scalar, Nu, Nu>& R, const Matrix<Scalar, Nx, Nu>& S,
                           const Matrix<Scalar, Nx, Nx>& Qf) {
  if (const char* error = detail::check_lqr_data(A, B, Q, R, S, Qf))
    return {Status::InvalidInput, error};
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

/// `finite_horizon_lqr` without cross weight (S = 0): eqs. 3.19–3.20 exactly.
template <typename Scalar, int Nx, int Nu>
Outcome finite_horizon_lqr(RiccatiRecursion<Scalar, Nx, Nu>& rec, const Matrix<Scalar, Nx, Nx>& A,
                           const Matrix<Scalar, Nx, Nu>& B, const Matrix<Scalar, Nx, Nx>& Q,
                           const Matrix<Scalar, Nu, Nu>& R, const Matrix<Scalar, Nx, Nx>& Qf) {
  const Matrix<Scalar, Nx, Nu> S = Matrix<Scalar, Nx, Nu>::Zero(A.rows(), B.cols());
  return finite_horizon_lqr(rec, A, B, Q, R, S, Qf);
}

/// Stage data of the time-varying problem of eq. 3.24: x_{t+1} = A x + B u, stage cost
/// ½xᵀQx + ½uᵀRu + xᵀSu.
template <typename Scalar, int Nx, int Nu>
struct LinearQuadraticStage {
  Matrix<Scalar, Nx, Nx> A;
  Matrix<Scalar, Nx, Nu> B;
  Matrix<Scalar, Nx, Nx> Q;
  Matrix<Scalar, Nu, Nu> R;
  Matrix<Scalar, Nx, Nu> S;
};

/// Time-varying finite-horizon discrete LQR with cross terms (eqs. 3.24–3.26):
/// `stage(t)` returns (a reference to) the `LinearQuadraticStage` of stage t = 0..N−1; the gains
/// K_t = (R_t + B_tᵀP_{t+1}B_t)⁻¹(B_tᵀP_{t+1}A_t + S_tᵀ) and the matrices P_t are written into
/// `rec` from P_N = Qf. Only the symmetric parts of Q_t and R_t enter. The optimal cost from x0
/// is ½x0ᵀP_0x0. With fixed sizes nothing allocates.
///
/// Fails as `RiccatiRecursion::solve` does: `InvalidInput` for non-finite or wrongly sized
/// data (with `rec.failed_stage()` the stage), `NotConvex` when R_t + B_tᵀP_{t+1}B_t is not
/// positive definite, `NumericalFailure` on overflow.
template <typename Scalar, int Nx, int Nu, class StageFn>
Outcome time_varying_lqr(RiccatiRecursion<Scalar, Nx, Nu>& rec, StageFn&& stage,
                         const Matrix<Scalar, Nx, Nx>& Qf) {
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
  const Vector<Scalar, Nx> qf = Vector<Scalar, Nx>::Zero(rec.nx());
  return rec.solve(as_affine, Qf, qf, Scalar(0));
}

/// P and K of the infinite-horizon discrete LQR obtained by iterating the recursion (3.19) from
/// P = P0 until max|P_k − P_{k−1}| < tolerance (exercise 2), and the iterations it took.
template <typename Scalar, int Nx, int Nu>
struct RiccatiIteration {
  Matrix<Scalar, Nx, Nx> P;
  Matrix<Scalar, Nu, Nx> K;
  int iterations = 0;
};

/// Iterates one stage of the recursion (3.19–3.20) at a time, P_{k} from P_{k−1} starting at
/// P0, until the largest entry of |P_k − P_{k−1}| is below `tolerance`; under stabilizability
/// and detectability this converges to the stabilizing DARE solution (eq. 3.22) and K to
/// eq. 3.23. Fails with `InvalidInput` for bad data, tolerance ≤ 0 or max_iterations < 1,
/// `NotConvex` as `finite_horizon_lqr`, and `MaxIterations` (with the last iterate) when the
/// tolerance is not met within max_iterations.
template <typename Scalar, int Nx, int Nu>
Result<RiccatiIteration<Scalar, Nx, Nu>> iterate_riccati(
    const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
    const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
    const Matrix<Scalar, Nx, Nx>& P0, typename detail::NonDeduced<Scalar>::type tolerance,
    int max_iterations = 100000) {
  using Out = Result<RiccatiIteration<Scalar, Nx, Nu>>;
  if (!(tolerance > Scalar(0)) || max_iterations < 1)
    return Out(Status::InvalidInput, "tolerance must be positive and max_iterations at least 1");
  RiccatiRecursion<Scalar, Nx, Nu> one(1, A.rows(), B.cols());
  RiccatiIteration<Scalar, Nx, Nu> it;
  it.P = P0;
  for (it.iterations = 1; it.iterations <= max_iterations; ++it.iterations) {
    const Outcome out = finite_horizon_lqr(one, A, B, Q, R, it.P);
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
/// K(t) = R⁻¹BᵀP(t) of the optimal policy u = −K(t)x.
///
/// The solution is dense: `continuous_finite_horizon_lqr` integrates the equation backward by
/// classical RK4 on a uniform grid of `steps` intervals, symmetrizing P after each step, and
/// stores P and Ṗ at every node; P(t) between nodes is the cubic Hermite interpolant, whose
/// O(h⁴) error matches RK4's. Evaluating P(t), K(t) or the policy allocates nothing with fixed
/// sizes.
template <typename Scalar, int Nx, int Nu>
class ContinuousFiniteHorizonLqr {
 public:
  using StateMatrix = Matrix<Scalar, Nx, Nx>;
  using GainMatrix = Matrix<Scalar, Nu, Nx>;

  /// An empty solution (what a failed `continuous_finite_horizon_lqr` hands back).
  ContinuousFiniteHorizonLqr() = default;

  /// The solution of eqs. 3.15–3.16 by backward RK4 over `steps` intervals; see
  /// `continuous_finite_horizon_lqr`, which calls it, for the preconditions and statuses.
  static Result<ContinuousFiniteHorizonLqr> integrate(const Matrix<Scalar, Nx, Nx>& A,
                                                      const Matrix<Scalar, Nx, Nu>& B,
                                                      const Matrix<Scalar, Nx, Nx>& Q,
                                                      const Matrix<Scalar, Nu, Nu>& R,
                                                      const Matrix<Scalar, Nx, Nx>& Qf, Scalar tf,
                                                      Index steps) {
    using Out = Result<ContinuousFiniteHorizonLqr>;
    using M = Matrix<Scalar, Nx, Nx>;
    const Index n = A.rows(), m = B.cols();
    const Matrix<Scalar, Nx, Nu> no_cross = Matrix<Scalar, Nx, Nu>::Zero(n, m);
    if (const char* error = detail::check_lqr_data(A, B, Q, R, no_cross, Qf))
      return Out(Status::InvalidInput, error);
    if (!(tf > Scalar(0)) || !std::isfinite(tf))
      return Out(Status::InvalidInput, "tf must be positive and finite");
    if (steps < 1) return Out(Status::InvalidInput, "steps must be at least 1");
    Matrix<Scalar, Nu, Nu> factor = R;
    if (m == 0 || !cholesky_in_place(factor))
      return Out(Status::NotConvex, "R is not positive definite");

    ContinuousFiniteHorizonLqr sol;
    sol.tf_ = tf;
    sol.RinvBt_ = B.transpose();
    cholesky_solve_in_place(factor, sol.RinvBt_);
    const M G = B * sol.RinvBt_;  // B R⁻¹ Bᵀ
    // F(P) = AᵀP + PA − P G P + Q = −Ṗ, so backward in time dP/dτ = F(P) with τ = tf − t.
    const auto F = [&](const M& P) -> M {
      const M AtP = A.transpose() * P;
      M f = AtP + AtP.transpose() - P * G * P + Q;
      return Scalar(0.5) * (f + f.transpose());
    };
    const auto count = static_cast<std::size_t>(steps);
    sol.P_.assign(count + 1, M::Zero(n, n));
    sol.dP_.assign(count + 1, M::Zero(n, n));
    const Scalar h = tf / Scalar(steps);
    M P = Scalar(0.5) * (Qf + Qf.transpose());
    M k1 = F(P);
    sol.P_[count] = P;
    sol.dP_[count] = -k1;
    for (std::size_t i = count; i-- > 0;) {
      const M k2 = F(P + Scalar(0.5) * h * k1);
      const M k3 = F(P + Scalar(0.5) * h * k2);
      const M k4 = F(P + h * k3);
      P += (h / Scalar(6)) * (k1 + Scalar(2) * (k2 + k3) + k4);
      P = Scalar(0.5) * (P + P.transpose()).eval();
      k1 = F(P);
      if (!P.allFinite() || !k1.allFinite())
        return Out(Status::NumericalFailure, "the Riccati solution became non-finite");
      sol.P_[i] = P;
      sol.dP_[i] = -k1;
    }
    return Out(std::move(sol));
  }

  /// Final time tf.
  Scalar final_time() const { return tf_; }
  /// Number of RK4 intervals.
  Index steps() const { return static_cast<Index>(P_.size()) - 1; }

  /// P(t) for t in [0, tf] (clamped to the interval), by Hermite interpolation; zero for an
  /// empty solution.
  StateMatrix P(Scalar t) const {
    if (P_.size() < 2) return StateMatrix::Zero(RinvBt_.cols(), RinvBt_.cols());
    const Index n = steps();
    const Scalar h = tf_ / Scalar(n);
    const Scalar tc = std::min(std::max(t, Scalar(0)), tf_);
    Index i = static_cast<Index>(std::floor(tc / h));
    i = std::min(std::max(i, Index(0)), n - 1);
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
  Vector<Scalar, Nu> operator()(Scalar t, const X& x) const {
    return -(K(t) * x);
  }

 private:
  Scalar tf_ = 0;
  GainMatrix RinvBt_;
  std::vector<StateMatrix, Eigen::aligned_allocator<StateMatrix>> P_;
  std::vector<StateMatrix, Eigen::aligned_allocator<StateMatrix>> dP_;
};

/// Integrates the differential Riccati equation of eqs. 3.15–3.16 backward from P(tf) = Qf over
/// `steps` RK4 intervals (see `ContinuousFiniteHorizonLqr`). The step must resolve the fastest
/// closed-loop time constant (RK4 is stable for h·|λ| up to about 2.8); the error is O(h⁴).
///
/// Fails with `InvalidInput` for inconsistent sizes, non-finite entries, a non-symmetric Q, R or
/// Qf, tf ≤ 0 or steps < 1; with `NotConvex` when R is not positive definite; with
/// `NumericalFailure` when P becomes non-finite (an indefinite Q or Qf can make the solution
/// escape to infinity in finite time, as can too large a step).
template <typename Scalar, int Nx, int Nu>
Result<ContinuousFiniteHorizonLqr<Scalar, Nx, Nu>> continuous_finite_horizon_lqr(
    const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
    const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
    const Matrix<Scalar, Nx, Nx>& Qf, typename detail::NonDeduced<Scalar>::type tf,
    Index steps = 1000) {
  return ContinuousFiniteHorizonLqr<Scalar, Nx, Nu>::integrate(A, B, Q, R, Qf, tf, steps);
}

}  // namespace ctrl
