#pragma once
/// \file
/// MPC for tracking in the δu formulation (section 3.4.3, eqs. 3.58–3.61): for
/// x_{t+1} = A x_t + B u_t, y_t = C x_t, the decision variables are the input increments
/// δu_k = u_k − u_{k−1} (eq. 3.59), the inputs are rebuilt as u_k = u_{k−1} + δu_k (eq. 3.60) from
/// the last applied input u_{−1}, and each step solves
///
///     minimize  Σ_{k=1}^{N} (y_k − r_k)ᵀ Q_y (y_k − r_k) + Σ_{k=0}^{N−1} δu_kᵀ R δu_k
///     subject to u_min ≤ u_k ≤ u_max,  δu_min ≤ δu_k ≤ δu_max,  x_min ≤ x_k ≤ x_max (k = 1 … N).
///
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
/// after `setup`, a step allocates nothing.
template <typename Scalar, int Nx, int Nu, int Ny, int N>
class DeltaUMpc {
 public:
  static_assert(Nx >= 1 && Nu >= 1 && Ny >= 1 && N >= 1, "fixed positive sizes");
  /// QP variables: the stacked increments δU = (δu_0 … δu_{N−1}).
  static constexpr int Nz = N * Nu;
  /// QP rows: the input box on u_k, then the state box on x_{k+1}, stage by stage.
  static constexpr int Nc = N * Nu + N * Nx;
  using Qp = DenseQpSolver<Scalar, Nz, Nc>;
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;
  using OutputVector = Vector<Scalar, Ny>;
  /// References r_1 … r_N, one per column.
  using Reference = Matrix<Scalar, Ny, N>;

  /// Data of the problem (eq. 3.58 and the weights of eq. 3.61). Bounds may be ±∞.
  struct Problem {
    SquareMatrix<Scalar, Nx> A = SquareMatrix<Scalar, Nx>::Identity();
    Matrix<Scalar, Nx, Nu> B = Matrix<Scalar, Nx, Nu>::Zero();
    Matrix<Scalar, Ny, Nx> C = Matrix<Scalar, Ny, Nx>::Zero();
    /// Output weight Q_y ⪰ 0 and increment weight R ≻ 0, symmetric.
    SquareMatrix<Scalar, Ny> Qy = SquareMatrix<Scalar, Ny>::Identity();
    SquareMatrix<Scalar, Nu> R = SquareMatrix<Scalar, Nu>::Identity();
    InputVector u_min = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
    InputVector u_max = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
    InputVector du_min = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
    InputVector du_max = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
    StateVector x_min = StateVector::Constant(-std::numeric_limits<Scalar>::infinity());
    StateVector x_max = StateVector::Constant(std::numeric_limits<Scalar>::infinity());
  };

  /// Checks and condenses the problem and factors the QP Hessian once. `InvalidInput`:
  /// non-finite matrices, asymmetric weights, NaN or crossed bounds. `NotConvex`: the Hessian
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
    const Outcome qp = qp_.setup(typename Qp::MatrixZ(H), typename Qp::MatrixCZ(C));
    if (!qp.ok()) return qp;
    ready_ = true;
    return {};
  }

  /// One step from the measured state x and the last applied input u_prev = u(t−1), tracking
  /// the references r_1 … r_N. On failure the plan carries the QP status and the previous plan
  /// shifted by one stage (`fallback`), re-predicted from x. `InvalidInput` when setup has not
  /// succeeded or x, u_prev or the reference is not finite.
  const Plan& solve(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    if (!ready_ || !all_finite(x, u_prev, reference))
      return fall_back(x, u_prev, reference, Status::InvalidInput,
                       "setup has not succeeded or x, u_prev or r is not finite", 0);
    for (int k = 0; k < N; ++k)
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
      return fall_back(x, u_prev, reference, out.status(), out.message(), qp_.iterations());
    InputVector u = u_prev;
    for (int k = 0; k < N; ++k) {
      u += qp_.z().template segment<Nu>(k * Nu);
      plan_.inputs.col(k) = u;
    }
    predict(x, u_prev, reference);
    plan_.status = Status::Optimal;
    plan_.message = "";
    plan_.iterations = qp_.iterations();
    plan_.fallback = false;
    has_plan_ = true;
    return plan_;
  }

  /// The same with the constant reference r_k = r.
  const Plan& solve(const StateVector& x, const InputVector& u_prev, const OutputVector& r) {
    reference_.colwise() = r;
    return solve(x, u_prev, reference_);
  }

  const Plan& plan() const { return plan_; }
  /// How the next step warm-starts (default `Shifted`).
  void set_start(MpcStart start) { start_ = start; }
  Qp& qp() { return qp_; }
  const Qp& qp() const { return qp_; }
  const Problem& problem() const { return problem_; }

 private:
  // States from x under the plan's inputs, and the cost of eq. 3.61 (as in the file comment).
  void predict(const StateVector& x, const InputVector& u_prev, const Reference& reference) {
    plan_.states.col(0) = x;
    Scalar cost = Scalar(0);
    InputVector before = u_prev;
    for (int k = 0; k < N; ++k) {
      const InputVector uk = plan_.inputs.col(k), du = uk - before;
      plan_.states.col(k + 1).noalias() = problem_.A * plan_.states.col(k) + problem_.B * uk;
      const OutputVector e = problem_.C * plan_.states.col(k + 1) - reference.col(k);
      cost += e.dot(problem_.Qy * e) + du.dot(problem_.R * du);
      before = uk;
    }
    plan_.cost = cost;
  }

  const Plan& fall_back(const StateVector& x, const InputVector& u_prev, const Reference& reference,
                        Status status, const char* message, int iterations) {
    if (has_plan_) {
      for (int k = 0; k + 1 < N; ++k)
        plan_.inputs.col(k) = plan_.inputs.col(k + 1);
    } else {
      for (int k = 0; k < N; ++k)
        plan_.inputs.col(k) = u_prev;  // hold the last input
    }
    if (all_finite(x, u_prev, reference)) predict(x, u_prev, reference);
    plan_.status = status;
    plan_.message = message;
    plan_.iterations = iterations;
    plan_.fallback = true;
    return plan_;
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
  Reference reference_;
  typename Qp::WorkingSet ws_;
  Plan plan_{};
  MpcStart start_ = MpcStart::Shifted;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
