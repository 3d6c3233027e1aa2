#pragma once
/// \file
/// PID control (section 3.1.1, eq. 3.3): the continuous law u = kp e + ki ∫e + kd ė as a pure
/// function for analysis, and a sampled controller with the features a practical loop needs:
/// setpoint weights, a filtered derivative, output and rate limits with anti-windup, a
/// feedforward term, manual mode with bumpless transfer, bumpless gain changes, and a choice of
/// backward-Euler or Tustin discretization. `PidVector` runs `Channels` independent channels,
/// and `PidPolicy` makes either a policy u = policy(t, x) for `simulate`.
///
/// Sampled form (Åström and Murray, "Feedback Systems", ch. 10), at a sample with step h:
///
///     P = kp (b r − y)
///     I ← I + ki h e                          backward Euler, e = r − y
///     I ← I + ki h (e + e_prev) / 2           Tustin
///     D = (tf D_prev + kd Δ(c r − y)) / (tf + h)                     backward Euler
///     D = ((2 tf − h) D_prev + 2 kd Δ(c r − y)) / (2 tf + h)          Tustin
///     v = P + I + D + ff,   u = clamp(v, lo, hi)
///
/// where D discretizes kd s / (1 + tf s) acting on c r − y, and [lo, hi] is the output range
/// [u_min, u_max] narrowed by the rate limit to [u_prev − ρ h, u_prev + ρ h].

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// The continuous PID law of eq. 3.3, u = kp e + ki ∫e + kd ė, given the error, its integral
/// and its derivative. Templated on the scalar so that a closed loop built with it can be
/// differentiated by AutoDiff (Example 3.1.1). No preconditions; no failure.
template <typename Scalar, typename Gain>
Scalar pid_law(const Gain& kp, const Gain& ki, const Gain& kd, const Scalar& e,
               const Scalar& e_integral, const Scalar& e_derivative) {
  return Scalar(kp) * e + Scalar(ki) * e_integral + Scalar(kd) * e_derivative;
}

/// How the integrator is kept from winding up while the output is limited.
enum class AntiWindup {
  None,             ///< the integrator always integrates (windup on saturation)
  Clamping,         ///< conditional integration: no integration that drives the output further
                    ///< into the active limit
  BackCalculation,  ///< İ = ki e + (u − v)/tt: the integrator is pulled back by the excess
                    ///< of the unsaturated output v over the applied u, with time constant tt
                    ///< (only when ki ≠ 0)
};

/// How the integral and the filtered derivative are discretized at each sample.
enum class PidDiscretization {
  BackwardEuler,  ///< s ≈ (1 − z⁻¹)/h: always stable, the default
  Tustin,  ///< s ≈ (2/h)(1 − z⁻¹)/(1 + z⁻¹): trapezoidal, closer to the continuous law;
           ///< the derivative filter rings (pole (2tf − h)/(2tf + h) < 0) when tf < h/2
};

/// Parameters of a `Pid`. The defaults give a zero controller with no limits, derivative on
/// measurement (c = 0), clamping anti-windup and backward Euler.
template <typename Scalar>
struct PidParams {
  Scalar kp = 0;  ///< proportional gain
  Scalar ki = 0;  ///< integral gain (kp / Ti)
  Scalar kd = 0;  ///< derivative gain (kp Td)
  /// Setpoint weight of the proportional term: P = kp (b r − y).
  Scalar b = 1;
  /// Setpoint weight of the derivative term, which acts on c r − y: c = 0 is derivative on
  /// measurement (no derivative kick on a setpoint step), c = 1 derivative on error.
  Scalar c = 0;
  /// Time constant of the first-order derivative filter kd s / (1 + tf s); 0 means no filter.
  /// From the filter coefficient N: tf = Td / N = kd / (kp N), see `derivative_time_constant`.
  Scalar tf = 0;
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< lower output limit
  Scalar u_max = std::numeric_limits<Scalar>::infinity();   ///< upper output limit
  /// Largest |du/dt| of the output; infinity means no rate limit.
  Scalar rate_limit = std::numeric_limits<Scalar>::infinity();
  AntiWindup anti_windup = AntiWindup::Clamping;  ///< how the integrator is kept from winding up
  /// Tracking time constant of back-calculation (a common choice is √(Ti Td), or Ti for PI).
  Scalar tt = 1;
  /// How the integral and the filtered derivative are discretized.
  PidDiscretization discretization = PidDiscretization::BackwardEuler;
};

