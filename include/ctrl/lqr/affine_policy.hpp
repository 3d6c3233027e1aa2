#pragma once
/// \file
/// The time-varying affine policy u = ū_i − K_i (x − x̄_i) (eq. 3.2's feedforward plus feedback;
/// eqs. 3.30, 3.38 and 3.48), the one policy type that finite-horizon LQR, LQR tracking and
/// iLQR/DDP hand back. A feedforward correction k_i of eq. 3.30 is folded into ū_i.

#include <Eigen/StdVector>
#include <limits>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/stage_index.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// u = clamp(ū_i − K_i (x − x̄_i), lower, upper) over N stages of length dt, with
/// i = `stage_index(t, dt, N)` (so after the horizon the last stage's law is held). A policy in
/// the sense of `simulate`; evaluating it allocates nothing with fixed sizes.
template <typename Scalar, int Nx, int Nu>
class AffinePolicy {
 public:
  using StateVector = Vector<Scalar, Nx>;     ///< x
  using InputVector = Vector<Scalar, Nu>;     ///< u
  using GainMatrix = Matrix<Scalar, Nu, Nx>;  ///< K_i
  /// Nominal states x̄_i, one per stage.
  using States = std::vector<StateVector, Eigen::aligned_allocator<StateVector>>;
  /// Nominal inputs ū_i, one per stage.
  using Inputs = std::vector<InputVector, Eigen::aligned_allocator<InputVector>>;
  /// Feedback gains K_i, one per stage.
  using Gains = std::vector<GainMatrix, Eigen::aligned_allocator<GainMatrix>>;

  /// An empty policy (horizon 0), what a failed design hands back. Evaluating it is a
  /// precondition violation.
  AffinePolicy() = default;

  /// The policy with nominal states x̄_0..x̄_{N−1} (an extra x̄_N is accepted and ignored),
  /// inputs ū_0..ū_{N−1}, gains K_0..K_{N−1}, stage length dt and input bounds (±∞ where there
  /// are none).
  ///
  /// Fails with `InvalidInput` when N < 1, the lengths or sizes do not match, dt is not positive
  /// and finite, an entry of x̄, ū or K is not finite, or a lower bound exceeds its upper bound
  /// (or either is NaN).
  static Result<AffinePolicy> create(States x_bar, Inputs u_bar, Gains K, Scalar dt,
                                     const InputVector& lower, const InputVector& upper) {
    using Out = Result<AffinePolicy>;
    const std::size_t n = u_bar.size();
    if (n < 1 || K.size() != n || (x_bar.size() != n && x_bar.size() != n + 1))
      return Out(Status::InvalidInput,
                 "an affine policy needs N >= 1 inputs and gains and N or N + 1 states");
    if (!(dt > Scalar(0)) || !all_finite(dt))
      return Out(Status::InvalidInput, "dt must be positive and finite");
    const Index nx = x_bar[0].size(), nu = u_bar[0].size();
    if (lower.size() != nu || upper.size() != nu)
      return Out(Status::InvalidInput, "the input bounds must have one entry per input");
    if (!(lower.array() <= upper.array()).all())
      return Out(Status::InvalidInput, "a lower input bound exceeds its upper bound or is NaN");
    for (std::size_t i = 0; i < n; ++i) {
      if (x_bar[i].size() != nx || u_bar[i].size() != nu || K[i].rows() != nu || K[i].cols() != nx)
        return Out(Status::InvalidInput, "a nominal state, input or gain has the wrong size");
      if (!all_finite(x_bar[i], u_bar[i], K[i]))
        return Out(Status::InvalidInput, "a nominal state, input or gain is not finite");
    }
    AffinePolicy policy;
    policy.x_bar_ = std::move(x_bar);
    policy.x_bar_.resize(n);
    policy.u_bar_ = std::move(u_bar);
    policy.K_ = std::move(K);
    policy.dt_ = dt;
    policy.lower_ = lower;
    policy.upper_ = upper;
    return Out(std::move(policy));
  }

  /// The same without input bounds.
  static Result<AffinePolicy> create(States x_bar, Inputs u_bar, Gains K, Scalar dt) {
    const Index nu = Nu != Dynamic ? Index(Nu) : u_bar.empty() ? Index(0) : u_bar[0].size();
    const InputVector inf = InputVector::Constant(nu, std::numeric_limits<Scalar>::infinity());
    return create(std::move(x_bar), std::move(u_bar), std::move(K), dt, -inf, inf);
  }

  /// The input at time t from state x. Precondition: the policy is not empty.
  InputVector operator()(Scalar t, const StateVector& x) const {
    const auto i = static_cast<std::size_t>(stage(t));
    InputVector u = u_bar_[i];
    u.noalias() -= K_[i] * (x - x_bar_[i]);
    return u.cwiseMax(lower_).cwiseMin(upper_);
  }

  /// The stage whose law applies at time t (`stage_index`).
  Index stage(Scalar t) const { return stage_index(t, dt_, horizon()); }

  /// Number of stages N (0 for an empty policy).
  Index horizon() const { return static_cast<Index>(u_bar_.size()); }
  /// Stage length.
  Scalar dt() const { return dt_; }
  /// Nominal state x̄_i, i = 0..N−1.
  const StateVector& nominal_state(Index i) const { return x_bar_[static_cast<std::size_t>(i)]; }
  /// Nominal input ū_i, i = 0..N−1 (the open-loop plan, feedforward correction included).
  const InputVector& nominal_input(Index i) const { return u_bar_[static_cast<std::size_t>(i)]; }
  /// Feedback gain K_i, i = 0..N−1.
  const GainMatrix& gain(Index i) const { return K_[static_cast<std::size_t>(i)]; }
  /// Lower input bounds (−∞ where there is none).
  const InputVector& lower() const { return lower_; }
  /// Upper input bounds (+∞ where there is none).
  const InputVector& upper() const { return upper_; }

 private:
  States x_bar_;
  Inputs u_bar_;
  Gains K_;
  Scalar dt_ = Scalar(1);
  InputVector lower_;
  InputVector upper_;
};

}  // namespace ctrl
