#pragma once
/// \file
/// Time-varying linear MPC: the receding-horizon problem of eqs. 3.55–3.57 with a model, weights
/// and references that change along the horizon and from step to step, in the library's
/// ½-weighted cost convention,
///
///     minimize  J = Σ_{k<N} ½ (δx_kᵀ Q_k δx_k + δu_kᵀ R_k δu_k) + ½ δx_Nᵀ Qf δx_N
///     subject to x_{k+1} = A_k x_k + B_k u_k + c_k,  u_min ≤ u_k ≤ u_max,
///                x_min ≤ x_k ≤ x_max (k = 1 … N),  ‖δx_N‖∞ ≤ r_N,
///
/// with δx_k = x_k − x_ref,k and δu_k = u_k − u_ref,k. This is MPC about a trajectory: with A_k,
/// B_k the Jacobians of a nonlinear model along a nominal (x̄_k, ū_k) and
/// c_k = f(x̄_k, ū_k) − A_k x̄_k − B_k ū_k, the model is the nonlinear one to first order in
/// absolute coordinates, so the bounds are the plant's own. Each step condenses the current
/// stages into a dense QP (`time_varying_mpc_qp.hpp`), factors it and solves it with
/// `DenseQpSolver`, warm-started from the previous step's working set.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/storage.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/view_norms.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/mpc/time_varying_mpc_qp.hpp"
#include "ctrl/qp/arguments.hpp"
#include "ctrl/qp/dense_qp.hpp"

namespace ctrl {

/// Receding-horizon controller for x_{k+1} = A_k x_k + B_k u_k + c_k with horizon N. Nx, Nu and
/// N are fixed or `Dynamic`. `setup` sizes everything (the only allocations); then, at every
/// step, `set_stage` / `set_terminal` (or `shift_stages`) update the horizon and `solve(x)`
/// condenses, factors and solves, allocating nothing.
template <typename Scalar, int Nx, int Nu, int N>
class TimeVaryingMpc {
 public:
  static_assert((Nx >= 1 || Nx == Dynamic) && (Nu >= 1 || Nu == Dynamic) &&
                    (N >= 1 || N == Dynamic),
                "sizes are positive or Dynamic");
  /// QP variables: the stacked inputs.
  static constexpr int Nz = size_product(N, Nu);
  /// QP rows: the state box of x_1 … x_N, then the terminal box.
  static constexpr int Nc = size_product(size_sum(N, 1), Nx);
  /// The QP solver of a step.
  using Qp = DenseQpSolver<Scalar, Nz, Nc>;
  /// The plan of a step.
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  /// A state x.
  using StateVector = Vector<Scalar, Nx>;
  /// An input u.
  using InputVector = Vector<Scalar, Nu>;

  /// What stays fixed along a run: the sizes and the bounds (±∞: none, the default).
  struct Problem {
    /// The defaults at the template's sizes (a `Dynamic` size starts empty, horizon 0).
    Problem() : Problem(fixed(Nx), fixed(Nu), fixed(N)) {}
    /// The defaults for nx states, nu inputs and a horizon of `stages` stages (sizes the
    /// template fixes are taken from it).
    Problem(Index nx, Index nu, Index stages)
        : u_min(sized<InputVector>(nu).setConstant(-infinity())),
          u_max(sized<InputVector>(nu).setConstant(infinity())),
          x_min(sized<StateVector>(nx).setConstant(-infinity())),
          x_max(sized<StateVector>(nx).setConstant(infinity())),
          horizon(N == Dynamic ? stages : N) {}

    /// Lower input bound, u_min ≤ u_k (k = 0 … N−1).
    InputVector u_min;
    /// Upper input bound.
    InputVector u_max;
    /// Lower state bound, x_min ≤ x_k (k = 1 … N).
    StateVector x_min;
    /// Upper state bound.
    StateVector x_max;
    /// The horizon N (with a fixed N, N itself).
    Index horizon;
    /// Terminal set ‖x_N − x_ref,N‖∞ ≤ r_N (0: x_N = x_ref,N; ∞: none).
    Scalar terminal_radius = infinity();

