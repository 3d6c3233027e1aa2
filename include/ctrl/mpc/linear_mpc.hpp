#pragma once
/// \file
/// Linear MPC (section 3.4): for x_{t+1} = A x_t + B u_t, each step solves the finite-horizon
/// problem of eqs. 3.55–3.57 in the library's ½-weighted cost convention, about references
/// x_ref,k and u_ref,k (zero unless set: the book's regulator) with δx_k = x_k − x_ref,k and
/// δu_k = u_k − u_ref,k,
///
///     minimize  J = ½ δx_Nᵀ Qf δx_N + Σ_{k<N} ½ (δx_kᵀ Q δx_k + δu_kᵀ R δu_k)
///     subject to u_min ≤ u_k ≤ u_max,  x_min ≤ x_k ≤ x_max (k = 1 … N),
///                F x_k + G u_k ≤ h (k = 0 … N−1),  ‖δx_N‖∞ ≤ r_N,
///
/// (J is half of the book's eq. 3.57; the minimizer is the same), condensed into a dense QP
/// ½UᵀHU + gᵀU in U = (u_0 … u_{N−1}) with H = 2(ΓᵀQ̄Γ + R̄), whose objective is 2J up to a
/// constant, solved by `DenseQpSolver`, and applies u_0 (eq. 3.53). r_N = 0 is the terminal
/// equality x_N = x_ref,N; r_N = ∞ drops the terminal set. The bounds are on x and u themselves
/// (not on the deviations), so a setpoint needs no change of coordinates.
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
#include "ctrl/core/storage.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/view_norms.hpp"
#include "ctrl/mpc/linear_mpc_problem.hpp"
#include "ctrl/mpc/linear_mpc_qp.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/qp/dense_qp.hpp"

namespace ctrl {

/// Receding-horizon controller for x_{t+1} = A x_t + B u_t with horizon N, Np polyhedral rows
/// per stage and optional soft state constraints. Nx, Nu, N and Np are fixed or `Dynamic`
/// (sizes from the `Problem`, storage allocated by `setup`); after `setup`, `solve` allocates
/// nothing (with run-time sizes, when x is a `StateVector`). A policy with memory (the warm
/// start): `u = mpc(t, x)`.
template <typename Scalar, int Nx, int Nu, int N, int Np = 0, bool Soft = false>
class LinearMpc {
 public:
  static_assert((Nx >= 1 || Nx == Dynamic) && (Nu >= 1 || Nu == Dynamic) &&
                    (N >= 1 || N == Dynamic) && (Np >= 0 || Np == Dynamic),
                "sizes are positive or Dynamic");
  /// Slack variables: one per state component when soft.
  static constexpr int Ns = Soft ? Nx : 0;
  /// QP variables: the stacked inputs, then the slacks.
  static constexpr int Nz = size_sum(size_product(N, Nu), Ns);
  /// QP rows of the state box per stage (two one-sided rows per component when soft).
  static constexpr int StateRows = Soft ? size_times(2, Nx) : Nx;
  /// QP rows: state boxes for k = 1 … N, polyhedral rows for k = 0 … N−1, the terminal box.
  static constexpr int Nc = size_sum(size_product(N, size_sum(StateRows, Np)), Nx);
  /// The QP solver of a step.
  using Qp = DenseQpSolver<Scalar, Nz, Nc>;
  /// The plan of a step.
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  /// A state x.
  using StateVector = Vector<Scalar, Nx>;
  /// An input u.
  using InputVector = Vector<Scalar, Nu>;
  /// State references x_ref,0 … x_ref,N, one per column.
  using StateReference = typename Plan::StateMatrix;
  /// Input references u_ref,0 … u_ref,N−1, one per column.
  using InputReference = typename Plan::InputMatrix;

  /// Data of the problem (`LinearMpcProblem`).
  using Problem = LinearMpcProblem<Scalar, Nx, Nu, N, Np>;

