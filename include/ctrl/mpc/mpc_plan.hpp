#pragma once
/// \file
/// What one MPC step leaves behind: the applied input u_0 (eq. 3.53), the predicted inputs and
/// states over the horizon, the cost and the QP's work. The status of the step is the `Outcome`
/// its `solve` returns.

#include <algorithm>
#include <cmath>
#include <limits>

#include <ctrl/core/status.hpp>
#include <ctrl/core/storage.hpp>
#include <ctrl/core/types.hpp>

namespace ctrl {

/// How an MPC step warm-starts its QP from the previous step.
enum class MpcStart {
  Cold,     ///< No warm start.
  Warm,     ///< The previous step's working set, as it was.
  Shifted,  ///< The previous working set moved one stage earlier (stage k+1 → k).
};

/// Plan of one MPC step over a horizon of N stages (any size may be `Dynamic`; the controller
/// sizes the plan at its setup).
template <typename Scalar, int Nx, int Nu, int N>
struct MpcPlan {
  /// The matrix of the predicted inputs.
  using InputMatrix = StorageMatrix<Scalar, Nu, N>;
  /// The matrix of the predicted states.
  using StateMatrix = StorageMatrix<Scalar, Nx, size_sum(N, 1)>;
  /// Predicted inputs u_0 … u_{N−1}, one per column.
  InputMatrix inputs = zero<InputMatrix>();
  /// Predicted states x_0 … x_N, one per column (x_0 the measured state).
  StateMatrix states = zero<StateMatrix>();
  /// Cost of the plan in the ½-weighted convention, without any slack penalty: half of the
  /// book's eq. 3.57 for `LinearMpc`, half of eq. 3.61 for `DeltaUMpc`.
  Scalar cost = Scalar(0);
  /// Working-set changes the QP made.
  Index iterations = 0;
  /// True when the QP failed and the plan is the previous plan shifted by one stage (its last
  /// input repeated; before any plan, the controller's documented hold input).
  bool fallback = false;

  /// The input to apply now (a view of the first column of `inputs`, so reading it allocates
  /// nothing with run-time sizes either).
  typename InputMatrix::ConstColXpr u0() const { return inputs.col(0); }

 private:
  // Zeros for a fixed-size matrix, empty for a run-time sized one.
  template <class M>
  static M zero() {
    return M::Zero(M::RowsAtCompileTime == Dynamic ? 0 : M::RowsAtCompileTime,
                   M::ColsAtCompileTime == Dynamic ? 0 : M::ColsAtCompileTime);
  }
};

namespace detail {

/// Moves the working-set entries of one stage-indexed block of a condensed MPC QP (`stages`
/// stages of `per_stage` entries starting at `first`) one stage earlier; the last stage starts
/// inactive. The shifted warm start of `LinearMpc` and `DeltaUMpc`.
template <class WorkingSet>
void shift_stage_block(WorkingSet& ws, Index first, Index per_stage, Index stages) {
  for (Index k = 0; k < stages; ++k)
    for (Index r = 0; r < per_stage; ++r)
      ws(first + k * per_stage + r) = k + 1 < stages ? ws(first + (k + 1) * per_stage + r) : 0;
}

/// The inputs of the fall-back plan of `LinearMpc` and `DeltaUMpc` after a failed step: the
/// previous plan shifted by one stage (its last input repeated) when there is one, otherwise
/// `hold`, an expression with one input per stage; marks the plan as a fall-back with the QP's
/// `iterations`. The caller then re-predicts the states and the cost.
template <class Plan, class Hold>
void fall_back_inputs(Plan& plan, bool has_plan, const Hold& hold, Index iterations) {
  const Index stages = plan.inputs.cols();
  if (has_plan) {
    for (Index k = 0; k + 1 < stages; ++k)
      plan.inputs.col(k) = plan.inputs.col(k + 1);
  } else {
    plan.inputs = hold;
  }
  plan.iterations = iterations;
  plan.fallback = true;
}

/// hold = u_ref clamped stage by stage to [u_min, u_max]: the fall-back inputs before any plan.
template <class Hold, class Reference, class Bound>
void clamp_stages(Hold& hold, const Reference& u_ref, const Bound& u_min, const Bound& u_max) {
  for (Index k = 0; k < hold.cols(); ++k)
    for (Index i = 0; i < hold.rows(); ++i)
      hold(i, k) = std::min(std::max(u_ref(i, k), u_min(i)), u_max(i));
}

/// Writes a reference into `stages` (one column per stage): a single column `r` is copied to
/// every stage, a matrix with as many columns as `stages` is copied as it is (the caller has
/// checked the sizes).
template <class Stages, class D>
void assign_stages(Stages& stages, const Eigen::MatrixBase<D>& r) {
  if constexpr (D::ColsAtCompileTime == 1) {
    stages.colwise() = r.col(0);
  } else if (r.cols() == 1) {
    stages.colwise() = r.col(0);
  } else {
    stages = r;
  }
}

/// Whether a plan's states may miss their hard constraints by more than √ε of the measured
/// state x (largest entry x_size), so that the MPC checks the plan before reporting `Ok`: the QP
/// meets each condensed row to its primal tolerance (and rounding of ε) of the row's terms, of
/// size `row_terms` (‖C‖ ‖z‖ plus the offsets' terms), which an unstable A with huge inputs makes
/// far larger than the states.
template <typename Scalar>
bool rows_may_miss_states(Scalar row_terms, Scalar x_size, Scalar primal_tolerance) {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  return (primal_tolerance + eps) * row_terms > std::sqrt(eps) * (Scalar(1) + x_size);
}

}  // namespace detail

}  // namespace ctrl
