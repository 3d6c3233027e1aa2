#pragma once
/// \file
/// MPC for tracking in the δu formulation (section 3.4.3, eqs. 3.58–3.61): for
/// x_{t+1} = A x_t + B u_t, y_t = C x_t, the decision variables are the input increments
/// δu_k = u_k − u_{k−1} (eq. 3.59), the inputs are rebuilt as u_k = u_{k−1} + δu_k (eq. 3.60) from
/// the last applied input u_{−1}, and each step solves, in the library's ½-weighted cost
/// convention,
///
///     minimize  J = Σ_{k=1}^{N} ½ (y_k − r_k)ᵀ Q_y (y_k − r_k) + Σ_{k=0}^{N−1} ½ δu_kᵀ R δu_k
///     subject to u_min ≤ u_k ≤ u_max,  δu_min ≤ δu_k ≤ δu_max,  x_min ≤ x_k ≤ x_max (k = 1 … N).
///
/// J is half of the book's eq. 3.61 (the minimizer is the same); the condensed QP
/// ½δUᵀHδU + gᵀδU has H = 2(Γ_δᵀC̄ᵀQ̄_yC̄Γ_δ + R̄), and its objective is 2J up to a constant.
/// (The output sum of eq. 3.61 is taken over k = 1 … N: y_0 is fixed by the measurement, so its
/// term is a constant, and y_N is the first output u_{N−1} can move.) At a steady state δu = 0
/// costs nothing, so the closed loop tracks a constant reachable reference without offset,
/// where a penalty on u itself would pull u towards zero and leave one.

#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/mpc/delta_u_mpc_qp.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/qp/dense_qp.hpp"

namespace ctrl {

/// Tracking MPC in increments δu for Nx states, Nu inputs, Ny outputs and horizon N. Fixed sizes;
/// after `setup`, a step allocates nothing. A policy with memory: `u = mpc(t, x)` tracks the
/// reference of `set_reference` from the input it applied last.
template <typename Scalar, int Nx, int Nu, int Ny, int N>
class DeltaUMpc {
 public:
  static_assert(Nx >= 1 && Nu >= 1 && Ny >= 1 && N >= 1, "fixed positive sizes");
  /// QP variables: the stacked increments δU = (δu_0 … δu_{N−1}).
  static constexpr int Nz = N * Nu;
  /// QP rows: the input box on u_k, then the state box on x_{k+1}, stage by stage.
  static constexpr int Nc = N * Nu + N * Nx;
  /// The QP solver of a step.
  using Qp = DenseQpSolver<Scalar, Nz, Nc>;
  /// The plan of a step.
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  /// A state x.
  using StateVector = Vector<Scalar, Nx>;
  /// An input u (or increment δu).
  using InputVector = Vector<Scalar, Nu>;
  /// An output y = Cx (or reference r).
  using OutputVector = Vector<Scalar, Ny>;
  /// References r_1 … r_N, one per column.
  using Reference = Matrix<Scalar, Ny, N>;

  /// Data of the problem (eq. 3.58 and the weights of eq. 3.61). Bounds may be ±∞; each pair
  /// must pass `detail::valid_bound_pair`.
  struct Problem {
    /// State matrix of x_{t+1} = A x_t + B u_t.
    SquareMatrix<Scalar, Nx> A = SquareMatrix<Scalar, Nx>::Identity();
    /// Input matrix.
    Matrix<Scalar, Nx, Nu> B = Matrix<Scalar, Nx, Nu>::Zero();
    /// Output matrix of y_t = C x_t.
    Matrix<Scalar, Ny, Nx> C = Matrix<Scalar, Ny, Nx>::Zero();
    /// Output weight Q_y ⪰ 0, symmetric.
    SquareMatrix<Scalar, Ny> Qy = SquareMatrix<Scalar, Ny>::Identity();
    /// Increment weight R ≻ 0, symmetric.
    SquareMatrix<Scalar, Nu> R = SquareMatrix<Scalar, Nu>::Identity();
    /// Lower input bound, u_min ≤ u_k.
    InputVector u_min = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Upper input bound, u_k ≤ u_max.
    InputVector u_max = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
    /// Lower increment bound, δu_min ≤ δu_k.
    InputVector du_min = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Upper increment bound, δu_k ≤ δu_max.
    InputVector du_max = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
    /// Lower state bound, x_min ≤ x_k (k = 1 … N).
    StateVector x_min = StateVector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Upper state bound, x_k ≤ x_max.
    StateVector x_max = StateVector::Constant(std::numeric_limits<Scalar>::infinity());
  };