  /// Checks and condenses the problem, sizes the controller's storage (the only allocations,
  /// with run-time sizes or members beyond Eigen's fixed-size limit), then factors the QP
  /// Hessian H = 2(ΓᵀQ̄Γ + R̄) once. The references are kept when their sizes still fit, and
  /// zero otherwise. `InvalidInput`: a wrong size or horizon (the message names it),
  /// non-finite matrices, asymmetric weights, NaN or crossed bounds, h = −∞, r_N < 0,
  /// non-positive soft prices (the message names the field). `NotConvex`: H not positive
  /// definite (R not positive definite).
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    const detail::LinearMpcShape shape = shape_of(p);
    const detail::LinearMpcData<Scalar> data = data_of(p);
    if (N != Dynamic && p.horizon != N) return {Status::InvalidInput, "the horizon must be N"};
    if (const Outcome valid = detail::check_linear_mpc(shape, data); !valid.ok()) return valid;
    problem_ = p;
    resize(shape);
    // Condensing runs once, in run-time sized matrices (shared code for every size).
    Matrix<Scalar, Dynamic, Dynamic> H, C;
    detail::condense_linear_mpc<Scalar>(
        shape, data, H, C,
        {dynamic_view(gx_), dynamic_view(offset_), dynamic_vector_view(g0_),
         dynamic_vector_view(l0_), dynamic_vector_view(u0_), dynamic_vector_view(zl_),
         dynamic_vector_view(zu_)});
    row_scale_ = norm_inf<Scalar>(const_view(C));
    offset_scale_ = norm_inf<Scalar>(const_view(offset_));
    const Outcome qp = qp_.setup(H, C);
    if (!qp.ok()) return qp;
    // The unconstrained plan is affine in x: a cold step starts from its gain times x plus the
    // plan at x = 0.
    if (const Outcome plan = qp_.unconstrained_minimizer(
            const_view(gx_), dynamic_view(minimizer_gain_), dynamic_view(minimizer_gain_rows_));
        !plan.ok())
      return plan;
    update_reference_terms();
    ready_ = true;
    return {};
  }

