#pragma once
/// \file
/// What one MPC step hands back: the applied input u_0 (eq. 3.53), the predicted inputs and
/// states over the horizon, the cost, and how the QP went.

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
  /// Cost of the plan without any slack penalty: eq. 3.57 for `LinearMpc`, eq. 3.61 for
  /// `DeltaUMpc`.
  Scalar cost = Scalar(0);
  /// Status of the QP: `Optimal`, or why it failed (then `fallback` is true).
  Status status = Status::InvalidInput;
  /// A short static message: "" on success.
  const char* message = "no step has run";
  /// Working-set changes the QP made.
  int iterations = 0;
  /// True when the QP failed and the plan is the previous plan shifted by one stage (its last
  /// input repeated; the first step falls back to the input nearest to zero in the box).
  bool fallback = false;

  /// The input to apply now.
  Vector<Scalar, Nu> u0() const { return inputs.col(0); }
};

namespace detail {

/// Moves the working-set entries of one stage-indexed block of a condensed MPC QP (`stages`
/// stages of `per_stage` entries starting at `first`) one stage earlier; the last stage starts
/// inactive. The shifted warm start of `LinearMpc` and `DeltaUMpc`.
template <class WorkingSet>
void shift_stage_block(WorkingSet& ws, int first, int per_stage, int stages) {
  for (int k = 0; k < stages; ++k)
    for (int r = 0; r < per_stage; ++r)
      ws(first + k * per_stage + r) = k + 1 < stages ? ws(first + (k + 1) * per_stage + r) : 0;
}

}  // namespace detail

}  // namespace ctrl
