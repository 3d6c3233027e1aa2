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
template <typename Scalar, int Nu>
struct FlatInput {
  Vector<Scalar, Nu> u;  ///< the input
  bool guarded = false;  ///< the map was regularized near a singular point
};

/// The state and input of a flat system along a flat-output reference (the open-loop
/// feedforward of the two-step design): x = β(z, …, z^{(order−1)}), u = γ at (x, z^{(order)}).
template <typename Scalar, int Nx, int Nu>
struct FlatFeedforward {
  Vector<Scalar, Nx> x;  ///< the state β along the reference
  Vector<Scalar, Nu> u;  ///< the input γ along the reference
  bool guarded = false;  ///< the input map was regularized (see `FlatInput`)
};

/// The state and input along a reference given as the Nz × (order+1) matrix of z, ż, …,
/// z^{(order)} at one instant (an Eigen expression is accepted). Cannot fail: singular points
/// are reported by `guarded`, and non-finite references give non-finite values.
template <class System, class Derived>
FlatFeedforward<typename Derived::Scalar, System::nx, System::nu> flat_feedforward(
    const System& system, const Eigen::MatrixBase<Derived>& reference) {
  using T = typename Derived::Scalar;
  static_assert(
      Derived::RowsAtCompileTime == System::nz && Derived::ColsAtCompileTime == System::order + 1,
      "flat_feedforward: the reference must be nz x (order + 1)");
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
/// x0 and xf may be Eigen expressions. InvalidInput when tf is not positive and finite or x0
/// or xf is not finite (the message names which), and as `fit_polynomial`.
template <class System, class DerivedX0, class DerivedXf>
Result<PolynomialTrajectory<typename DerivedX0::Scalar, 2 * System::order, System::nz>>
flat_trajectory_between(const System& system, const Eigen::MatrixBase<DerivedX0>& x0,
                        const Eigen::MatrixBase<DerivedXf>& xf, typename DerivedX0::Scalar tf) {
  using T = typename DerivedX0::Scalar;
  using R = Result<PolynomialTrajectory<T, 2 * System::order, System::nz>>;
  static_assert(
      DerivedX0::SizeAtCompileTime == System::nx && DerivedXf::SizeAtCompileTime == System::nx,
      "flat_trajectory_between: x0 and xf must have the system's nx entries");
  if (!std::isfinite(tf) || !(tf > 0)) return R(Status::InvalidInput, "tf must be positive");
  if (!x0.allFinite()) return R(Status::InvalidInput, "x0 is not finite");
  if (!xf.allFinite()) return R(Status::InvalidInput, "xf is not finite");
  const Matrix<T, System::nz, System::order> z0 = system.flat_outputs(Vector<T, System::nx>(x0));
  const Matrix<T, System::nz, System::order> zf = system.flat_outputs(Vector<T, System::nx>(xf));
  std::array<FlatBoundaryCondition<T, System::nz>, 2 * System::order> bc;
  for (Index k = 0; k < System::order; ++k) {
    bc[static_cast<std::size_t>(2 * k)] = {T(0), k, z0.col(k)};
    bc[static_cast<std::size_t>(2 * k + 1)] = {tf, k, zf.col(k)};
  }
  return fit_polynomial<2 * System::order>(bc);
}

/// A reference callable t ↦ [z, ż, …, z^{(Order)}] (an Nz × (Order+1) matrix) made from a
/// polynomial trajectory, the shape `FlatTracker` expects for a system of that order.
template <int Order, typename Scalar, int Nc, int Nz>
auto flat_reference(const PolynomialTrajectory<Scalar, Nc, Nz>& poly) {
  return [poly](Scalar t) { return poly.template derivatives<Order + 1>(t); };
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
///
/// Failure path: `command` returns the status (InvalidInput for a non-finite time, state or
/// reference; NumericalFailure when the input map returns a non-finite input). The policy call
/// `operator()` never returns a non-finite value: on failure it returns the fall-back input,
/// zero clamped to the input limits, so a caller who needs to know calls `command`.
template <typename Scalar, class System, class Reference>
class FlatTracker {
 public:
  static constexpr int nx = System::nx;        ///< state count of the system
  static constexpr int nu = System::nu;        ///< input count
  static constexpr int nz = System::nz;        ///< flat-output count
  static constexpr int order = System::order;  ///< order r + 1 of the flat outputs' chain
  using StateVector = Vector<Scalar, nx>;      ///< a state x
  using InputVector = Vector<Scalar, nu>;      ///< an input u
  /// The gains, nz × order: column j multiplies the error in the j-th derivative.
  using GainMatrix = Matrix<Scalar, nz, order>;

  /// What one evaluation of the controller computed.
  struct Command {
    InputVector u = InputVector::Zero();                ///< the input to apply (after the limits)
    Vector<Scalar, nz> w = Vector<Scalar, nz>::Zero();  ///< the virtual input
    bool guarded = false;    ///< the system's input map was regularized (a singular point)
    bool saturated = false;  ///< an input limit was active
  };

  /// The tracker of `reference` on `system`, with zero gains (pure feedforward) and no limits.
  FlatTracker(const System& system, const Reference& reference)
      : system_(system), reference_(reference) {}

  /// Sets the gains: column j multiplies the error in the j-th derivative (for order 2,
  /// column 0 is kp and column 1 is kd, per flat output). InvalidInput (nothing changed) when a
  /// gain is not finite.
  template <class Derived>
  Outcome set_gains(const Eigen::MatrixBase<Derived>& k) {
    static_assert(Derived::RowsAtCompileTime == nz && Derived::ColsAtCompileTime == order,
                  "FlatTracker::set_gains: k must be nz x order");
    if (!k.allFinite()) return Outcome(Status::InvalidInput, "k (the gains) must be finite");
    gains_ = k;
    return Outcome();
  }

  /// Sets elementwise input limits. InvalidInput (nothing changed) when an entry is NaN or
  /// u_min exceeds u_max somewhere.
  template <class DerivedMin, class DerivedMax>
  Outcome set_input_limits(const Eigen::MatrixBase<DerivedMin>& u_min,
                           const Eigen::MatrixBase<DerivedMax>& u_max) {
    static_assert(DerivedMin::SizeAtCompileTime == nu && DerivedMax::SizeAtCompileTime == nu,
                  "FlatTracker::set_input_limits: u_min and u_max must have nu entries");
    if (u_min.hasNaN()) return Outcome(Status::InvalidInput, "u_min has a NaN entry");
    if (u_max.hasNaN()) return Outcome(Status::InvalidInput, "u_max has a NaN entry");
    if ((u_min.array() > u_max.array()).any())
      return Outcome(Status::InvalidInput, "input limits must satisfy u_min <= u_max");
    u_min_ = u_min;
    u_max_ = u_max;
    return Outcome();
  }

  /// The gains.
  const GainMatrix& gains() const noexcept { return gains_; }
  /// The flat system.
  const System& system() const noexcept { return system_; }
  /// The reference callable.
  const Reference& reference() const noexcept { return reference_; }

  /// The controller at time t and state x. InvalidInput when t or x is not finite or the
  /// reference at t is not finite; NumericalFailure when the input map returns a non-finite
  /// input. On failure the value's input is the fall-back of `operator()`.
  template <class DerivedX>
  Result<Command> command(Scalar t, const Eigen::MatrixBase<DerivedX>& x_in) const {
    static_assert(DerivedX::SizeAtCompileTime == nx, "FlatTracker: x must have nx entries");
    const auto fail = [this](Status status, const char* message) {
      Command fallback;
      fallback.u = fallback_input();
      return Result<Command>(status, message, fallback);
    };
    if (!std::isfinite(t)) return fail(Status::InvalidInput, "t is not finite");
    if (!x_in.allFinite()) return fail(Status::InvalidInput, "x is not finite");
    const StateVector x = x_in;
    const Matrix<Scalar, nz, order + 1> ref = reference_(t);
    if (!ref.allFinite()) return fail(Status::InvalidInput, "the reference at t is not finite");
    const Matrix<Scalar, nz, order> z = system_.flat_outputs(x);
    Command cmd;
    cmd.w = ref.col(order);
    for (Index j = 0; j < order; ++j)
      cmd.w += gains_.col(j).cwiseProduct(ref.col(j) - z.col(j));
    const FlatInput<Scalar, nu> in = system_.input(x, cmd.w);
    if (!in.u.allFinite())
      return fail(Status::NumericalFailure, "the input map returned a non-finite input");
    cmd.u = in.u.cwiseMax(u_min_).cwiseMin(u_max_);
    cmd.guarded = in.guarded;
    cmd.saturated = (cmd.u.array() != in.u.array()).any();
    return Result<Command>(cmd);
  }

  /// The policy u = π(t, x) for `simulate`: the input of `command`, or on failure the finite
  /// fall-back input (zero clamped to the input limits); `command` reports the status.
  template <class DerivedX>
  InputVector operator()(Scalar t, const Eigen::MatrixBase<DerivedX>& x) const {
    return command(t, x).value().u;
  }

  /// The input the policy applies when `command` fails: zero clamped to the input limits.
  InputVector fallback_input() const {
    return InputVector::Zero().cwiseMax(u_min_).cwiseMin(u_max_);
  }

 private:
  System system_;
  Reference reference_;
  GainMatrix gains_ = GainMatrix::Zero();
  InputVector u_min_ = InputVector::Constant(-std::numeric_limits<Scalar>::infinity());
  InputVector u_max_ = InputVector::Constant(std::numeric_limits<Scalar>::infinity());
};

/// A `FlatTracker` with its template arguments deduced (Scalar defaults to double).
template <typename Scalar = double, class System, class Reference>
FlatTracker<Scalar, System, Reference> make_flat_tracker(const System& system,
                                                         const Reference& reference) {
  return FlatTracker<Scalar, System, Reference>(system, reference);
}

}  // namespace ctrl