/// Derivative filter time constant from the filter coefficient N: tf = Td / N = kd / (kp N).
/// Returns InvalidInput unless kp > 0, kd ≥ 0 and N > 0, all finite.
template <typename Scalar>
Result<Scalar> derivative_time_constant(Scalar kp, Scalar kd, Scalar n) {
  if (!std::isfinite(kp) || !std::isfinite(kd) || !std::isfinite(n) || !(kp > 0) || !(kd >= 0) ||
      !(n > 0))
    return Result<Scalar>(Status::InvalidInput, "need finite kp > 0, kd >= 0 and N > 0");
  return Result<Scalar>(kd / (kp * n));
}

/// Checks a parameter set: every field finite except the limits (±infinity allowed), tf ≥ 0,
/// u_min ≤ u_max, rate_limit > 0, tt > 0 with back-calculation, and tf > 0 when Tustin is used
/// with kd ≠ 0 (its unfiltered derivative is marginally stable). Otherwise InvalidInput.
template <typename Scalar>
Outcome validate(const PidParams<Scalar>& p) {
  using std::isfinite;
  using std::isnan;
  if (!isfinite(p.kp) || !isfinite(p.ki) || !isfinite(p.kd) || !isfinite(p.b) || !isfinite(p.c) ||
      !isfinite(p.tf) || !isfinite(p.tt))
    return Outcome(Status::InvalidInput, "PID gains, weights and time constants must be finite");
  if (isnan(p.u_min) || isnan(p.u_max) || isnan(p.rate_limit))
    return Outcome(Status::InvalidInput, "PID limits must not be NaN");
  if (!(p.tf >= 0)) return Outcome(Status::InvalidInput, "derivative filter tf must be >= 0");
  if (!(p.u_min <= p.u_max)) return Outcome(Status::InvalidInput, "u_min must not exceed u_max");
  if (!(p.rate_limit > 0)) return Outcome(Status::InvalidInput, "rate_limit must be positive");
  if (p.anti_windup == AntiWindup::BackCalculation && !(p.tt > 0))
    return Outcome(Status::InvalidInput, "back-calculation needs a tracking time constant tt > 0");
  if (p.discretization == PidDiscretization::Tustin && p.kd != 0 && !(p.tf > 0))
    return Outcome(Status::InvalidInput, "Tustin with a derivative term needs a filter tf > 0");
  return Outcome();
}

/// A sampled single-input single-output PID controller (eq. 3.3), see the file comment for the
/// discrete equations. State: the integral I, the filtered derivative D, the previous error,
/// derivative input and output. Nothing allocates; nothing throws.
template <typename Scalar>
class Pid {
 public:
  /// A zero controller (all gains 0, no limits).
  Pid() = default;

  /// A controller with parameters p, or InvalidInput (see `validate`).
  static Result<Pid> create(const PidParams<Scalar>& p) {
    Pid pid;
    const Outcome o = pid.set_params(p);
    if (!o) return Result<Pid>(o.status(), o.message());
    return Result<Pid>(pid);
  }

  /// Replaces the parameters at run time without a bump: the integral absorbs the change of
  /// the proportional term at the last (r, y), and the stored derivative input is recomputed
  /// with the new c, so an update with unchanged r and y continues from the last output. The
  /// filtered derivative D keeps its value (a new kd applies to later changes). With ki = 0
  /// the absorbed change stays in I as a constant bias (a manual reset) until `reset`. Invalid
  /// parameters give InvalidInput and change nothing.
  Outcome set_params(const PidParams<Scalar>& p) {
    const Outcome o = validate(p);
    if (!o) return o;
    if (started_) {
      const Scalar p_old = params_.kp * (params_.b * r_prev_ - y_prev_);
      const Scalar p_new = p.kp * (p.b * r_prev_ - y_prev_);
      integral_ += p_old - p_new;
      yd_prev_ = p.c * r_prev_ - y_prev_;
    }
    params_ = p;
    return Outcome();
  }

  /// The current parameters.
  const PidParams<Scalar>& params() const noexcept { return params_; }

