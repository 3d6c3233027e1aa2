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

#include <cmath>
#include <limits>
#include <type_traits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/storage.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/view_norms.hpp"
#include "ctrl/mpc/delta_u_mpc_qp.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/qp/dense_qp.hpp"

namespace ctrl {

/// Tracking MPC in increments δu for Nx states, Nu inputs, Ny outputs and horizon N, each fixed
/// or `Dynamic` (sizes from the `Problem`, storage allocated by `setup`); after `setup`, a step
/// allocates nothing (with run-time sizes, when the arguments are of the controller's vector
/// and `Reference` types). A policy with memory: `u = mpc(t, x)` tracks the reference of
/// `set_reference` from the input it applied last.
template <typename Scalar, int Nx, int Nu, int Ny, int N>
class DeltaUMpc {
 public:
  static_assert((Nx >= 1 || Nx == Dynamic) && (Nu >= 1 || Nu == Dynamic) &&
                    (Ny >= 1 || Ny == Dynamic) && (N >= 1 || N == Dynamic),
                "sizes are positive or Dynamic");
  /// QP variables: the stacked increments δU = (δu_0 … δu_{N−1}).
  static constexpr int Nz = size_product(N, Nu);
  /// QP rows: the input box on u_k, then the state box on x_{k+1}, stage by stage.
  static constexpr int Nc = size_product(N, size_sum(Nu, Nx));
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
  using Reference = StorageMatrix<Scalar, Ny, N>;

  /// Data of the problem (eq. 3.58 and the weights of eq. 3.61). Bounds may be ±∞; each pair
  /// must pass `detail::valid_bound_pair`. With fixed sizes the default constructor gives the
  /// defaults below; with a `Dynamic` size, construct it with the sizes.
  struct Problem {
    /// The defaults at the template's sizes (a `Dynamic` size starts empty, horizon 0).
    Problem() : Problem(fixed(Nx), fixed(Nu), fixed(Ny), fixed(N)) {}
    /// The defaults for nx states, nu inputs, ny outputs and a horizon of `stages` stages
    /// (sizes the template fixes are taken from it).
    Problem(Index nx, Index nu, Index ny, Index stages)
        : A(sized<SquareMatrix<Scalar, Nx>>(nx, nx).setIdentity()),
          B(sized<Matrix<Scalar, Nx, Nu>>(nx, nu).setZero()),
          C(sized<Matrix<Scalar, Ny, Nx>>(ny, nx).setZero()),
          Qy(sized<SquareMatrix<Scalar, Ny>>(ny, ny).setIdentity()),
          R(sized<SquareMatrix<Scalar, Nu>>(nu, nu).setIdentity()),
          u_min(sized<InputVector>(nu, 1).setConstant(-infinity())),
          u_max(sized<InputVector>(nu, 1).setConstant(infinity())),
          du_min(sized<InputVector>(nu, 1).setConstant(-infinity())),
          du_max(sized<InputVector>(nu, 1).setConstant(infinity())),
          x_min(sized<StateVector>(nx, 1).setConstant(-infinity())),
          x_max(sized<StateVector>(nx, 1).setConstant(infinity())),
          horizon(N == Dynamic ? stages : N) {}

    /// State matrix of x_{t+1} = A x_t + B u_t.
    SquareMatrix<Scalar, Nx> A;
    /// Input matrix.
    Matrix<Scalar, Nx, Nu> B;
    /// Output matrix of y_t = C x_t.
    Matrix<Scalar, Ny, Nx> C;
    /// Output weight Q_y ⪰ 0, symmetric.
    SquareMatrix<Scalar, Ny> Qy;
    /// Increment weight R ≻ 0, symmetric.
    SquareMatrix<Scalar, Nu> R;
    /// Lower input bound, u_min ≤ u_k.
    InputVector u_min;
    /// Upper input bound, u_k ≤ u_max.
    InputVector u_max;
    /// Lower increment bound, δu_min ≤ δu_k.
    InputVector du_min;
    /// Upper increment bound, δu_k ≤ δu_max.
    InputVector du_max;
    /// Lower state bound, x_min ≤ x_k (k = 1 … N).
    StateVector x_min;
    /// Upper state bound, x_k ≤ x_max.
    StateVector x_max;
    /// The horizon N (with a fixed N, N itself).
    Index horizon;

   private:
    static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }
    static Scalar infinity() { return std::numeric_limits<Scalar>::infinity(); }
    // A matrix of type M with the run-time sizes given where M has none.
    template <class M>
    static M sized(Index rows, Index cols) {
      return M(M::RowsAtCompileTime == Dynamic ? rows : Index(M::RowsAtCompileTime),
               M::ColsAtCompileTime == Dynamic ? cols : Index(M::ColsAtCompileTime));
    }
  };

