#pragma once
/// \file
/// The time-varying affine tracking policy that iLQR and DDP return (eq. 3.48):
/// u_t = ū_t − K_t (x − x̄_t), with the feedforward step already folded into ū.

#include <Eigen/StdVector>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// u = clamp(ū_i − K_i (x − x̄_i), lower, upper) with i = ⌊t / dt⌋ the stage of sample time t
/// (clamped to 0..N−1, so after the horizon the last stage's law is held). A policy in the sense
/// of `simulate`; evaluating it allocates nothing with fixed sizes.
template <typename Scalar, int Nx, int Nu>
class AffineTrajectoryPolicy {
 public:
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;
  using GainMatrix = Matrix<Scalar, Nu, Nx>;
  using States = std::vector<StateVector, Eigen::aligned_allocator<StateVector>>;
  using Inputs = std::vector<InputVector, Eigen::aligned_allocator<InputVector>>;
  using Gains = std::vector<GainMatrix, Eigen::aligned_allocator<GainMatrix>>;

  /// Nominal states x̄_0..x̄_N (at least the first N), inputs ū_0..ū_{N−1}, gains K_0..K_{N−1},
  /// sample time dt > 0 and input bounds (±∞ when there are none). Preconditions: N ≥ 1 and
  /// matching lengths.
  AffineTrajectoryPolicy(States x_bar, Inputs u_bar, Gains K, Scalar dt, InputVector lower,
                         InputVector upper)
      : x_bar_(std::move(x_bar)),
        u_bar_(std::move(u_bar)),
        K_(std::move(K)),
        dt_(dt),
        lower_(std::move(lower)),
        upper_(std::move(upper)) {}

  /// The closed-loop input at time t and state x (eq. 3.48).
  InputVector operator()(Scalar t, const StateVector& x) const {
    const std::size_t i = stage(t);
    InputVector u = u_bar_[i];
    u.noalias() -= K_[i] * (x - x_bar_[i]);
    return u.cwiseMax(lower_).cwiseMin(upper_);
  }

  /// The open-loop input ū_i of the stage containing t (the plan without feedback).
  const InputVector& nominal_input(Scalar t) const { return u_bar_[stage(t)]; }

  /// Stage index of sample time t.
  std::size_t stage(Scalar t) const {
    const Scalar s = std::floor(t / dt_ + Scalar(1e-6));
    if (!(s > Scalar(0))) return 0;
    const auto i = static_cast<std::size_t>(s);
    return i < u_bar_.size() ? i : u_bar_.size() - 1;
  }

  /// Number of stages N.
  Index horizon() const { return static_cast<Index>(u_bar_.size()); }

 private:
  States x_bar_;
  Inputs u_bar_;
  Gains K_;
  Scalar dt_;
  InputVector lower_;
  InputVector upper_;
};

}  // namespace ctrl
