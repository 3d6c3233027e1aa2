#pragma once
/// \file
/// What one MPC step leaves behind: the applied input u_0 (eq. 3.53), the predicted inputs and
/// states over the horizon, the cost and the QP's work. The status of the step is the `Outcome`
/// its `solve` returns.

#include <ctrl/core/status.hpp>
#include <ctrl/core/types.hpp>

namespace ctrl {

/// How an MPC step warm-starts its QP from the previous step.
enum class MpcStart {
  Cold,     ///< No warm start.
  Warm,     ///< The previous step's working set, as it was.
  Shifted,  ///< The previous working set moved one stage earlier (stage k+1 → k).
};

/// Plan of one MPC step over a horizon of N stages.
template <typename Scalar, int Nx, int Nu, int N>
struct MpcPlan {
  /// Predicted inputs u_0 … u_{N−1}, one per column.
  Matrix<Scalar, Nu, N> inputs = Matrix<Scalar, Nu, N>::Zero();
  /// Predicted states x_0 … x_N, one per column (x_0 the measured state).
  Matrix<Scalar, Nx, N + 1> states = Matrix<Scalar, Nx, N + 1>::Zero();
  /// Cost of the plan in the ½-weighted convention, without any slack penalty: half of the
  /// book's eq. 3.57 for `LinearMpc`, half of eq. 3.61 for `DeltaUMpc`.
  Scalar cost = Scalar(0);
  /// Working-set changes the QP made.
  Index iterations = 0;
  /// True when the QP failed and the plan is the previous plan shifted by one stage (its last
  /// input repeated; before any plan, the controller's documented hold input).
  bool fallback = false;

  /// The input to apply now.
  Vector<Scalar, Nu> u0() const { return inputs.col(0); }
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
/// `hold` at every stage; marks the plan as a fall-back with the QP's `iterations`. The caller
/// then re-predicts the states and the cost.
template <class Plan, class Input>
void fall_back_inputs(Plan& plan, bool has_plan, const Input& hold, Index iterations) {
  const Index stages = plan.inputs.cols();
  if (has_plan) {
    for (Index k = 0; k + 1 < stages; ++k)
      plan.inputs.col(k) = plan.inputs.col(k + 1);
  } else {
    for (Index k = 0; k < stages; ++k)
      plan.inputs.col(k) = hold;
  }
  plan.iterations = iterations;
  plan.fallback = true;
}

}  // namespace detail

}  // namespace ctrl