  /// One sample: the output for reference r, measurement y, time step dt since the previous
  /// sample (the first call treats the past as constant, so it has no derivative term), and
  /// feedforward ff added to the output before the limits. In manual mode the output is the
  /// manual value (clamped to [u_min, u_max]) and the integral tracks it, so switching back to
  /// automatic is bumpless. The rate limit applies from the second sample after construction
  /// or `reset` on; where it and [u_min, u_max] do not meet, the output limits win. InvalidInput
  /// when dt ≤ 0 or r, y, ff, dt is not finite, NumericalFailure when a term overflows (huge r,
  /// y, ff or gains); then the state is unchanged and the value is the previous output.
  Result<Scalar> update(Scalar r, Scalar y, Scalar dt, Scalar ff = Scalar(0)) {
    using std::isfinite;
    if (!isfinite(dt) || !(dt > 0))
      return Result<Scalar>(Status::InvalidInput, "dt must be positive and finite", u_prev_);
    if (!isfinite(r) || !isfinite(y) || !isfinite(ff))
      return Result<Scalar>(Status::InvalidInput, "r, y and ff must be finite", u_prev_);
    const PidParams<Scalar>& p = params_;
    const Scalar h = dt;
    const Scalar e = r - y;
    const Scalar yd = p.c * r - y;
    const Scalar e_prev = started_ ? e_prev_ : e;
    const Scalar yd_prev = started_ ? yd_prev_ : yd;
    const bool tustin = p.discretization == PidDiscretization::Tustin;

    // A zero gain contributes zero even when its signal overflows (0·∞ would be NaN), and the
    // Tustin average is taken half by half so that two large errors do not overflow.
    const auto gain_times = [](Scalar gain, Scalar signal) {
      return gain == Scalar(0) ? Scalar(0) : gain * signal;
    };
    const Scalar prop = gain_times(p.kp, p.b * r - y);
    const Scalar deriv =
        tustin ? ((Scalar(2) * p.tf - h) * d_ + Scalar(2) * gain_times(p.kd, yd - yd_prev)) /
                     (Scalar(2) * p.tf + h)
               : (p.tf * d_ + gain_times(p.kd, yd - yd_prev)) / (p.tf + h);
    const Scalar step =
        tustin ? gain_times(p.ki * h, e / Scalar(2) + e_prev / Scalar(2)) : gain_times(p.ki * h, e);
    const Scalar fixed = prop + deriv + ff;  // every term but the integral

    // The rate limit narrows [u_min, u_max] to [u_prev − ρh, u_prev + ρh]; when the two do not
    // meet (u_max lowered below the last output, say) the output limits win.
    Scalar lo = p.u_min, hi = p.u_max;
    if (started_ && std::isfinite(p.rate_limit)) {
      const Scalar du = p.rate_limit * h;
      lo = std::clamp(u_prev_ - du, p.u_min, p.u_max);
      hi = std::clamp(u_prev_ + du, p.u_min, p.u_max);
    }

    Scalar integral = integral_ + step;
    Scalar u;
    if (manual_) {
      u = std::clamp(u_manual_, p.u_min, p.u_max);
      integral = u - fixed;
    } else {
      const Scalar v = fixed + integral;
      switch (p.anti_windup) {
        case AntiWindup::None:
          break;
        case AntiWindup::Clamping:
          if ((v > hi && step > 0) || (v < lo && step < 0)) integral = integral_;
          break;
        case AntiWindup::BackCalculation: {
          // Implicit (backward Euler) back-calculation: I = I_try + (h/tt)(limit − fixed − I).
          // Without integral action there is nothing to unwind (and nothing would remove a
          // pulled-back I afterwards), so it is skipped.
          if (p.ki == 0) break;
          const Scalar g = h / p.tt;
          if (v > hi) integral = (integral + g * (hi - fixed)) / (Scalar(1) + g);
          if (v < lo) integral = (integral + g * (lo - fixed)) / (Scalar(1) + g);
          break;
        }
      }
      u = std::clamp(fixed + integral, lo, hi);
    }
    if (!all_finite(u, integral, deriv))
      return Result<Scalar>(Status::NumericalFailure,
                            "the PID terms overflowed (r, y, ff or the gains too large)", u_prev_);

    integral_ = integral;
    d_ = deriv;
    e_prev_ = e;
    yd_prev_ = yd;
    r_prev_ = r;
    y_prev_ = y;
    u_prev_ = u;
    started_ = true;
    return Result<Scalar>(u);
  }

  /// Enters manual mode with output u (InvalidInput for a non-finite u, nothing changed). While
  /// in manual mode, keep calling `update`: it returns u and makes the integral track it (with
  /// ki = 0 the tracked I is the bias the output continues from in automatic mode).
  Outcome set_manual(Scalar u) {
    if (!std::isfinite(u)) return Outcome(Status::InvalidInput, "manual output must be finite");
    manual_ = true;
    u_manual_ = u;
    return Outcome();
  }

  /// Returns to automatic mode; the next update continues from the last output.
  void set_automatic() noexcept { manual_ = false; }

  /// Whether the controller is in manual mode.
  bool is_manual() const noexcept { return manual_; }

