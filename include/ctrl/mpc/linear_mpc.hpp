#pragma once
/// \file
/// Linear MPC (section 3.4): for x_{t+1} = A x_t + B u_t, each step solves the finite-horizon
/// problem of eqs. 3.55–3.57 in the library's ½-weighted cost convention,
///
///     minimize  J = ½ x_Nᵀ Qf x_N + Σ_{k<N} ½ (x_kᵀ Q x_k + u_kᵀ R u_k)
///     subject to u_min ≤ u_k ≤ u_max,  x_min ≤ x_k ≤ x_max (k = 1 … N),
///                F x_k + G u_k ≤ h (k = 0 … N−1),  ‖x_N‖∞ ≤ r_N,
///
/// (J is half of the book's eq. 3.57; the minimizer is the same), condensed into a dense QP
/// ½UᵀHU + gᵀU in U = (u_0 … u_{N−1}) with H = 2(ΓᵀQ̄Γ + R̄), whose objective is 2J up to a
/// constant, solved by `DenseQpSolver`, and applies u_0 (eq. 3.53). r_N = 0 is the terminal
/// equality x_N = 0; r_N = ∞ drops the terminal set.
///
/// Soft state constraints (`Soft = true`): the state box becomes x_min − s ≤ x_k ≤ x_max + s with
/// one slack s_i ≥ 0 per state component over the whole horizon; the QP objective gains
/// ρ Σ s_i + ½ σ ‖s‖² (so J gains half of it). The ℓ1 term makes the penalty exact: when the
/// hard problem is feasible and ρ exceeds the sum over the horizon of the QP's state-box
/// multipliers of each component (`qp().y()`), the soft problem has s = 0 and the hard solution.
/// Input, polyhedral and terminal constraints stay hard.

#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/mpc/linear_mpc_qp.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/qp/dense_qp.hpp"

namespace ctrl {

/// Receding-horizon controller for x_{t+1} = A x_t + B u_t with horizon N, Np polyhedral rows
/// per stage and optional soft state constraints. Fixed sizes only; after `setup`, a step
/// allocates nothing. A policy with memory (the warm start): `u = mpc(t, x)`.
template <typename Scalar, int Nx, int Nu, int N, int Np = 0, bool Soft = false>
class LinearMpc {
 public:
  static_assert(Nx >= 1 && Nu >= 1 && N >= 1 && Np >= 0, "fixed positive sizes");
  /// Slack variables: one per state component when soft.
  static constexpr int Ns = Soft ? Nx : 0;
  /// QP variables: the stacked inputs, then the slacks.
  static constexpr int Nz = N * Nu + Ns;
  /// QP rows of the state box per stage (two one-sided rows per component when soft).
  static constexpr int StateRows = Soft ? 2 * Nx : Nx;
  /// QP rows: state boxes for k = 1 … N, polyhedral rows for k = 0 … N−1, the terminal box.
  static constexpr int Nc = N * StateRows + N * Np + Nx;
  /// The QP solver of a step.
  using Qp = DenseQpSolver<Scalar, Nz, Nc>;
  /// The plan of a step.
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  /// A state x.
  using StateVector = Vector<Scalar, Nx>;
  /// An input u.
  using InputVector = Vector<Scalar, Nu>;