   private:
    static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }
    static Scalar infinity() { return std::numeric_limits<Scalar>::infinity(); }
    template <class V>
    static V sized(Index size) {
      return V(V::SizeAtCompileTime == Dynamic ? size : Index(V::SizeAtCompileTime));
    }
  };

  /// Checks the bounds and sizes the controller; every stage starts as x_{k+1} = x_k with
  /// Q_k = R_k = Qf = I and zero references, and the QP is set up once for it (so that a step
  /// allocates nothing). `InvalidInput`: a size or the horizon (the message names it), NaN or
  /// crossed bounds, r_N < 0 or NaN.
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    const Index nx = p.x_min.size(), nu = p.u_min.size();
    if (N != Dynamic && p.horizon != N) return {Status::InvalidInput, "the horizon must be N"};
    if (p.horizon < 1) return {Status::InvalidInput, "the horizon must be at least 1"};
    if (nx < 1 || nu < 1 || p.x_max.size() != nx || p.u_max.size() != nu)
      return {Status::InvalidInput, "u_min, u_max and x_min, x_max must have nu and nx entries"};
    if (const Outcome u =
            detail::check_bounds<Scalar>(const_vector_view(p.u_min), const_vector_view(p.u_max),
                                         "u_min, u_max: a bound is NaN or crossed");
        !u.ok())
      return u;
    if (const Outcome x =
            detail::check_bounds<Scalar>(const_vector_view(p.x_min), const_vector_view(p.x_max),
                                         "x_min, x_max: a bound is NaN or crossed");
        !x.ok())
      return x;
    if (!(p.terminal_radius >= Scalar(0))) return {Status::InvalidInput, "r_N is negative or NaN"};
    problem_ = p;
    resize(nx, nu, p.horizon);
    for (Index k = 0; k < horizon_; ++k) {
      A_.middleCols(k * nx_, nx_).setIdentity();
      Q_.middleCols(k * nx_, nx_).setIdentity();
      R_.middleCols(k * nu_, nu_).setIdentity();
    }
    B_.setZero(), c_.setZero(), x_ref_.setZero(), u_ref_.setZero();
    Qf_.setIdentity();
    // One QP setup at the default stages sizes the solver's workspace.
    x_.setZero();
    condense();
    if (const Outcome qp = qp_.setup(H_, C_); !qp.ok()) return qp;
    ready_ = true;
    return {};
  }

  /// Sets stage k (0 ≤ k < N): the model x_{k+1} = A x_k + B u_k + c, the weights Q (on x_k;
  /// at k = 0 it only changes the reported cost, x_0 being measured) and R (on u_k), and the
  /// references x_ref,k and u_ref,k. Any Eigen expressions; allocates nothing. `InvalidInput`:
  /// setup missing, k out of range, a wrong size, a non-finite value, Q or R not symmetric.
  /// Convexity (R_k ≻ 0, Q_k ⪰ 0) is checked by the QP's factorization at `solve`.
  template <class DA, class DB, class DC, class DQ, class DR, class DXR, class DUR>
  Outcome set_stage(Index k, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                    const Eigen::MatrixBase<DC>& c, const Eigen::MatrixBase<DQ>& Q,
                    const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DXR>& x_ref,
                    const Eigen::MatrixBase<DUR>& u_ref) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (k < 0 || k >= horizon_) return {Status::InvalidInput, "the stage must be in 0 … N−1"};
    if (A.rows() != nx_ || A.cols() != nx_ || B.rows() != nx_ || B.cols() != nu_ ||
        c.size() != nx_ || Q.rows() != nx_ || Q.cols() != nx_ || R.rows() != nu_ ||
        R.cols() != nu_ || x_ref.size() != nx_ || u_ref.size() != nu_)
      return {Status::InvalidInput,
              "A must be nx by nx, B nx by nu, c nx, Q nx by nx, R nu by nu, x_ref nx, u_ref nu"};
    if (!all_finite(A, B, c, Q, R, x_ref, u_ref))
      return {Status::InvalidInput, "a stage matrix or reference is not finite"};
    if (!is_symmetric(Q) || !is_symmetric(R))
      return {Status::InvalidInput, "Q and R must be symmetric"};
    A_.middleCols(k * nx_, nx_) = A;
    B_.middleCols(k * nu_, nu_) = B;
    c_.col(k) = c;
    Q_.middleCols(k * nx_, nx_) = Q;
    R_.middleCols(k * nu_, nu_) = R;
    x_ref_.col(k) = x_ref;
    u_ref_.col(k) = u_ref;
    return {};
  }

  /// Sets the terminal weight Qf ⪰ 0 and reference x_ref,N: ½ (x_N − x_ref,N)ᵀQf(x_N − x_ref,N),
  /// and the centre of the terminal set. `InvalidInput` as `set_stage`.
  template <class DQ, class DX>
  Outcome set_terminal(const Eigen::MatrixBase<DQ>& Qf, const Eigen::MatrixBase<DX>& x_ref) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (Qf.rows() != nx_ || Qf.cols() != nx_ || x_ref.size() != nx_)
      return {Status::InvalidInput, "Qf must be nx by nx and x_ref nx"};
    if (!all_finite(Qf, x_ref)) return {Status::InvalidInput, "Qf or x_ref is not finite"};
    if (!is_symmetric(Qf)) return {Status::InvalidInput, "Qf must be symmetric"};
    Qf_ = Qf;
    x_ref_.col(horizon_) = x_ref;
    return {};
  }

  /// Moves stages 1 … N−1 (and the references 1 … N) one stage earlier for the next step; the
  /// last stage keeps its data, for the caller to overwrite with the one that enters the
  /// horizon.
  void shift_stages() {
    for (Index k = 0; k + 1 < horizon_; ++k) {
      A_.middleCols(k * nx_, nx_) = A_.middleCols((k + 1) * nx_, nx_);
      B_.middleCols(k * nu_, nu_) = B_.middleCols((k + 1) * nu_, nu_);
      Q_.middleCols(k * nx_, nx_) = Q_.middleCols((k + 1) * nx_, nx_);
      R_.middleCols(k * nu_, nu_) = R_.middleCols((k + 1) * nu_, nu_);
      c_.col(k) = c_.col(k + 1);
      u_ref_.col(k) = u_ref_.col(k + 1);
    }
    for (Index k = 0; k < horizon_; ++k)
      x_ref_.col(k) = x_ref_.col(k + 1);
  }

  /// One step from the measured state x (any Eigen expression of Nx entries): condenses the
  /// current stages, factors the QP and solves it (warm-started as `start()` says), and updates
  /// `plan()`. Statuses: `Ok`; `NotConvex` when the condensed Hessian is not positive definite
  /// (an R_k not positive definite, a Q_k indefinite); `Infeasible`, `MaxIterations`,
  /// `TimeLimit`, `NumericalFailure` from the QP, or when the predicted states or the cost
  /// overflow or break a hard constraint beyond √ε of its scale (the QP's tolerance and rounding);
  /// `InvalidInput` when setup is missing or x is not finite or of another size. On failure
  /// `plan()` is the fall-back (`plan().fallback`): the previous plan shifted by one stage, or
  /// before any plan the reference inputs clamped to the input box, re-predicted from x with the
  /// current stages.
  template <class DX>
  Outcome solve(const Eigen::MatrixBase<DX>& x) {
    static_assert(DX::SizeAtCompileTime == Dynamic || Nx == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    if (!ready_) return fall_back(false, Status::InvalidInput, "setup has not succeeded", 0);
    if (x.size() != nx_) return fall_back(false, Status::InvalidInput, "x must have Nx entries", 0);
    if (!all_finite(x)) return fall_back(false, Status::InvalidInput, "x is not finite", 0);
    x_ = x;
    return solve_state();
  }

  /// The policy form: `solve(x)` with the stages as they are, then u_0 of `plan()` (the
  /// fall-back's when the step failed). t is ignored: the caller moves the stages.
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    solve(x);
    return plan_.u0();
  }

  /// The last plan.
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
  void resize(Index nx, Index nu, Index horizon) {
    nx_ = nx, nu_ = nu, horizon_ = horizon;
    const Index nz = horizon * nu, nc = (horizon + 1) * nx;
    A_.resize(nx, horizon * nx), B_.resize(nx, nz), c_.resize(nx, horizon);
    Q_.resize(nx, horizon * nx), R_.resize(nu, nz), Qf_.resize(nx, nx);
    x_ref_.resize(nx, horizon + 1), u_ref_.resize(nu, horizon), hold_.resize(nu, horizon);
    H_.resize(nz, nz), C_.resize(nc, nz), gamma_.resize(horizon * nx, nz);
    weighted_.resize(horizon * nx, nz), free_.resize(nx, horizon + 1), work_.resize(nx, 2);
    g_.resize(nz), zl_.resize(nz), zu_.resize(nz), l_.resize(nc), u_.resize(nc);
    ws_.resize(nz + nc), x_.resize(nx);
    plan_.inputs.setZero(nu, horizon), plan_.states.setZero(nx, horizon + 1);
    dx_.resize(nx), qx_.resize(nx), du_.resize(nu), ru_.resize(nu);
  }

  detail::TimeVaryingBounds<Scalar> bounds() const {
    return {const_vector_view(problem_.u_min), const_vector_view(problem_.u_max),
            const_vector_view(problem_.x_min), const_vector_view(problem_.x_max),
            problem_.terminal_radius};
  }

  void condense() {
    const detail::TimeVaryingStages<Scalar> stages{
        const_view(A_), const_view(B_),  const_view(c_),     const_view(Q_),
        const_view(R_), const_view(Qf_), const_view(x_ref_), const_view(u_ref_)};
    detail::TimeVaryingQp<Scalar> qp{
        dynamic_view(H_),         dynamic_view(C_),        dynamic_vector_view(g_),
        dynamic_vector_view(l_),  dynamic_vector_view(u_), dynamic_vector_view(zl_),
        dynamic_vector_view(zu_), dynamic_view(gamma_),    dynamic_view(weighted_),
        dynamic_view(free_),      dynamic_view(work_)};
    detail::condense_time_varying_mpc<Scalar>(stages, bounds(), const_vector_view(x_), qp);
  }

  Outcome solve_state() {
    condense();
    const bool warm = start_ != MpcStart::Cold && has_plan_;
    if (warm) ws_ = qp_.working_set();  // setup clears it
    if (const Outcome qp = qp_.setup(H_, C_); !qp.ok())
      return fall_back(true, qp.status(), qp.message(), 0);
    if (warm) {
      if (start_ == MpcStart::Shifted) {
        const Index nc = l_.size();
        detail::shift_stage_block(ws_, 0, nx_, horizon_);
        detail::shift_stage_block(ws_, nc, nu_, horizon_);
      }
      qp_.set_working_set(ws_);
    }
    const Outcome out = qp_.solve(g_, l_, u_, zl_, zu_, warm ? QpStart::Warm : QpStart::Cold);
    if (!out.ok()) return fall_back(true, out.status(), out.message(), qp_.iterations());
    for (Index k = 0; k < horizon_; ++k)
      plan_.inputs.col(k) = qp_.z().template segment<Nu>(k * nu_, nu_);
    predict();
    if (!all_finite(plan_.states, plan_.cost)) {
      has_plan_ = false;
      return fall_back(true, Status::NumericalFailure, "the predicted states or the cost overflow",
                       qp_.iterations());
    }
    // The rows' terms are ‖C‖ ‖U‖ + ‖F‖, F the free response.
    const Scalar x_size = max_abs<Scalar>(const_view(x_));
    if (detail::rows_may_miss_states(
            norm_inf<Scalar>(const_view(C_)) * max_abs<Scalar>(const_view(qp_.z())) +
                max_abs<Scalar>(const_view(free_)),
            x_size, qp_.options().primal_tolerance) &&
        !detail::time_varying_plan_meets_state_constraints<Scalar>(
            bounds(), const_view(plan_.states), const_view(x_ref_))) {
      has_plan_ = false;
      return fall_back(true, Status::NumericalFailure,
                       "the predicted states break a hard constraint beyond the QP's rounding",
                       qp_.iterations());
    }
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // The states from x_ under the plan's inputs and the stages, and the ½-weighted cost J of the
  // file comment.
  void predict() {
    Scratch<StateVector> dx = scratch(dx_), qx = scratch(qx_);
    Scratch<InputVector> du = scratch(du_), ru = scratch(ru_);
    plan_.states.col(0) = x_;
    Scalar cost = Scalar(0);
    for (Index k = 0; k < horizon_; ++k) {
      auto next = plan_.states.col(k + 1);
      next.noalias() = A_.middleCols(k * nx_, nx_) * plan_.states.col(k);
      next.noalias() += B_.middleCols(k * nu_, nu_) * plan_.inputs.col(k);
      next += c_.col(k);
      dx = plan_.states.col(k) - x_ref_.col(k);
      du = plan_.inputs.col(k) - u_ref_.col(k);
      qx.noalias() = Q_.middleCols(k * nx_, nx_) * dx;
      ru.noalias() = R_.middleCols(k * nu_, nu_) * du;
      cost += dx.dot(qx) + du.dot(ru);
    }
    dx = plan_.states.col(horizon_) - x_ref_.col(horizon_);
    qx.noalias() = Qf_ * dx;
    plan_.cost = Scalar(0.5) * (cost + dx.dot(qx));
  }

  // The fall-back plan after a failed step (see `solve`), re-predicted from x_ when
  // `predictable` (x_ holds the measured state); returns the failure.
  Outcome fall_back(bool predictable, Status status, const char* message, Index iterations) {
    if (ready_) {
      detail::clamp_stages(hold_, u_ref_, problem_.u_min, problem_.u_max);
      detail::fall_back_inputs(plan_, has_plan_, hold_, iterations);
      if (predictable) predict();
    } else {
      plan_.iterations = iterations;
      plan_.fallback = true;
    }
    return {status, message};
  }

  static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }
  static constexpr int Nk = size_product(N, Nx);  // rows of the stacked states x_1 … x_N

  Problem problem_{};
  Qp qp_;
  Index nx_ = fixed(Nx), nu_ = fixed(Nu), horizon_ = fixed(N);
  StorageMatrix<Scalar, Nx, Nk> A_, Q_;
  StorageMatrix<Scalar, Nx, Nz> B_;
  StorageMatrix<Scalar, Nu, Nz> R_;
  StorageMatrix<Scalar, Nx, N> c_;
  StorageMatrix<Scalar, Nx, Nx> Qf_;
  typename Plan::StateMatrix x_ref_, free_;
  typename Plan::InputMatrix u_ref_, hold_;
  typename Qp::HessianMatrix H_;
  typename Qp::ConstraintMatrix C_;
  StorageMatrix<Scalar, Nk, Nz> gamma_, weighted_;
  StorageMatrix<Scalar, Nx, 2> work_;
  typename Qp::PrimalVector g_, zl_, zu_;
  typename Qp::ConstraintVector l_, u_;
  typename Qp::WorkingSet ws_;
  StateVector x_;
  Plan plan_{};
  StateVector dx_, qx_;  // workspace of the prediction (run-time sizes)
  InputVector du_, ru_;
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