  /// Checks and condenses the problem, sizes the controller's storage (the only allocations)
  /// and factors the QP Hessian once. The last input and the policy's reference are kept when
  /// their sizes still fit, and zero otherwise. `InvalidInput`: a wrong size or horizon (the
  /// message names it), non-finite matrices, asymmetric weights, NaN or crossed bounds (the
  /// message names the field). `NotConvex`: the Hessian 2(Γ_δᵀ C̄ᵀ Q̄_y C̄ Γ_δ + R̄) is not
  /// positive definite (R not positive definite).
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    const detail::DeltaUMpcShape shape{p.A.rows(), p.B.cols(), p.C.rows(), p.horizon};
    const detail::DeltaUMpcData<Scalar> data = data_of(p);
    if (N != Dynamic && p.horizon != N) return {Status::InvalidInput, "the horizon must be N"};
    if (const Outcome valid = detail::check_delta_u_mpc(shape, data); !valid.ok()) return valid;
    problem_ = p;
    resize(shape);
    // Condensing runs once, in run-time sized matrices (shared code for every size).
    Matrix<Scalar, Dynamic, Dynamic> H, C;
    detail::condense_delta_u_mpc<Scalar>(
        shape, data, H, C,
        {dynamic_view(g_ref_), dynamic_view(g_x_), dynamic_view(g_u_), dynamic_view(off_x_),
         dynamic_view(off_u_), dynamic_vector_view(l0_), dynamic_vector_view(u0_),
         dynamic_vector_view(zl_), dynamic_vector_view(zu_)});
    row_scale_ = norm_inf<Scalar>(const_view(C));
    state_offset_scale_ = norm_inf<Scalar>(const_view(off_x_));
    input_offset_scale_ = norm_inf<Scalar>(const_view(off_u_));
    const Outcome qp = qp_.setup(H, C);
    if (!qp.ok()) return qp;
    ready_ = true;
    return {};
  }

  /// One step from the measured state x and the last applied input u_prev = u(t−1), tracking
  /// the references r_1 … r_N (an Ny × N matrix, one column per stage) or the constant
  /// reference r_k = r (an Ny-vector); any Eigen expressions. Updates `plan()`. Statuses: `Ok`;
  /// `Infeasible`, `MaxIterations`, `TimeLimit`, `NumericalFailure` from the QP, or when the
  /// predicted states or the cost overflow, or when the plan breaks a box by more than √ε of its
  /// scale (the QP's tolerance and rounding of terms far larger than the bounds); `InvalidInput`
  /// when setup has not succeeded, a size is wrong or x, u_prev or the reference is not finite. On
  /// failure `plan()` is the fall-back (`plan().fallback`): the previous plan shifted by one stage,
  /// or before any plan (and after an overflow or a broken box) u_prev held at every stage,
  /// re-predicted from x.
  template <class DX, class DU, class DR>
  Outcome solve(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u_prev,
                const Eigen::MatrixBase<DR>& reference) {
    static_assert(DX::SizeAtCompileTime == Dynamic || Nx == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    static_assert(DU::SizeAtCompileTime == Dynamic || Nu == Dynamic || DU::SizeAtCompileTime == Nu,
                  "u_prev must have Nu entries");
    static_assert(DR::RowsAtCompileTime == Dynamic || Ny == Dynamic || DR::RowsAtCompileTime == Ny,
                  "the reference must have Ny rows");
    static_assert(DR::ColsAtCompileTime == Dynamic || DR::ColsAtCompileTime == 1 || N == Dynamic ||
                      DR::ColsAtCompileTime == N,
                  "the reference must have 1 or N columns");
    if (!ready_)
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput, "setup has not succeeded",
                       0);
    if (x.size() != nx_)
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput, "x must have Nx entries",
                       0);
    if (u_prev.size() != nu_)
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput,
                       "u_prev must have Nu entries", 0);
    if (reference.rows() != ny_ || (reference.cols() != 1 && reference.cols() != horizon_))
      return fall_back(nullptr, nullptr, nullptr, Status::InvalidInput,
                       "the reference must be an Ny-vector or Ny by N", 0);
    // Arguments of the controller's types are read in place, expressions evaluated into
    // temporaries.
    const StateVector& x_value = x.derived();
    const InputVector& u_value = u_prev.derived();
    if constexpr (std::is_same_v<DR, Reference>) {
      if (reference.cols() == horizon_) return solve_bound(x_value, u_value, reference.derived());
    }
    detail::assign_stages(reference_, reference);
    return solve_bound(x_value, u_value, reference_);
  }

  /// The policy form for `simulate`: `solve(x, last_input(), reference())`, then the input to
  /// apply, u_0 of `plan()` (the fall-back's when the step failed), which becomes the last
  /// input of the next call. t is ignored (LTI problem).
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    if (!ready_ || x.size() != nx_) {
      fall_back(nullptr, nullptr, nullptr, Status::InvalidInput,
                ready_ ? "x must have Nx entries" : "setup has not succeeded", 0);
    } else {
      solve_bound(x, last_input_, policy_reference_);
      last_input_ = plan_.u0();
    }
    return last_input_;
  }

  /// Sets the input the next `mpc(t, x)` takes as applied last (zero until set; `setup` keeps
  /// it when its size fits). `InvalidInput` when u does not have Nu entries (after setup, with
  /// a run-time Nu) or is not finite.
  template <class D>
  Outcome set_last_input(const Eigen::MatrixBase<D>& u) {
    if (u.size() != nu_ && !(Nu == Dynamic && !ready_))
      return {Status::InvalidInput, "u must have Nu entries"};
    if (!all_finite(u)) return {Status::InvalidInput, "u is not finite"};
    last_input_ = u;
    return {};
  }

  /// Sets the reference `mpc(t, x)` tracks: an Ny-vector (constant over the horizon) or an
  /// Ny × N matrix r_1 … r_N (zero until set; `setup` keeps it when its size fits).
  /// `InvalidInput` when setup has not succeeded (with a run-time size), r has another size or
  /// is not finite.
  template <class D>
  Outcome set_reference(const Eigen::MatrixBase<D>& r) {
    if (policy_reference_.size() == 0) return {Status::InvalidInput, "setup has not succeeded"};
    if (r.rows() != ny_ || (r.cols() != 1 && r.cols() != horizon_))
      return {Status::InvalidInput, "r must be an Ny-vector or Ny by N"};
    if (!all_finite(r)) return {Status::InvalidInput, "r is not finite"};
    detail::assign_stages(policy_reference_, r);
    return {};
  }

  /// The input `mpc(t, x)` takes as applied last.
  const InputVector& last_input() const { return last_input_; }
  /// The reference `mpc(t, x)` tracks, one column per stage.
  const Reference& reference() const { return policy_reference_; }
  /// The plan of the last step (the fall-back when it failed).
  const Plan& plan() const { return plan_; }
  /// How the next step warm-starts (default `Shifted`). `Cold` also turns on the QP's row-value
  /// updates, the others turn them off (as `LinearMpc::set_start`).
  void set_start(MpcStart start) {
    start_ = start;
    qp_.set_row_value_updates(start == MpcStart::Cold);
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
  // Eigen's fixed-size limit); the last input and the policy's reference are zeroed unless
  // they still fit.
  void resize(const detail::DeltaUMpcShape& shape) {
    nx_ = shape.nx, nu_ = shape.nu, ny_ = shape.ny, horizon_ = shape.horizon;
    const Index nz = shape.variables(), nc = shape.rows();
    g_ref_.resize(nz, horizon_ * ny_), g_x_.resize(nz, nx_), g_u_.resize(nz, nu_);
    off_x_.resize(nc, nx_), off_u_.resize(nc, nu_);
    g_.resize(nz), zl_.resize(nz), zu_.resize(nz);
    l0_.resize(nc), u0_.resize(nc), l_.resize(nc), u_.resize(nc), shift_.resize(nc);
    ref_.resize(horizon_ * ny_), reference_.resize(ny_, horizon_), ws_.resize(nz + nc);
    if (last_input_.size() != nu_) last_input_.setZero(nu_);
    if (policy_reference_.rows() != ny_ || policy_reference_.cols() != horizon_)
      policy_reference_.setZero(ny_, horizon_);
    plan_.inputs.setZero(nu_, horizon_), plan_.states.setZero(nx_, horizon_ + 1);
    input_.resize(nu_), du_.resize(nu_), ru_.resize(nu_), e_.resize(ny_), qe_.resize(ny_);
  }

  Outcome solve_bound(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    if (!all_finite(x, u_prev, reference))
      return fall_back(&x, &u_prev, &reference, Status::InvalidInput,
                       "x, u_prev or the reference is not finite", 0);
    for (Index k = 0; k < horizon_; ++k)
      ref_.template segment<Ny>(k * ny_, ny_) = reference.col(k);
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
    Scratch<InputVector> u = scratch(input_);
    u = u_prev;
    for (Index k = 0; k < horizon_; ++k) {
      u += qp_.z().template segment<Nu>(k * nu_, nu_);
      plan_.inputs.col(k) = u;
    }
    predict(x, u_prev, reference);
    if (!all_finite(plan_.states, plan_.cost)) {  // x or the reference near overflow
      has_plan_ = false;                          // the fall-back is u_prev held, not this plan
      return fall_back(&x, &u_prev, &reference, Status::NumericalFailure,
                       "the predicted states or the cost overflow", qp_.iterations());
    }
    // The rows' terms are ‖C‖ ‖δU‖ + ‖O_x‖ ‖x‖ + ‖O_u‖ ‖u₋₁‖. With B = (−4, 1.1e5), an unstable
    // A and u₋₁ = −4 they reach 1e8, and a plan met its rows while x_1 missed its bound of
    // 0.4375 by 7e-5.
    const Scalar x_size = max_abs<Scalar>(const_view(x));
    if (detail::rows_may_miss_states(row_scale_ * max_abs<Scalar>(const_view(qp_.z())) +
                                         state_offset_scale_ * x_size +
                                         input_offset_scale_ * max_abs<Scalar>(const_view(u_prev)),
                                     x_size, qp_.options().primal_tolerance) &&
        !detail::delta_u_plan_meets_boxes<Scalar>(data_of(problem_), const_view(plan_.states),
                                                  const_view(plan_.inputs))) {
      has_plan_ = false;
      return fall_back(&x, &u_prev, &reference, Status::NumericalFailure,
                       "the plan breaks a box beyond the QP's rounding", qp_.iterations());
    }
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // States from x under the plan's inputs, and the ½-weighted cost J (half of eq. 3.61, as in
  // the file comment).
  void predict(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    Scratch<InputVector> before = scratch(input_), du = scratch(du_), ru = scratch(ru_);
    Scratch<OutputVector> e = scratch(e_), qe = scratch(qe_);
    plan_.states.col(0) = x;
    Scalar cost = Scalar(0);
    before = u_prev;
    for (Index k = 0; k < horizon_; ++k) {
      du = plan_.inputs.col(k) - before;
      plan_.states.col(k + 1).noalias() = problem_.A * plan_.states.col(k);
      plan_.states.col(k + 1).noalias() += problem_.B * plan_.inputs.col(k);
      e.noalias() = problem_.C * plan_.states.col(k + 1);
      e -= reference.col(k);
      qe.noalias() = problem_.Qy * e;
      ru.noalias() = problem_.R * du;
      cost += e.dot(qe) + du.dot(ru);
      before = plan_.inputs.col(k);
    }
    plan_.cost = Scalar(0.5) * cost;
  }

  // The fall-back plan after a failed step (see `solve`), re-predicted when the arguments are
  // given and finite; returns the failure.
  Outcome fall_back(const StateVector* x, const InputVector* u_prev, const Reference* reference,
                    Status status, const char* message, Index iterations) {
    if (!ready_) {
      plan_.iterations = iterations;
      plan_.fallback = true;
    } else if (u_prev != nullptr) {
      detail::fall_back_inputs(plan_, has_plan_, u_prev->replicate(1, horizon_), iterations);
    } else {
      detail::fall_back_inputs(plan_, has_plan_, Plan::InputMatrix::Zero(nu_, horizon_),
                               iterations);
    }
    if (ready_ && x != nullptr && all_finite(*x, *u_prev, *reference))
      predict(*x, *u_prev, *reference);
    return {status, message};
  }

  static detail::DeltaUMpcData<Scalar> data_of(const Problem& p) {
    return {const_view(p.A),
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
  }

  void shift_working_set() {
    const Index nc = l0_.size();
    ws_ = qp_.working_set();
    detail::shift_stage_block(ws_, 0, nu_, horizon_);
    detail::shift_stage_block(ws_, horizon_ * nu_, nx_, horizon_);
    detail::shift_stage_block(ws_, nc, nu_, horizon_);
    qp_.set_working_set(ws_);
  }

  static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }

  Problem problem_{};
  Qp qp_;
  // Largest row 1-norms of the condensed rows C and of their offsets O_x, O_u.
  Scalar row_scale_ = Scalar(0), state_offset_scale_ = Scalar(0), input_offset_scale_ = Scalar(0);
  Index nx_ = fixed(Nx), nu_ = fixed(Nu), ny_ = fixed(Ny), horizon_ = fixed(N);
  StorageMatrix<Scalar, Nz, size_product(N, Ny)> g_ref_;
  StorageMatrix<Scalar, Nz, Nx> g_x_;
  StorageMatrix<Scalar, Nz, Nu> g_u_;
  StorageMatrix<Scalar, Nc, Nx> off_x_;
  StorageMatrix<Scalar, Nc, Nu> off_u_;
  typename Qp::PrimalVector g_, zl_, zu_;
  typename Qp::ConstraintVector l0_, u0_, l_, u_, shift_;
  StorageVector<Scalar, size_product(N, Ny)> ref_;
  Reference reference_;  // the reference of `solve` when it is not already a Reference
  InputVector last_input_ = InputVector::Zero(fixed(Nu));
  Reference policy_reference_ = Reference::Zero(fixed(Ny), fixed(N));
  typename Qp::WorkingSet ws_;
  Plan plan_{};
  InputVector input_, du_, ru_;  // workspace of the plan and the cost (run-time sizes)
  OutputVector e_, qe_;
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