  /// Data of the problem. Bounds may be ±infinity (the default: unconstrained); each pair must
  /// pass `detail::valid_bound_pair`.
  struct Problem {
    /// State matrix of x_{t+1} = A x_t + B u_t.
    SquareMatrix<Scalar, Nx> A = SquareMatrix<Scalar, Nx>::Identity();
    /// Input matrix.
    Matrix<Scalar, Nx, Nu> B = Matrix<Scalar, Nx, Nu>::Zero();
    /// State weight of eq. 3.56, Q ⪰ 0, symmetric.
    SquareMatrix<Scalar, Nx> Q = SquareMatrix<Scalar, Nx>::Identity();
    /// Input weight of eq. 3.56, R ≻ 0, symmetric.
    SquareMatrix<Scalar, Nu> R = SquareMatrix<Scalar, Nu>::Identity();
    /// Terminal weight Qf ⪰ 0: Q, or the DARE solution P of eq. 3.22 (then the unconstrained
    /// MPC is the LQR).
    SquareMatrix<Scalar, Nx> Qf = SquareMatrix<Scalar, Nx>::Identity();
    /// Lower input bound, u_min ≤ u_k (k = 0 … N−1).
    InputVector u_min = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Upper input bound, u_k ≤ u_max.
    InputVector u_max = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
    /// Lower state bound, x_min ≤ x_k (k = 1 … N).
    StateVector x_min = StateVector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Upper state bound, x_k ≤ x_max.
    StateVector x_max = StateVector::Constant(std::numeric_limits<Scalar>::infinity());
    /// State part of the polyhedral rows F x_k + G u_k ≤ h, k = 0 … N−1.
    Matrix<Scalar, Np, Nx> F = Matrix<Scalar, Np, Nx>::Zero();
    /// Input part of the polyhedral rows.
    Matrix<Scalar, Np, Nu> G = Matrix<Scalar, Np, Nu>::Zero();
    /// Right-hand side of the polyhedral rows (+∞: no row; never NaN or −∞).
    Vector<Scalar, Np> h = Vector<Scalar, Np>::Constant(std::numeric_limits<Scalar>::infinity());
    /// Terminal set ‖x_N‖∞ ≤ r_N (0: x_N = 0; ∞: none).
    Scalar terminal_radius = std::numeric_limits<Scalar>::infinity();
    /// Soft-constraint price ρ of the ℓ1 term (> 0, finite); used when Soft.
    Scalar soft_linear_weight = Scalar(1e4);
    /// Soft-constraint price σ of the quadratic term (> 0, finite); used when Soft.
    Scalar soft_quadratic_weight = Scalar(1);
  };

  /// Checks and condenses the problem, then factors the QP Hessian
  /// H = 2(ΓᵀQ̄Γ + R̄) once. `InvalidInput`: non-finite matrices, asymmetric weights, NaN or
  /// crossed bounds, h = −∞, r_N < 0, non-positive soft prices (the message names the field).
  /// `NotConvex`: H not positive definite (R not positive definite).
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    const detail::LinearMpcShape shape{Nx, Nu, N, Np, Soft};
    const detail::LinearMpcData<Scalar> data{const_view(p.A),
                                             const_view(p.B),
                                             const_view(p.Q),
                                             const_view(p.R),
                                             const_view(p.Qf),
                                             const_view(p.F),
                                             const_view(p.G),
                                             const_vector_view(p.u_min),
                                             const_vector_view(p.u_max),
                                             const_vector_view(p.x_min),
                                             const_vector_view(p.x_max),
                                             const_vector_view(p.h),
                                             p.terminal_radius,
                                             p.soft_linear_weight,
                                             p.soft_quadratic_weight};
    if (const Outcome valid = detail::check_linear_mpc(shape, data); !valid.ok()) return valid;
    problem_ = p;
    // Condensing runs once, in run-time sized matrices (shared code for every size).
    Matrix<Scalar, Dynamic, Dynamic> H, C;
    detail::condense_linear_mpc<Scalar>(
        shape, data, H, C,
        {dynamic_view(gx_), dynamic_view(offset_), dynamic_vector_view(g0_),
         dynamic_vector_view(l0_), dynamic_vector_view(u0_), dynamic_vector_view(zl_),
         dynamic_vector_view(zu_)});
    const Outcome qp = qp_.setup(H, C);
    if (!qp.ok()) return qp;
    ready_ = true;
    return {};
  }

  /// One MPC step from the measured state x (any Eigen expression of Nx entries): solves the
  /// QP (warm-started as `start()` says) and updates `plan()`. Statuses: `Ok`; `Infeasible`,
  /// `MaxIterations`, `TimeLimit`, `NumericalFailure` from the QP; `NumericalFailure` also when
  /// the predicted states or the cost overflow (x near the largest double); `InvalidInput` when
  /// setup has not succeeded or x is not finite. On failure `plan()` is the fall-back
  /// (`plan().fallback`): the previous plan shifted by one stage, re-predicted from x, or before
  /// any plan (and after an overflow) the input of the box nearest to zero, so `plan().u0()` is
  /// still usable.
  template <class DX>
  Outcome solve(const Eigen::MatrixBase<DX>& x) {
    static_assert(DX::SizeAtCompileTime == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    if (x.size() != Nx)
      return fall_back(nullptr, Status::InvalidInput, "x must have Nx entries", 0);
    const StateVector& x_value = x.derived();  // in place, or an expression's value on the stack
    return solve_state(x_value);
  }

  /// The policy form u = π(x) of eq. 3.54: `solve(x)`, then u_0 of `plan()` (the fall-back's
  /// when the step failed); t is ignored (LTI problem).
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    solve_state(x);
    return plan_.u0();
  }