  /// Checks and condenses the problem and factors the QP Hessian once. `InvalidInput`:
  /// non-finite matrices, asymmetric weights, NaN or crossed bounds (the message names the
  /// field). `NotConvex`: the Hessian
  /// 2(Γ_δᵀ C̄ᵀ Q̄_y C̄ Γ_δ + R̄) is not positive definite (R not positive definite).
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    const detail::DeltaUMpcData<Scalar> data{const_view(p.A),
                                             const_view(p.B),
                                             const_view(p.C),
                                             const_view(p.Qy),
                                             const_view(p.R),
                                             const_vector_view(p.u_min),
                                             const_vector_view(p.u_max),
                                             const_vector_view(p.du_min),
                                             const_vector_view(p.du_max),
                                             const_vector_view(p.x_min),
                                             const_vector_view(p.x_max)};
    if (const Outcome valid = detail::check_delta_u_mpc(data); !valid.ok()) return valid;
    problem_ = p;
    // Condensing runs once, in run-time sized matrices (shared code for every size).
    Matrix<Scalar, Dynamic, Dynamic> H, C;
    detail::condense_delta_u_mpc<Scalar>(
        {Nx, Nu, Ny, N}, data, H, C,
        {dynamic_view(g_ref_), dynamic_view(g_x_), dynamic_view(g_u_), dynamic_view(off_x_),
         dynamic_view(off_u_), dynamic_vector_view(l0_), dynamic_vector_view(u0_),
         dynamic_vector_view(zl_), dynamic_vector_view(zu_)});
    const Outcome qp = qp_.setup(H, C);
    if (!qp.ok()) return qp;
    ready_ = true;
    return {};
  }

