#pragma once
/// \file
/// The general shape of a differentially flat system (section 3.1.2, eqs. 3.4–3.5) and the
/// flatness-based tracking controller built on it, so that any flat system plugs into the same
/// trajectory generation and feedback law.
///
/// A flat system is a type S with
///
///     static constexpr int nx, nu, nz, order;   // state, input, flat-output sizes; r + 1
///     template <class T> Matrix<T, nz, order> flat_outputs(const Vector<T, nx>& x) const;
///     template <class T> Vector<T, nx> state(const Matrix<T, nz, order>& z) const;
///     template <class T> FlatInput<T, nu> input(const Vector<T, nx>& x,
///                                              const Vector<T, nz>& w) const;
///
/// where the columns of z are the flat outputs and their derivatives up to order − 1 (all
/// outputs share one order: z^{(order)} = w is the linear system of eq. 3.5), `flat_outputs`
/// computes them from the state, `state` is the map β of eq. 3.4, and `input` gives the input u
/// for which z^{(order)} = w at state x (the map γ of eq. 3.4 written in terms of the state).
/// `ctrl::UnicycleFlatness` (unicycle.hpp) is the first instance.

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/flatness/polynomial.hpp"

namespace ctrl {

/// The input a flat system's `input` map returns, with `guarded` set when the map was
/// regularized near a singularity (for the unicycle, |v| below its minimum speed) instead of
/// being evaluated exactly.
template <typename T, int Nu>
struct FlatInput {
  Vector<T, Nu> u;
  bool guarded = false;
};

/// The state and input of a flat system along a flat-output reference (the open-loop
/// feedforward of the two-step design): x = β(z, …, z^{(order−1)}), u = γ at (x, z^{(order)}).
template <typename T, int Nx, int Nu>
struct FlatFeedforward {
  Vector<T, Nx> x;
  Vector<T, Nu> u;
  bool guarded = false;  ///< the input map was regularized (see `FlatInput`)
};

/// The state and input along a reference given as the Nz × (order+1) matrix of z, ż, …,
/// z^{(order)} at one instant. No failure status: singular points are reported by `guarded`.
template <class System, typename T>
FlatFeedforward<T, System::nx, System::nu> flat_feedforward(
    const System& system, const Matrix<T, System::nz, System::order + 1>& reference) {
  FlatFeedforward<T, System::nx, System::nu> ff;
  const Matrix<T, System::nz, System::order> z = reference.template leftCols<System::order>();
  ff.x = system.state(z);
  const FlatInput<T, System::nu> in =
      system.input(ff.x, Vector<T, System::nz>(reference.col(System::order)));
  ff.u = in.u;
  ff.guarded = in.guarded;
  return ff;
}

/// The polynomial flat-output trajectory of degree 2·order − 1 from state x0 at t = 0 to state
/// xf at t = tf: the flat outputs and their first order − 1 derivatives of both states are the
/// 2·order boundary conditions (exercise 5: a cubic through (x, y, ẋ, ẏ) at both ends).
/// InvalidInput when tf ≤ 0 or a state is not finite, and as `fit_polynomial`.
template <class System, typename T>
Result<PolynomialTrajectory<T, 2 * System::order, System::nz>> flat_trajectory_between(
    const System& system, const Vector<T, System::nx>& x0, const Vector<T, System::nx>& xf, T tf) {
  using R = Result<PolynomialTrajectory<T, 2 * System::order, System::nz>>;
  if (!std::isfinite(tf) || !(tf > 0)) return R(Status::InvalidInput, "tf must be positive");
  if (!x0.allFinite() || !xf.allFinite()) return R(Status::InvalidInput, "state not finite");
  const Matrix<T, System::nz, System::order> z0 = system.flat_outputs(x0);
  const Matrix<T, System::nz, System::order> zf = system.flat_outputs(xf);
  std::array<FlatBoundaryCondition<T, System::nz>, 2 * System::order> bc;
  for (int k = 0; k < System::order; ++k) {
    bc[static_cast<std::size_t>(2 * k)] = {T(0), k, z0.col(k)};
    bc[static_cast<std::size_t>(2 * k + 1)] = {tf, k, zf.col(k)};
  }
  return fit_polynomial<2 * System::order>(bc);
}

/// A reference callable t ↦ [z, ż, …, z^{(Order)}] (an Nz × (Order+1) matrix) made from a
/// polynomial trajectory, the shape `FlatTracker` expects for a system of that order.
template <int Order, typename T, int Nc, int Nz>
auto flat_reference(const PolynomialTrajectory<T, Nc, Nz>& poly) {
  return [poly](T t) { return poly.template derivatives<Order + 1>(t); };
}

/// Flatness-based tracking (section 3.1.2; eq. 3.7 for the unicycle): with the reference
/// z_d(t) and its derivatives, the virtual input
///
///     w = z_d^{(order)} + Σ_{j<order} K_j ∘ (z_d^{(j)} − z^{(j)})
///
/// (K_j the column j of the gain matrix, one gain per flat output) makes every output's error
/// obey e^{(order)} + Σ_j k_j e^{(j)} = 0; the input is u = system.input(x, w), clamped to
/// [u_min, u_max]. For order 2 any positive gains give exponential convergence; for higher
/// orders the gains must make each polynomial Hurwitz. The gains start at zero (pure
/// feedforward) and the limits at ±∞.
///
/// `Reference` is any callable `reference(t)` returning an Nz × (order+1) matrix (see
/// `flat_reference`). Nothing allocates with fixed sizes.
template <class System, class Reference, typename Scalar = double>
class FlatTracker {
 public:
  static constexpr int nx = System::nx;
  static constexpr int nu = System::nu;
  static constexpr int nz = System::nz;
  static constexpr int order = System::order;
  using State = Vector<Scalar, nx>;
  using Input = Vector<Scalar, nu>;
  using Gains = Matrix<Scalar, nz, order>;

