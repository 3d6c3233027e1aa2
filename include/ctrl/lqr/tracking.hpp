#pragma once
/// \file
/// LQR tracking of a nominal trajectory (eqs. 3.34–3.38 and, for a nonlinear model, 3.41–3.44):
/// linearize the discrete-time model along the nominal (x̄_t, ū_t), solve the time-varying
/// LQR problem on the deviations δx = x − x̄, δu = u − ū with the Riccati engine, and apply
/// u = ū_t − K_t (x − x̄_t) − k_t as a policy that `simulate` runs.

#include <Eigen/StdVector>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/lqr/riccati_recursion.hpp"
#include "ctrl/model/linearize.hpp"

namespace ctrl {

/// Options of `tracking_lqr`.
struct TrackingOptions {
  /// How the Jacobians A_t, B_t of eq. 3.42 are computed.
  Differentiation differentiation = Differentiation::AutoDiff;
  /// When the nominal is not a trajectory of the model, the deviation dynamics are affine:
  /// δx_{t+1} = A_t δx_t + B_t δu_t + c_t with the defect c_t = f(x̄_t, ū_t) − x̄_{t+1}. With
  /// this flag the defects enter the recursion (eq. 3.28) and give a feedforward k_t that
  /// counteracts them; without it (the default, eq. 3.38 as in the book) they are ignored and
  /// k_t = 0.
  bool account_for_defects = false;
};

/// A time-varying tracking policy u = ū_t − K_t (x − x̄_t) − k_t over N stages of length dt
/// (eq. 3.38, with the feedforward k_t of eq. 3.30 when defects are accounted for). Calling it
/// at time t uses stage ⌊t/dt⌋, clamped to [0, N−1]; it allocates nothing with fixed sizes.
template <typename Scalar, int Nx, int Nu>
class TrackingLqr {
 public:
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;

  /// An empty policy (what a failed `tracking_lqr` hands back).
  TrackingLqr() : rec_(0) {}

  /// The policy of `tracking_lqr`, which calls it; see there for the preconditions and statuses.
  template <class F, class XA, class UA>
  static Result<TrackingLqr> design(const F& f, const std::vector<StateVector, XA>& x_bar,
                                    const std::vector<InputVector, UA>& u_bar, Scalar dt,
                                    const Matrix<Scalar, Nx, Nx>& Q,
                                    const Matrix<Scalar, Nu, Nu>& R,
                                    const Matrix<Scalar, Nx, Nx>& Qf, TrackingOptions options) {
    using Out = Result<TrackingLqr>;
    const auto N = static_cast<Index>(u_bar.size());
    if (N < 1 || x_bar.size() != u_bar.size() + 1)
      return Out(Status::InvalidInput, "the nominal needs N >= 1 inputs and N + 1 states");
    if (!(dt > Scalar(0)) || !std::isfinite(dt))
      return Out(Status::InvalidInput, "dt must be positive and finite");
    const Index nx = x_bar[0].size(), nu = u_bar[0].size();
    for (const auto& x : x_bar)
      if (x.size() != nx || !x.allFinite())
        return Out(Status::InvalidInput, "a nominal state is not finite or has the wrong size");
    for (const auto& u : u_bar)
      if (u.size() != nu || !u.allFinite())
        return Out(Status::InvalidInput, "a nominal input is not finite or has the wrong size");

    TrackingLqr policy(N, nx, nu, dt);
    policy.x_bar_.assign(x_bar.begin(), x_bar.end());
    policy.u_bar_.assign(u_bar.begin(), u_bar.end());
    auto stage = AffineQuadraticStage<Scalar, Nx, Nu>::zero(nx, nu);
    if (Q.rows() != nx || Q.cols() != nx || R.rows() != nu || R.cols() != nu)
      return Out(Status::InvalidInput, "Q or R has the wrong size");
    stage.Q = Q;
    stage.R = R;
    const auto stage_at = [&](Index t) -> const AffineQuadraticStage<Scalar, Nx, Nu>& {
      const auto i = static_cast<std::size_t>(t);
      const LinearModel<Scalar, Nx, Nu> J =
          linearize(f, x_bar[i], u_bar[i], options.differentiation);  // eq. 3.42
      stage.A = J.A;
      stage.B = J.B;
      if (options.account_for_defects) stage.c = f(x_bar[i], u_bar[i]) - x_bar[i + 1];
      return stage;
    };
    const Vector<Scalar, Nx> qf = Vector<Scalar, Nx>::Zero(nx);
    const Outcome out = policy.rec_.solve(stage_at, Qf, qf, Scalar(0));
    if (!out.ok()) return Out(out.status(), out.message());
    return Out(std::move(policy));
  }