  /// Sets the references of the cost and of the terminal set: x_ref an Nx-vector (the same at
  /// every stage) or an Nx × (N+1) matrix x_ref,0 … x_ref,N, u_ref an Nu-vector or an Nu × N
  /// matrix u_ref,0 … u_ref,N−1; any Eigen expressions. A steady state (A x_ref + B u_ref =
  /// x_ref) is a setpoint the closed loop settles at; a trajectory is tracked. Costs
  /// O(N (Nx² + Nx Nu + Nu²)), and with `MpcStart::Cold` also O(nz (nz + nc)) for the cold
  /// start's unconstrained plan (nz, nc the QP's sizes); allocates nothing (with run-time sizes,
  /// when the arguments are `StateReference` / `InputReference` or vectors of the controller's
  /// types). `InvalidInput` when setup has not succeeded, a size is wrong or a value is not finite.
  template <class DX, class DU>
  Outcome set_reference(const Eigen::MatrixBase<DX>& x_ref, const Eigen::MatrixBase<DU>& u_ref) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (x_ref.rows() != nx_ || (x_ref.cols() != 1 && x_ref.cols() != horizon_ + 1))
      return {Status::InvalidInput, "x_ref must be an Nx-vector or Nx by N + 1"};
    if (u_ref.rows() != nu_ || (u_ref.cols() != 1 && u_ref.cols() != horizon_))
      return {Status::InvalidInput, "u_ref must be an Nu-vector or Nu by N"};
    if (!all_finite(x_ref, u_ref)) return {Status::InvalidInput, "a reference is not finite"};
    detail::assign_stages(x_ref_, x_ref);
    detail::assign_stages(u_ref_, u_ref);
    update_reference_terms();
    return {};
  }

  /// One MPC step from the measured state x (any Eigen expression of Nx entries): solves the
  /// QP (warm-started as `start()` says) and updates `plan()`. Statuses: `Ok`; `Infeasible`,
  /// `MaxIterations`, `TimeLimit`, `NumericalFailure` from the QP; `NumericalFailure` also when
  /// the predicted states or the cost overflow (x near the largest double) or break a hard
  /// state constraint beyond √ε of its scale (the condensed QP's tolerance and rounding of its
  /// rows' terms, which an unstable A with huge inputs makes larger than the states);
  /// `InvalidInput` when setup has not succeeded or x is not finite. On failure `plan()` is the
  /// fall-back (`plan().fallback`): the previous plan shifted by one stage, re-predicted from x, or
  /// before any plan (and after the last two failures) the reference input u_ref,k clamped to the
  /// input box, so `plan().u0()` is still usable.
  template <class DX>
  Outcome solve(const Eigen::MatrixBase<DX>& x) {
    static_assert(DX::SizeAtCompileTime == Dynamic || Nx == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    if (!ready_) return fall_back(nullptr, Status::InvalidInput, "setup has not succeeded", 0);
    if (x.size() != nx_)
      return fall_back(nullptr, Status::InvalidInput, "x must have Nx entries", 0);
    const StateVector& x_value = x.derived();  // in place, or an expression's value
    return solve_state(x_value);
  }

  /// The policy form u = π(x) of eq. 3.54: `solve(x)`, then u_0 of `plan()` (the fall-back's
  /// when the step failed); t is ignored (LTI problem).
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    solve(x);
    return plan_.u0();
  }

  /// The last plan.
  const Plan& plan() const { return plan_; }
  /// Slacks s of the last successful soft solve (empty when not soft).
  auto slack() const { return qp_.z().tail(Soft ? nx_ : 0); }
  /// The state references x_ref,0 … x_ref,N.
  const StateReference& state_reference() const { return x_ref_; }
  /// The input references u_ref,0 … u_ref,N−1.
  const InputReference& input_reference() const { return u_ref_; }
  /// How the next step warm-starts (default `Shifted`). Switching to `Cold` after setup maps the
  /// cold start's unconstrained plan once, O(nz (nz + nc)). `Cold` also turns on the QP's
  /// row-value updates (`DenseQpSolver::set_row_value_updates`: a cold step's iterations take
  /// nc (q + 1) multiply-adds for the row values instead of nc nz), which form C H⁻¹ [Cᵀ I] on
  /// the heap, now when set up and at each later setup (setup then takes 1.35–1.55 times as long,
  /// docs/mpc.md); the other starts turn them off.
  void set_start(MpcStart start) {
    start_ = start;
    qp_.set_row_value_updates(start == MpcStart::Cold);
    if (start_ == MpcStart::Cold && ready_ && !minimizer_at_zero_current_)
      update_minimizer_at_zero();
  }
  /// How the next step warm-starts.
  MpcStart start() const { return start_; }
  /// The QP solver, for its options (iteration cap, time budget) and multipliers.
  Qp& qp() { return qp_; }
  /// The QP solver.
  const Qp& qp() const { return qp_; }
  /// The problem given to the last successful `setup`.
  const Problem& problem() const { return problem_; }

 private:
  // Sizes every member for the shape (allocates only for run-time sizes and members beyond
  // Eigen's fixed-size limit); the references are zeroed unless they still fit.
  void resize(const detail::LinearMpcShape& shape) {
    const bool same = shape.nx == nx_ && shape.nu == nu_ && shape.horizon == horizon_;
    nx_ = shape.nx, nu_ = shape.nu, horizon_ = shape.horizon;
    const Index nz = shape.variables(), nc = shape.rows();
    gx_.resize(nz, nx_), offset_.resize(nc, nx_);
    minimizer_gain_.resize(nz, nx_), minimizer_gain_rows_.resize(nc, nx_);
    g0_.resize(nz), g_.resize(nz), g_ref_.resize(nz), zl_.resize(nz), zu_.resize(nz);
    minimizer_at_zero_.resize(nz), cold_z_.resize(nz);
    l0_.resize(nc), u0_.resize(nc), l_.resize(nc), u_.resize(nc), shift_.resize(nc);
    minimizer_rows_at_zero_.resize(nc), cold_cz_.resize(nc);
    ws_.resize(nz + nc);
    plan_.inputs.setZero(nu_, horizon_), plan_.states.setZero(nx_, horizon_ + 1);
    if (!same) x_ref_.setZero(nx_, horizon_ + 1), u_ref_.setZero(nu_, horizon_);
    hold_.resize(nu_, horizon_), work_.resize(nx_, 2);
    dx_.resize(nx_), qx_.resize(nx_), du_.resize(nu_), ru_.resize(nu_);
  }

  static detail::LinearMpcShape shape_of(const Problem& p) {
    return {p.A.rows(), p.B.cols(), p.horizon, p.h.size(), Soft};
  }

  static detail::LinearMpcData<Scalar> data_of(const Problem& p) {
    return detail::linear_mpc_data(p);
  }

  // The references' gradient, terminal box and fall-back inputs (on views: compiled once per
  // scalar type).
  void update_reference_terms() {
    has_reference_ = !(x_ref_.isZero(Scalar(0)) && u_ref_.isZero(Scalar(0)));
    detail::linear_mpc_reference_terms<Scalar>(
        shape_of(problem_), data_of(problem_), const_view(x_ref_), const_view(u_ref_),
        dynamic_vector_view(g_ref_), dynamic_vector_view(l0_), dynamic_vector_view(u0_),
        dynamic_view(hold_), dynamic_view(work_));
    // The cold start's plan at x = 0 follows the references (now, or when the start turns Cold).
    if (start_ == MpcStart::Cold)
      update_minimizer_at_zero();
    else
      minimizer_at_zero_current_ = false;
  }

  // The unconstrained plan and its row values at x = 0 (the references' terms included), for
  // the cold start; cannot fail after setup (the sizes match). Uses g_ as scratch.
  void update_minimizer_at_zero() {
    g_ = g0_;
    if (has_reference_) g_ += g_ref_;
    qp_.unconstrained_minimizer(const_view(g_), dynamic_view(minimizer_at_zero_),
                                dynamic_view(minimizer_rows_at_zero_));
    minimizer_at_zero_current_ = true;
  }

  Outcome solve_state(const StateVector& x) {
    if (!all_finite(x)) return fall_back(&x, Status::InvalidInput, "x is not finite", 0);
    const bool cold = start_ == MpcStart::Cold;
    g_.noalias() = gx_ * x;
    g_ += g0_;
    if (has_reference_) g_ += g_ref_;
    shift_.noalias() = offset_ * x;
    l_ = l0_ - shift_;  // ±∞ stays ±∞
    u_ = u0_ - shift_;
    if (start_ == MpcStart::Shifted && has_plan_) shift_working_set();
    if (cold) {  // the unconstrained plan by the affine map of setup: nx (nz + nc) multiply-adds
      cold_z_.noalias() = minimizer_gain_ * x;
      cold_z_ += minimizer_at_zero_;
      cold_cz_.noalias() = minimizer_gain_rows_ * x;
      cold_cz_ += minimizer_rows_at_zero_;
    }
    const Outcome out = cold ? qp_.solve_cold(g_, l_, u_, zl_, zu_, cold_z_, cold_cz_)
                             : qp_.solve(g_, l_, u_, zl_, zu_, QpStart::Warm);
    if (!out.ok()) return fall_back(&x, out.status(), out.message(), qp_.iterations());
    for (Index k = 0; k < horizon_; ++k)
      plan_.inputs.col(k) = qp_.z().template segment<Nu>(k * nu_, nu_);
    predict(x);
    if (!all_finite(plan_.states, plan_.cost)) {  // x near the overflow threshold
      has_plan_ = false;  // the fall-back is the reference input, not this plan
      return fall_back(&x, Status::NumericalFailure, "the predicted states or the cost overflow",
                       qp_.iterations());
    }
    // The rows' terms are ‖C‖ ‖z‖ + ‖O‖ ‖x‖.
    const Scalar x_size = max_abs<Scalar>(const_view(x));
    if (detail::rows_may_miss_states(
            row_scale_ * max_abs<Scalar>(const_view(qp_.z())) + offset_scale_ * x_size, x_size,
            qp_.options().primal_tolerance) &&
        !detail::plan_meets_state_constraints<Scalar>(
            shape_of(problem_), data_of(problem_), const_view(plan_.states),
            const_view(plan_.inputs), const_view(x_ref_))) {
      has_plan_ = false;
      return fall_back(&x, Status::NumericalFailure,
                       "the predicted states break a hard constraint beyond the QP's rounding",
                       qp_.iterations());
    }
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // x_{k+1} = A x_k + B u_k from x_0 = x, and the ½-weighted cost J of the file comment.
  void predict(const StateVector& x) {
    Scratch<StateVector> dx = scratch(dx_), qx = scratch(qx_);
    Scratch<InputVector> du = scratch(du_), ru = scratch(ru_);
    plan_.states.col(0) = x;
    Scalar cost = Scalar(0);
    for (Index k = 0; k < horizon_; ++k) {
      dx = plan_.states.col(k);
      du = plan_.inputs.col(k);
      plan_.states.col(k + 1).noalias() = problem_.A * dx;
      plan_.states.col(k + 1).noalias() += problem_.B * du;
      if (has_reference_) dx -= x_ref_.col(k), du -= u_ref_.col(k);
      qx.noalias() = problem_.Q * dx;
      ru.noalias() = problem_.R * du;
      cost += dx.dot(qx) + du.dot(ru);
    }
    dx = plan_.states.col(horizon_);
    if (has_reference_) dx -= x_ref_.col(horizon_);
    qx.noalias() = problem_.Qf * dx;
    plan_.cost = Scalar(0.5) * (cost + dx.dot(qx));
  }

  // The fall-back plan after a failed step (see `solve`), re-predicted from x when it is given
  // and finite; returns the failure.
  Outcome fall_back(const StateVector* x, Status status, const char* message, Index iterations) {
    if (ready_) {
      detail::fall_back_inputs(plan_, has_plan_, hold_, iterations);
      if (x != nullptr && all_finite(*x)) predict(*x);
    } else {
      plan_.iterations = iterations;
      plan_.fallback = true;
    }
    return {status, message};
  }

  // Moves every stage-indexed entry of the working set one stage earlier; the last stage
  // starts inactive, the terminal rows and slack bounds keep their state.
  void shift_working_set() {
    // Compile-time sizes where the template has them (the loops then unroll).
    const Index rows = StateRows == Dynamic ? (Soft ? 2 * nx_ : nx_) : StateRows;
    const Index np = Np == Dynamic ? problem_.h.size() : Np;
    const Index stages = N == Dynamic ? horizon_ : N, nu = Nu == Dynamic ? nu_ : Nu;
    const Index nc = Nc == Dynamic ? l0_.size() : Nc;
    ws_ = qp_.working_set();
    detail::shift_stage_block(ws_, 0, rows, stages);
    detail::shift_stage_block(ws_, stages * rows, np, stages);
    detail::shift_stage_block(ws_, nc, nu, stages);
    qp_.set_working_set(ws_);
  }

  static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }

  Problem problem_{};
  Qp qp_;
  Index nx_ = fixed(Nx), nu_ = fixed(Nu), horizon_ = fixed(N);
  StorageMatrix<Scalar, Nz, Nx> gx_;
  StorageMatrix<Scalar, Nc, Nx> offset_;
  Scalar row_scale_ = Scalar(0), offset_scale_ = Scalar(0);  // largest row 1-norms of C and O
  typename Qp::PrimalVector g0_, g_, g_ref_, zl_, zu_;
  typename Qp::ConstraintVector l0_, u0_, l_, u_, shift_;
  typename Qp::WorkingSet ws_;
  Plan plan_{};
  StateReference x_ref_ = StateReference::Zero(fixed(Nx), fixed(size_sum(N, 1)));
  InputReference u_ref_ = InputReference::Zero(fixed(Nu), fixed(N));
  InputReference hold_;                // the fall-back inputs before any plan
  StorageMatrix<Scalar, Nx, 2> work_;  // workspace of the references' terms
  StateVector dx_, qx_;                // workspace of the prediction (run-time sizes)
  InputVector du_, ru_;
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
  bool has_reference_ = false;
  bool minimizer_at_zero_current_ = false;  // whether minimizer_at_zero_ fits the references
  // The cold start (after the members of every step, which keep their places in memory).
  StorageMatrix<Scalar, Nz, Nx> minimizer_gain_;  // −H⁻¹ gx: the unconstrained plan's gain
  StorageMatrix<Scalar, Nc, Nx> minimizer_gain_rows_;  // C times minimizer_gain_
  typename Qp::PrimalVector minimizer_at_zero_, cold_z_;
  typename Qp::ConstraintVector minimizer_rows_at_zero_, cold_cz_;
};

}  // namespace ctrl