  /// Clears the integral, the derivative filter, the sample history and the output to zero, and
  /// returns to automatic mode; parameters are kept.
  void reset() noexcept {
    integral_ = d_ = e_prev_ = yd_prev_ = r_prev_ = y_prev_ = u_prev_ = u_manual_ = Scalar(0);
    started_ = manual_ = false;
  }

  /// The integral term I (in output units, ki already applied).
  Scalar integral() const noexcept { return integral_; }
  /// The filtered derivative term D (in output units).
  Scalar derivative() const noexcept { return d_; }
  /// The last output (0 before the first update).
  Scalar output() const noexcept { return u_prev_; }

 private:
  PidParams<Scalar> params_{};
  Scalar integral_ = 0, d_ = 0, e_prev_ = 0, yd_prev_ = 0, r_prev_ = 0, y_prev_ = 0;
  Scalar u_prev_ = 0, u_manual_ = 0;
  bool started_ = false, manual_ = false;
};

/// `Channels` independent PID channels with per-channel parameters (limits included): channel i
/// sees r(i), y(i) and ff(i) and produces u(i). Fixed size; nothing allocates.
template <typename Scalar, int Channels>
class PidVector {
  static_assert(Channels > 0, "PidVector needs a fixed, positive number of channels");

 public:
  /// One scalar per channel (references, measurements, feedforwards, outputs).
  using ChannelVector = Vector<Scalar, Channels>;

  /// `Channels` zero channels.
  PidVector() = default;

  /// Sets the parameters of channel i bumplessly (see `Pid::set_params`); InvalidInput for an
  /// index outside [0, Channels) or invalid parameters.
  Outcome set_params(Index i, const PidParams<Scalar>& p) {
    if (i < 0 || i >= Channels)
      return Outcome(Status::InvalidInput, "i must be a channel index in [0, Channels)");
    return channels_[static_cast<std::size_t>(i)].set_params(p);
  }

  /// Sets the same parameters on every channel; InvalidInput (nothing changed) if invalid.
  Outcome set_params(const PidParams<Scalar>& p) {
    const Outcome o = validate(p);
    if (!o) return o;
    for (auto& ch : channels_)
      ch.set_params(p);
    return Outcome();
  }

  /// One sample of every channel; r, y and ff are vectors of `Channels` entries (Eigen
  /// expressions are accepted). InvalidInput when dt ≤ 0 or any entry of r, y, ff or dt is not
  /// finite; then no channel changes and the value is the previous output. NumericalFailure
  /// when a channel's terms overflow: that channel keeps its state and previous output, the
  /// others update.
  template <class DerivedR, class DerivedY>
  Result<ChannelVector> update(const Eigen::MatrixBase<DerivedR>& r,
                               const Eigen::MatrixBase<DerivedY>& y, Scalar dt) {
    return update(r, y, dt, ChannelVector::Zero());
  }

  /// One sample of every channel with feedforward ff; see the three-argument form.
  template <class DerivedR, class DerivedY, class DerivedF>
  Result<ChannelVector> update(const Eigen::MatrixBase<DerivedR>& r,
                               const Eigen::MatrixBase<DerivedY>& y, Scalar dt,
                               const Eigen::MatrixBase<DerivedF>& ff) {
    static_assert(DerivedR::SizeAtCompileTime == Channels &&
                      DerivedY::SizeAtCompileTime == Channels &&
                      DerivedF::SizeAtCompileTime == Channels,
                  "PidVector::update: r, y and ff must have Channels entries");
    if (!std::isfinite(dt) || !(dt > 0))
      return Result<ChannelVector>(Status::InvalidInput, "dt must be positive and finite",
                                   output());
    if (!r.allFinite() || !y.allFinite() || !ff.allFinite())
      return Result<ChannelVector>(Status::InvalidInput, "r, y and ff must be finite", output());
    ChannelVector u;
    Outcome failed;
    for (Index i = 0; i < Channels; ++i) {
      const Result<Scalar> ui =
          channels_[static_cast<std::size_t>(i)].update(r(i), y(i), dt, ff(i));
      if (!ui.ok()) failed = Outcome(ui.status(), ui.message());
      u(i) = ui.value();
    }
    if (!failed.ok()) return Result<ChannelVector>(failed.status(), failed.message(), u);
    return Result<ChannelVector>(u);
  }

  /// The last output of every channel.
  ChannelVector output() const {
    ChannelVector u;
    for (Index i = 0; i < Channels; ++i)
      u(i) = channels_[static_cast<std::size_t>(i)].output();
    return u;
  }

