#pragma once
/// \file
/// Closed-loop simulation of a continuous model under any policy u = policy(t, x): the input is
/// computed at the controller rate and held between samples (zero-order hold), and the plant is
/// integrated by RK4 sub-steps in between (the last box of the data flow model → linearize /
/// discretize → design → policy → simulate of docs/architecture.md).

#include <cmath>
#include <vector>

#include <Eigen/StdVector>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/model/integrate.hpp"
#include "ctrl/model/model.hpp"

namespace ctrl {

/// Times, states and applied inputs of a simulation. `x[k]` is the state at `t[k]`; `u[k]` is
/// the input held over [t[k], t[k+1]), so `u` has one entry fewer than `t` and `x`.
template <typename Scalar, int Nx, int Nu>
struct Trajectory {
  std::vector<Scalar> t;  ///< sample times t_k = k·dt_control [s]
  std::vector<Vector<Scalar, Nx>, Eigen::aligned_allocator<Vector<Scalar, Nx>>> x;  ///< x(t_k)
  std::vector<Vector<Scalar, Nu>, Eigen::aligned_allocator<Vector<Scalar, Nu>>> u;  ///< u_k
};

/// A disturbance hook that does nothing.
struct NoDisturbance {
  /// Leaves the state, the input and the added force unchanged.
  template <typename Scalar, class X, class U>
  void operator()(Index, Scalar, X&, U&, X&) const {}
};

/// Most samples one `simulate` call stores (t_final / dt_control): 10⁷, a 1 kHz loop for
/// about 2.8 hours. Beyond it the storage would run to gigabytes; split the run instead.
inline constexpr Index max_simulation_samples = 10'000'000;

/// Simulates ẋ = f(x, u) from x0 over [0, t_final] with the controller sampled every dt_control
/// and `substeps` RK4 steps of the plant per sample.
///
/// At each sample k (time t_k = k·dt_control) the policy gives u = policy(t_k, x_k); then the
/// disturbance hook `disturbance(k, t_k, x, u, w)` may change the state (a jump), the input as
/// applied (actuator noise), and set w, a constant added to ẋ over the sample (a force); w
/// starts at zero on every sample. The plant then integrates ẋ = f(x, u) + w.
///
/// Model satisfies the model concept of `ctrl/model/model.hpp` (checked at compile time); the
/// policy is any callable `u = policy(t, x)`, taken by forwarding reference so that a policy
/// with memory (a PID's integrator) carries its state from one sample to the next. x0 may be an
/// Eigen expression or a run-time-sized vector of Model::nx entries.
///
/// Storage for all samples is reserved before the first step, so with fixed sizes a step does
/// not allocate. Fails with `InvalidInput` when x0 has not nx entries or is not finite,
/// dt_control ≤ 0, t_final < 0, substeps < 1 or t_final / dt_control exceeds
/// `max_simulation_samples`; with `NumericalFailure` when the policy returns
/// a non-finite input or the state becomes non-finite, returning the trajectory up to the last
/// finite state.
template <class Model, class Policy, class DerivedX, class Disturbance = NoDisturbance>
auto simulate(const Model& model, Policy&& policy, const Eigen::MatrixBase<DerivedX>& x_initial,
              typename DerivedX::Scalar t_final, typename DerivedX::Scalar dt_control,
              Index substeps = 10, Disturbance&& disturbance = Disturbance{}) {
  static_assert(check_model<Model>());
  using Scalar = typename DerivedX::Scalar;
  constexpr int Nx = Model::nx;
  static_assert(
      DerivedX::RowsAtCompileTime == Dynamic || Nx == Dynamic || DerivedX::RowsAtCompileTime == Nx,
      "simulate: x0 must have the model's nx rows");
  using X = Vector<Scalar, Nx>;
  using U = std::decay_t<decltype(policy(Scalar(0), std::declval<const X&>()))>;
  using Traj = Trajectory<Scalar, Nx, U::RowsAtCompileTime>;
  Traj traj;
  if (Nx != Dynamic && x_initial.size() != Nx)
    return Result<Traj>(Status::InvalidInput, "x0 must have nx entries (the model's state count)");
  const X x0 = x_initial;
  if (!x0.allFinite()) return Result<Traj>(Status::InvalidInput, "x0 is not finite");
  if (!(dt_control > Scalar(0)) || !std::isfinite(dt_control))
    return Result<Traj>(Status::InvalidInput, "dt_control must be positive and finite");
  if (!(t_final >= Scalar(0)) || !std::isfinite(t_final))
    return Result<Traj>(Status::InvalidInput, "t_final must be non-negative and finite");
  if (substeps < 1) return Result<Traj>(Status::InvalidInput, "substeps must be at least 1");
  if (!(t_final / dt_control <= Scalar(max_simulation_samples)))
    return Result<Traj>(Status::InvalidInput,
                        "t_final / dt_control exceeds max_simulation_samples (10^7)");

  const auto samples = static_cast<std::size_t>(std::llround(t_final / dt_control));
  traj.t.reserve(samples + 1);
  traj.x.reserve(samples + 1);
  traj.u.reserve(samples);
  traj.t.push_back(Scalar(0));
  traj.x.push_back(x0);

  const Scalar h = dt_control / Scalar(substeps);
  X x = x0;
  X w = X::Zero(x0.size());
  for (std::size_t k = 0; k < samples; ++k) {
    const Scalar t = Scalar(k) * dt_control;
    U u = policy(t, x);
    w.setZero();
    disturbance(static_cast<Index>(k), t, x, u, w);
    if (!u.allFinite())
      return Result<Traj>(Status::NumericalFailure, "the policy returned a non-finite input",
                          std::move(traj));
    const auto plant = [&](const X& xs, const U& us) -> X { return model(xs, us) + w; };
    for (Index s = 0; s < substeps; ++s)
      x = rk4_step(plant, x, u, h);
    if (!x.allFinite())
      return Result<Traj>(Status::NumericalFailure, "the state became non-finite", std::move(traj));
    traj.u.push_back(u);
    traj.t.push_back(Scalar(k + 1) * dt_control);
    traj.x.push_back(x);
  }
  return Result<Traj>(std::move(traj));
}

}  // namespace ctrl