  /// The last plan.
  const Plan& plan() const { return plan_; }
  /// Slacks s of the last successful soft solve (empty when not soft).
  Vector<Scalar, Ns> slack() const { return qp_.z().template tail<Ns>(); }
  /// How the next step warm-starts (default `Shifted`).
  void set_start(MpcStart start) { start_ = start; }
  /// How the next step warm-starts.
  MpcStart start() const { return start_; }
  /// The QP solver, for its options (iteration cap, time budget) and multipliers.
  Qp& qp() { return qp_; }
  /// The QP solver.
  const Qp& qp() const { return qp_; }
  /// The problem given to the last successful `setup`.
  const Problem& problem() const { return problem_; }

 private:
  Outcome solve_state(const StateVector& x) {
    if (!ready_ || !all_finite(x))
      return fall_back(&x, Status::InvalidInput,
                       ready_ ? "x is not finite" : "setup has not succeeded", 0);
    g_.noalias() = gx_ * x;
    g_ += g0_;
    shift_.noalias() = offset_ * x;
    l_ = l0_ - shift_;  // ±∞ stays ±∞
    u_ = u0_ - shift_;
    QpStart qp_start = start_ == MpcStart::Cold ? QpStart::Cold : QpStart::Warm;
    if (start_ == MpcStart::Shifted && has_plan_) shift_working_set();
    const Outcome out = qp_.solve(g_, l_, u_, zl_, zu_, qp_start);
    if (!out.ok()) return fall_back(&x, out.status(), out.message(), qp_.iterations());
    for (Index k = 0; k < N; ++k)
      plan_.inputs.col(k) = qp_.z().template segment<Nu>(k * Nu);
    predict(x);
    if (!all_finite(plan_.states, plan_.cost)) {  // x near the overflow threshold
      has_plan_ = false;  // the fall-back is the input nearest to zero, not this plan
      return fall_back(&x, Status::NumericalFailure, "the predicted states or the cost overflow",
                       qp_.iterations());
    }
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // x_{k+1} = A x_k + B u_k from x_0 = x, and the ½-weighted cost J (half of eq. 3.57).
  void predict(const StateVector& x) {
    plan_.states.col(0) = x;
    Scalar cost = Scalar(0);
    for (Index k = 0; k < N; ++k) {
      const StateVector xk = plan_.states.col(k);
      const InputVector uk = plan_.inputs.col(k);
      cost += xk.dot(problem_.Q * xk) + uk.dot(problem_.R * uk);
      plan_.states.col(k + 1).noalias() = problem_.A * xk + problem_.B * uk;
    }
    const StateVector xn = plan_.states.col(N);
    plan_.cost = Scalar(0.5) * (cost + xn.dot(problem_.Qf * xn));
  }

  // The fall-back plan after a failed step (see `solve`), re-predicted from x when it is given
  // and finite; returns the failure.
  Outcome fall_back(const StateVector* x, Status status, const char* message, Index iterations) {
    detail::fall_back_inputs(plan_, has_plan_,
                             InputVector::Zero().cwiseMax(problem_.u_min).cwiseMin(problem_.u_max),
                             iterations);
    if (x != nullptr && all_finite(*x)) predict(*x);
    return {status, message};
  }

  // Moves every stage-indexed entry of the working set one stage earlier; the last stage
  // starts inactive, the terminal rows and slack bounds keep their state.
  void shift_working_set() {
    ws_ = qp_.working_set();
    detail::shift_stage_block(ws_, 0, StateRows, N);
    detail::shift_stage_block(ws_, N * StateRows, Np, N);
    detail::shift_stage_block(ws_, Nc, Nu, N);
    qp_.set_working_set(ws_);
  }

  Problem problem_{};
  Qp qp_;
  Matrix<Scalar, Nz, Nx> gx_;
  Matrix<Scalar, Nc, Nx> offset_;
  Vector<Scalar, Nz> g0_, g_, zl_, zu_;
  Vector<Scalar, Nc> l0_, u0_, l_, u_, shift_;
  typename Qp::WorkingSet ws_;
  Plan plan_{};
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