  /// Channel i, for its mode, state and parameters (precondition: 0 ≤ i < Channels).
  Pid<Scalar>& channel(Index i) { return channels_[static_cast<std::size_t>(i)]; }
  /// Channel i, read-only (precondition: 0 ≤ i < Channels).
  const Pid<Scalar>& channel(Index i) const { return channels_[static_cast<std::size_t>(i)]; }

  /// Resets every channel.
  void reset() noexcept {
    for (auto& ch : channels_)
      ch.reset();
  }

 private:
  std::array<Pid<Scalar>, Channels> channels_{};
};

namespace detail {
/// Scalar type and channel count of a PID controller.
template <class Controller>
struct PidTraits;
/// A single `Pid`: one channel.
template <typename S>
struct PidTraits<Pid<S>> {
  using Scalar = S;
  static constexpr int channels = 1;
};
/// A `PidVector`: its `Channels`.
template <typename S, int C>
struct PidTraits<PidVector<S, C>> {
  using Scalar = S;
  static constexpr int channels = C;
};
}  // namespace detail

/// A PID controller as a policy u = policy(t, x) for `simulate` (the conventions' policy
/// shape): at each call it updates the controller with the setpoint r(t), the measurement
/// y(x) and the fixed sample time given at construction, which must be the period at which the
/// policy is called (`simulate`'s dt_control).
///
/// `Controller` is `Pid<Scalar>` (r and y scalars, u a 1-vector) or
/// `PidVector<Scalar, Channels>` (r, y and u vectors of `Channels` entries). `Setpoint` is either
/// a constant (a scalar or a vector) or a callable r(t); `Measurement` is a callable y(x), for
/// instance `[](const auto& x) { return x(0); }`. The call operator is non-const (the
/// controller has memory); `simulate` takes the policy by reference, so the integrator carries
/// from one sample to the next. Nothing allocates with fixed sizes.
///
/// Failure path: `step` returns the status of the update (InvalidInput for a non-finite
/// setpoint or measurement, or a sample time that is not positive and finite) together with
/// the previous output; the call operator returns that finite previous output, so a caller who
/// needs the status calls `step`.
template <class Controller, class Setpoint, class Measurement>
class PidPolicy {
 public:
  /// The scalar of the controller.
  using Scalar = typename detail::PidTraits<Controller>::Scalar;
  /// The output u, one entry per channel.
  using InputVector = Vector<Scalar, detail::PidTraits<Controller>::channels>;

  /// The policy running `controller` on setpoint r, measurement y(x) and sample time h [s].
  PidPolicy(const Controller& controller, const Setpoint& setpoint, const Measurement& measurement,
            Scalar sample_time)
      : controller_(controller),
        setpoint_(setpoint),
        measurement_(measurement),
        sample_time_(sample_time) {}

  /// One sample at time t and state x: the controller's update with r(t), y(x) and the sample
  /// time. Fails as the controller's `update` (InvalidInput, the value is the previous output).
  template <class X>
  Result<InputVector> step(Scalar t, const X& x) {
    const auto r = setpoint_at(t);
    const auto u = controller_.update(r, measurement_(x), sample_time_);
    return Result<InputVector>(u.status(), u.message(), InputVector(u.value()));
  }

  /// The policy: the output of `step`, which on failure is the previous (finite) output.
  template <class X>
  InputVector operator()(Scalar t, const X& x) {
    return step(t, x).value();
  }

  /// The controller, for its state and parameters.
  Controller& controller() noexcept { return controller_; }
  /// The controller, read-only.
  const Controller& controller() const noexcept { return controller_; }
  /// The sample time h [s] passed to every update.
  Scalar sample_time() const noexcept { return sample_time_; }

 private:
  auto setpoint_at(Scalar t) const {
    if constexpr (std::is_invocable_v<const Setpoint&, Scalar>)
      return setpoint_(t);
    else
      return setpoint_;
  }

  Controller controller_;
  Setpoint setpoint_;
  Measurement measurement_;
  Scalar sample_time_;
};

/// A `PidPolicy` with its template arguments deduced: `make_pid_policy(pid, 0.0, [](const auto&
/// x) { return x(0); }, dt)` regulates x(0) to zero with a `Pid`.
template <class Controller, class Setpoint, class Measurement>
PidPolicy<Controller, Setpoint, Measurement> make_pid_policy(
    const Controller& controller, const Setpoint& setpoint, const Measurement& measurement,
    typename detail::PidTraits<Controller>::Scalar sample_time) {
  return PidPolicy<Controller, Setpoint, Measurement>(controller, setpoint, measurement,
                                                      sample_time);
}

}  // namespace ctrl