  /// One step from the measured state x and the last applied input u_prev = u(t−1), tracking
  /// the references r_1 … r_N (an Ny × N matrix, one column per stage) or the constant
  /// reference r_k = r (an Ny-vector); any Eigen expressions. Updates `plan()`. Statuses: `Ok`;
  /// `Infeasible`, `MaxIterations`, `TimeLimit`, `NumericalFailure` from the QP, or when the
  /// predicted states or the cost overflow; `InvalidInput` when setup has not succeeded, a size
  /// is wrong or x, u_prev or the reference is not finite. On failure `plan()` is the fall-back
  /// (`plan().fallback`): the previous plan shifted by one stage, or before any plan (and after
  /// an overflow) u_prev held at every stage, re-predicted from x.
  template <class DX, class DU, class DR>
  Outcome solve(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u_prev,
                const Eigen::MatrixBase<DR>& reference) {
    static_assert(DX::SizeAtCompileTime == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    static_assert(DU::SizeAtCompileTime == Dynamic || DU::SizeAtCompileTime == Nu,
                  "u_prev must have Nu entries");
    static_assert(DR::RowsAtCompileTime == Dynamic || DR::RowsAtCompileTime == Ny,
                  "the reference must have Ny rows");
    static_assert(DR::ColsAtCompileTime == Dynamic || DR::ColsAtCompileTime == 1 ||
                      DR::ColsAtCompileTime == N,
                  "the reference must have 1 or N columns");
    if (x.size() != Nx)
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput, "x must have Nx entries",
                       0);
    if (u_prev.size() != Nu)
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput,
                       "u_prev must have Nu entries", 0);
    if (reference.rows() != Ny || (reference.cols() != 1 && reference.cols() != N))
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput,
                       "the reference must be an Ny-vector or Ny by N", 0);
    // Arguments of the controller's types are read in place, expressions evaluated into
    // temporaries on the stack.
    const StateVector& x_value = x.derived();
    const InputVector& u_value = u_prev.derived();
    if constexpr (DR::ColsAtCompileTime == N) {
      const Reference& r_value = reference.derived();
      return solve_bound(x_value, u_value, r_value);
    } else if constexpr (DR::ColsAtCompileTime == 1) {
      reference_.colwise() = reference.col(0);
    } else if (reference.cols() == N) {
      reference_ = reference;
    } else {
      reference_.colwise() = reference.col(0);
    }
    return solve_bound(x_value, u_value, reference_);
  }

  /// The policy form for `simulate`: `solve(x, last_input(), reference())`, then the input to
  /// apply, u_0 of `plan()` (the fall-back's when the step failed), which becomes the last
  /// input of the next call. t is ignored (LTI problem).
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    solve_bound(x, last_input_, policy_reference_);
    last_input_ = plan_.u0();
    return last_input_;
  }

  /// Sets the input the next `mpc(t, x)` takes as applied last (zero until set; `setup` keeps
  /// it). `InvalidInput` when u does not have Nu entries or is not finite.
  template <class D>
  Outcome set_last_input(const Eigen::MatrixBase<D>& u) {
    if (u.size() != Nu) return {Status::InvalidInput, "u must have Nu entries"};
    if (!all_finite(u)) return {Status::InvalidInput, "u is not finite"};
    last_input_ = u;
    return {};
  }

  /// Sets the reference `mpc(t, x)` tracks: an Ny-vector (constant over the horizon) or an
  /// Ny × N matrix r_1 … r_N (zero until set; `setup` keeps it). `InvalidInput` when r has
  /// another size or is not finite.
  template <class D>
  Outcome set_reference(const Eigen::MatrixBase<D>& r) {
    if (r.rows() != Ny || (r.cols() != 1 && r.cols() != N))
      return {Status::InvalidInput, "r must be an Ny-vector or Ny by N"};
    if (!all_finite(r)) return {Status::InvalidInput, "r is not finite"};
    if constexpr (D::ColsAtCompileTime == N) {
      policy_reference_ = r;
    } else if constexpr (D::ColsAtCompileTime == 1) {
      policy_reference_.colwise() = r.col(0);
    } else if (r.cols() == N) {
      policy_reference_ = r;
    } else {
      policy_reference_.colwise() = r.col(0);
    }
    return {};
  }

  /// The input `mpc(t, x)` takes as applied last.
  const InputVector& last_input() const { return last_input_; }
  /// The reference `mpc(t, x)` tracks, one column per stage.
  const Reference& reference() const { return policy_reference_; }
  /// The plan of the last step (the fall-back when it failed).
  const Plan& plan() const { return plan_; }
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
  Outcome solve_bound(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    if (!ready_ || !all_finite(x, u_prev, reference))
      return fall_back(
          &x, &u_prev, &reference, Status::InvalidInput,
          ready_ ? "x, u_prev or the reference is not finite" : "setup has not succeeded", 0);
    for (Index k = 0; k < N; ++k)
      ref_.template segment<Ny>(k * Ny) = reference.col(k);
    g_.noalias() = g_x_ * x;
    g_.noalias() += g_u_ * u_prev;
    g_.noalias() -= g_ref_ * ref_;
    shift_.noalias() = off_x_ * x;
    shift_.noalias() += off_u_ * u_prev;
    l_ = l0_ - shift_;
    u_ = u0_ - shift_;
    if (start_ == MpcStart::Shifted && has_plan_) shift_working_set();
    const Outcome out =
        qp_.solve(g_, l_, u_, zl_, zu_, start_ == MpcStart::Cold ? QpStart::Cold : QpStart::Warm);
    if (!out.ok())
      return fall_back(&x, &u_prev, &reference, out.status(), out.message(), qp_.iterations());
    InputVector u = u_prev;
    for (Index k = 0; k < N; ++k) {
      u += qp_.z().template segment<Nu>(k * Nu);
      plan_.inputs.col(k) = u;
    }
    predict(x, u_prev, reference);
    if (!all_finite(plan_.states, plan_.cost)) {  // x or the reference near overflow
      has_plan_ = false;  // the fall-back is the input nearest to zero, not this plan
      return fall_back(&x, &u_prev, &reference, Status::NumericalFailure,
                       "the predicted states or the cost overflow", qp_.iterations());
    }
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // States from x under the plan's inputs, and the ½-weighted cost J (half of eq. 3.61, as in
  // the file comment).
  void predict(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    plan_.states.col(0) = x;
    Scalar cost = Scalar(0);
    InputVector before = u_prev;
    for (Index k = 0; k < N; ++k) {
      const InputVector uk = plan_.inputs.col(k), du = uk - before;
      plan_.states.col(k + 1).noalias() = problem_.A * plan_.states.col(k) + problem_.B * uk;
      const OutputVector e = problem_.C * plan_.states.col(k + 1) - reference.col(k);
      cost += e.dot(problem_.Qy * e) + du.dot(problem_.R * du);
      before = uk;
    }
    plan_.cost = Scalar(0.5) * cost;
  }

  // The fall-back plan after a failed step (see `solve`), re-predicted when the arguments are
  // given and finite; returns the failure.
  Outcome fall_back(const StateVector* x, const InputVector* u_prev, const Reference* reference,
                    Status status, const char* message, Index iterations) {
    detail::fall_back_inputs(plan_, has_plan_, u_prev != nullptr ? *u_prev : InputVector::Zero(),
                             iterations);
    if (x != nullptr && all_finite(*x, *u_prev, *reference)) predict(*x, *u_prev, *reference);
    return {status, message};
  }

  void shift_working_set() {
    ws_ = qp_.working_set();
    detail::shift_stage_block(ws_, 0, Nu, N);
    detail::shift_stage_block(ws_, N * Nu, Nx, N);
    detail::shift_stage_block(ws_, Nc, Nu, N);
    qp_.set_working_set(ws_);
  }

  Problem problem_{};
  Qp qp_;
  Matrix<Scalar, Nz, N * Ny> g_ref_;
  Matrix<Scalar, Nz, Nx> g_x_;
  Matrix<Scalar, Nz, Nu> g_u_;
  Matrix<Scalar, Nc, Nx> off_x_;
  Matrix<Scalar, Nc, Nu> off_u_;
  Vector<Scalar, Nz> g_, zl_, zu_;
  Vector<Scalar, Nc> l0_, u0_, l_, u_, shift_;
  Vector<Scalar, N * Ny> ref_;
  Reference reference_;  // the reference of `solve` when it is not already a Reference
  InputVector last_input_ = InputVector::Zero();
  Reference policy_reference_ = Reference::Zero();
  typename Qp::WorkingSet ws_;
  Plan plan_{};
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