  /// The input at time t from state x. Precondition: the policy came from a successful
  /// `tracking_lqr` (an empty policy has no stage).
  InputVector operator()(Scalar t, const StateVector& x) const {
    const Index i = stage(t);
    const auto s = static_cast<std::size_t>(i);
    InputVector u = u_bar_[s];
    u.noalias() -= rec_.K(i) * (x - x_bar_[s]);
    u -= rec_.k(i);
    return u;
  }

  /// The stage used at time t: ⌊t/dt⌋ (with a 1e-9 allowance so that t = k·dt computed in
  /// floating point maps to k), clamped to [0, N−1].
  Index stage(Scalar t) const {
    const Scalar position = std::floor(t / dt_ + Scalar(1e-9));
    const Index last = horizon() - 1;
    if (!(position > Scalar(0))) return 0;
    return position >= Scalar(last) ? last : static_cast<Index>(position);
  }

  /// Number of stages N.
  Index horizon() const { return rec_.horizon(); }
  /// Stage length.
  Scalar dt() const { return dt_; }
  /// The recursion holding K_t, k_t and the cost-to-go of the deviations.
  const RiccatiRecursion<Scalar, Nx, Nu>& recursion() const { return rec_; }
  /// Nominal state x̄_t, t = 0..N.
  const StateVector& nominal_state(Index t) const { return x_bar_[static_cast<std::size_t>(t)]; }
  /// Nominal input ū_t, t = 0..N−1.
  const InputVector& nominal_input(Index t) const { return u_bar_[static_cast<std::size_t>(t)]; }

 private:
  TrackingLqr(Index horizon, Index nx, Index nu, Scalar dt) : dt_(dt), rec_(horizon, nx, nu) {}

  Scalar dt_ = 1;
  RiccatiRecursion<Scalar, Nx, Nu> rec_;
  std::vector<StateVector, Eigen::aligned_allocator<StateVector>> x_bar_;
  std::vector<InputVector, Eigen::aligned_allocator<InputVector>> u_bar_;
};

/// Builds the tracking policy of eqs. 3.38 and 3.44 for the discrete-time model
/// x_{t+1} = f(x_t, u_t) (for instance `discretize(model, dt)`, or a linear map) along the
/// nominal states x̄_0..x̄_N and inputs ū_0..ū_{N−1}: A_t, B_t = linearize(f, x̄_t, ū_t), and
/// the gains minimize ½δx_Nᵀ Qf δx_N + Σ_t ½δx_tᵀQ δx_t + ½δu_tᵀR δu_t (eq. 3.35 in discrete
/// time) through the Riccati engine. dt is the stage length the policy uses to map a time to a
/// stage (the step of f).
///
/// Fails with `InvalidInput` when there is no stage, the nominal has not one state more than
/// inputs, dt ≤ 0, the nominal, Q, R or Qf is not finite or has the wrong size, or a Jacobian
/// is not finite; with `NotConvex` when R + BᵀP B is not positive definite at a stage;
/// with `NumericalFailure` on overflow.
template <class F, typename Scalar, int Nx, int Nu, class XA, class UA>
Result<TrackingLqr<Scalar, Nx, Nu>> tracking_lqr(
    const F& f, const std::vector<Vector<Scalar, Nx>, XA>& x_bar,
    const std::vector<Vector<Scalar, Nu>, UA>& u_bar, typename detail::NonDeduced<Scalar>::type dt,
    const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
    const Matrix<Scalar, Nx, Nx>& Qf, TrackingOptions options = {}) {
  return TrackingLqr<Scalar, Nx, Nu>::design(f, x_bar, u_bar, dt, Q, R, Qf, options);
}

}  // namespace ctrl
