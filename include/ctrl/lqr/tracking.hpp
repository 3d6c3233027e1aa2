#pragma once
/// \file
/// LQR tracking of a nominal trajectory (eqs. 3.34–3.38 and, for a nonlinear model, 3.41–3.44):
/// linearize the discrete-time model along the nominal (x̄_t, ū_t), solve the time-varying
/// LQR problem on the deviations δx = x − x̄, δu = u − ū with the Riccati engine, and return
/// u = ū_t − k_t − K_t (x − x̄_t) as an `AffinePolicy` that `simulate` runs.

#include <Eigen/StdVector>
#include <cmath>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/lqr/affine_policy.hpp"
#include "ctrl/lqr/riccati_recursion.hpp"
#include "ctrl/model/linearize.hpp"

namespace ctrl {

/// Options of `tracking_lqr`.
template <typename Scalar>
struct TrackingOptions {
  /// How the Jacobians A_t, B_t of eq. 3.42 are computed.
  Differentiation differentiation = Differentiation::AutoDiff;
  /// When the nominal is not a trajectory of the model, the deviation dynamics are affine:
  /// δx_{t+1} = A_t δx_t + B_t δu_t + c_t with the defect c_t = f(x̄_t, ū_t) − x̄_{t+1}. With
  /// this flag the defects enter the recursion (eq. 3.28) and give a feedforward k_t that
  /// counteracts them, folded into the policy's nominal input ū_t − k_t; without it (the
  /// default, eq. 3.38 as in the book) they are ignored and k_t = 0.
  bool account_for_defects = false;
};

namespace detail {

/// The checks of `tracking_lqr`'s nominal and weights that need no model, naming the argument;
/// null when they pass.
template <class XS, class US, class DQ, class DR, class DQf, typename Scalar>
const char* check_tracking_data(const XS& x_bar, const US& u_bar, Scalar dt,
                                const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                                const Eigen::MatrixBase<DQf>& Qf) {
  if (u_bar.empty() || x_bar.size() != u_bar.size() + 1)
    return "the nominal needs N >= 1 inputs u_bar and N + 1 states x_bar";
  if (!(dt > Scalar(0)) || !std::isfinite(dt)) return "dt must be positive and finite";
  const Index nx = x_bar[0].size(), nu = u_bar[0].size();
  for (const auto& x : x_bar)
    if (x.size() != nx || !all_finite(x))
      return "a nominal state x_bar[t] is not finite or has the wrong size";
  for (const auto& u : u_bar)
    if (u.size() != nu || !all_finite(u))
      return "a nominal input u_bar[t] is not finite or has the wrong size";
  if (Q.rows() != nx || Q.cols() != nx) return "Q must have nx rows and nx columns";
  if (R.rows() != nu || R.cols() != nu) return "R must have nu rows and nu columns";
  if (Qf.rows() != nx || Qf.cols() != nx) return "Qf must have nx rows and nx columns";
  return nullptr;
}

}  // namespace detail

/// The tracking policy of eqs. 3.38 and 3.44 for the discrete-time model x_{t+1} = f(x_t, u_t)
/// (for instance `discretize(model, dt)`, or a linear map) along the nominal states x̄_0..x̄_N
/// and inputs ū_0..ū_{N−1}: A_t, B_t = linearize(f, x̄_t, ū_t), and the gains minimize
/// ½δx_Nᵀ Qf δx_N + Σ_t ½δx_tᵀQ δx_t + ½δu_tᵀR δu_t (eq. 3.35 in discrete time, ½-weighted)
/// through the Riccati engine. The result is the `AffinePolicy` u = ū_t − k_t − K_t (x − x̄_t)
/// over N stages of length dt (the step of f), with the feedforward k_t (zero unless
/// `options.account_for_defects`) folded into its nominal input. Q, R and Qf may be any Eigen
/// expressions; Scalar, Nx and Nu are deduced from the nominal.
///
/// Fails with `InvalidInput` when there is no stage, the nominal has not one state more than
/// inputs, dt ≤ 0, the nominal, Q, R or Qf is not finite or has the wrong size (the message
/// names it), or a Jacobian is not finite; with `NotConvex` when R + BᵀP B is not positive
/// definite at a stage; with `NumericalFailure` on overflow.
template <typename Scalar, int Nx, int Nu, class F, class XA, class UA, class DQ, class DR,
          class DQf>
Result<AffinePolicy<Scalar, Nx, Nu>> tracking_lqr(
    const F& f, const std::vector<Vector<Scalar, Nx>, XA>& x_bar,
    const std::vector<Vector<Scalar, Nu>, UA>& u_bar, typename detail::NonDeduced<Scalar>::type dt,
    const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
    const Eigen::MatrixBase<DQf>& Qf,
    const TrackingOptions<typename detail::NonDeduced<Scalar>::type>& options = {}) {
  using Policy = AffinePolicy<Scalar, Nx, Nu>;
  using Out = Result<Policy>;
  if (const char* error = detail::check_tracking_data(x_bar, u_bar, dt, Q, R, Qf))
    return Out(Status::InvalidInput, error);
  const auto N = static_cast<Index>(u_bar.size());
  const Index nx = x_bar[0].size(), nu = u_bar[0].size();
  RiccatiRecursion<Scalar, Nx, Nu> rec(N, nx, nu);
  auto stage = AffineQuadraticStage<Scalar, Nx, Nu>::zero(nx, nu);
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
  const Matrix<Scalar, Nx, Nx> qf_matrix = Qf;
  const Vector<Scalar, Nx> qf = Vector<Scalar, Nx>::Zero(nx);
  if (const Outcome out = rec.solve(stage_at, qf_matrix, qf, Scalar(0)); !out.ok())
    return Out(out.status(), out.message());
  typename Policy::States xs(x_bar.begin(), x_bar.end());
  typename Policy::Inputs us(u_bar.begin(), u_bar.end());
  typename Policy::Gains K(static_cast<std::size_t>(N));
  for (Index t = 0; t < N; ++t) {
    const auto i = static_cast<std::size_t>(t);
    us[i] -= rec.k(t);
    K[i] = rec.K(t);
  }
  return Policy::create(std::move(xs), std::move(us), std::move(K), dt);
}

}  // namespace ctrl