  /// What one evaluation of the controller computed.
  struct Command {
    Input u = Input::Zero();                            ///< the input to apply (after the limits)
    Vector<Scalar, nz> w = Vector<Scalar, nz>::Zero();  ///< the virtual input
    bool guarded = false;    ///< the system's input map was regularized (a singular point)
    bool saturated = false;  ///< an input limit was active
  };

  FlatTracker(const System& system, const Reference& reference)
      : system_(system), reference_(reference) {}

  /// Sets the gains: column j multiplies the error in the j-th derivative (for order 2,
  /// column 0 is kp and column 1 is kd, per flat output). InvalidInput (nothing changed) when a
  /// gain is not finite.
  Outcome set_gains(const Gains& k) {
    if (!k.allFinite()) return Outcome(Status::InvalidInput, "gains must be finite");
    gains_ = k;
    return Outcome();
  }

  /// Sets elementwise input limits. InvalidInput (nothing changed) when an entry is NaN or
  /// u_min exceeds u_max somewhere.
  Outcome set_input_limits(const Input& u_min, const Input& u_max) {
    if (u_min.hasNaN() || u_max.hasNaN() || (u_min.array() > u_max.array()).any())
      return Outcome(Status::InvalidInput, "input limits must satisfy u_min <= u_max");
    u_min_ = u_min;
    u_max_ = u_max;
    return Outcome();
  }

  const Gains& gains() const noexcept { return gains_; }
  const System& system() const noexcept { return system_; }
  const Reference& reference() const noexcept { return reference_; }

  /// The controller at time t and state x. InvalidInput when t or x is not finite or the
  /// reference at t is not finite; NumericalFailure when the input map returns a non-finite
  /// input.
  Result<Command> command(Scalar t, const State& x) const {
    if (!std::isfinite(t) || !x.allFinite())
      return Result<Command>(Status::InvalidInput, "time or state is not finite");
    const Matrix<Scalar, nz, order + 1> ref = reference_(t);
    if (!ref.allFinite()) return Result<Command>(Status::InvalidInput, "reference not finite");
    const Matrix<Scalar, nz, order> z = system_.flat_outputs(x);
    Command cmd;
    cmd.w = ref.col(order);
    for (int j = 0; j < order; ++j)
      cmd.w += gains_.col(j).cwiseProduct(ref.col(j) - z.col(j));
    const FlatInput<Scalar, nu> in = system_.input(x, cmd.w);
    if (!in.u.allFinite())
      return Result<Command>(Status::NumericalFailure, "input map returned a non-finite input");
    cmd.u = in.u.cwiseMax(u_min_).cwiseMin(u_max_);
    cmd.guarded = in.guarded;
    cmd.saturated = (cmd.u.array() != in.u.array()).any();
    return Result<Command>(cmd);
  }

  /// The policy u = π(t, x) for `simulate`: the input of `command`, or a NaN input when
  /// `command` fails (so a simulation stops with NumericalFailure rather than run on).
  Input operator()(Scalar t, const State& x) const {
    const Result<Command> c = command(t, x);
    return c.ok() ? c.value().u : Input::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  }

 private:
  System system_;
  Reference reference_;
  Gains gains_ = Gains::Zero();
  Input u_min_ = Input::Constant(-std::numeric_limits<Scalar>::infinity());
  Input u_max_ = Input::Constant(std::numeric_limits<Scalar>::infinity());
};

/// A `FlatTracker` with its template arguments deduced.
template <typename Scalar = double, class System, class Reference>
FlatTracker<System, Reference, Scalar> make_flat_tracker(const System& system,
                                                         const Reference& reference) {
  return FlatTracker<System, Reference, Scalar>(system, reference);
}

}  // namespace ctrl
