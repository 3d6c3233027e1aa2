#pragma once
/// \file
/// Nonlinear model predictive control (receding horizon, section 3.4.4) over the constrained
/// iLQR/DDP of `ctrl/ilqr/constrained_ilqr.hpp`: at every sample the controller shifts the
/// previous plan (inputs and multipliers) one stage, re-optimizes from the measured state for a
/// bounded effort and applies the first input of the plan, u_0, with the plan's local feedback
/// gain at stage 0 for use between solves.
///
/// The cost and the constraints see absolute stages: at time t the plan's stage i is the
/// problem's stage k + i with k = stage_index(t, dt) (`ctrl/core/stage_index.hpp`), so a
/// reference window advances with time by the user's own stage-indexed cost or constraint
/// (`StageOffsetCost`, `StageOffsetConstraints`). A cost that ignores t (a `QuadraticCost`
/// toward a goal) is unaffected.

#include <Eigen/StdVector>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "ctrl/core/stage_index.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/ilqr/constrained_ilqr.hpp"

namespace ctrl {

/// How much optimization one step of `NonlinearMpc` runs.
enum class NonlinearMpcMode {
  /// The solver runs as its options say: until it converges, reaches an iteration cap or spends
  /// `solver.time_limit`.
  Converged,
  /// Real-time iteration: one outer iteration with one inner iLQR/DDP iteration per step
  /// (`max_outer_iterations` and `inner.max_iterations` set to 1, and `inner.refresh_gains`
  /// off, so that K() is the gain of that iteration's backward pass, about the shifted plan,
  /// with the directions clamped by the input bounds removed), the multipliers updated once;
  /// the plan improves from one step to the next as the warm start carries it.
  RealTimeIteration
};

/// Settings of `NonlinearMpc`.
template <typename Scalar>
struct NonlinearMpcOptions {
  /// Settings of the optimizer (checked by it at every step). `solver.time_limit` is the
  /// wall-clock budget of a step's solve in seconds (0: none), checked between outer iterations.
  ConstrainedIlqrOptions<Scalar> solver;
  /// The effort per step.
  NonlinearMpcMode mode = NonlinearMpcMode::Converged;
  /// In `RealTimeIteration` mode, run the first step (after construction or `reset`) as a
  /// `Converged` one, so that the one-iteration steps start from an optimal plan and its
  /// multipliers rather than from the guess (from ū ≡ 0 no constraint is active yet, and one
  /// iteration plans as if there were none).
  bool converge_first_step = true;
  /// Entries of `log()` reserved at construction: the statistics of the first log_capacity
  /// steps are recorded there (later ones only in `statistics()`), so that a step never
  /// allocates; ≥ 0 (a negative value records nothing).
  Index log_capacity = 0;
};

/// What one step of `NonlinearMpc` did.
template <typename Scalar>
struct NonlinearMpcStatistics {
  Index step = 0;              ///< 0-based number of the step (calls since construction or reset)
  Scalar t = 0;                ///< the time the step was called with [s]
  Index stage = 0;             ///< k = stage_index(t, dt): the absolute stage of the plan's stage 0
  Status status = Status::Ok;  ///< the step's status (see `NonlinearMpc::step`)
  Index outer_iterations = 0;  ///< outer iterations of the solve (0 when none ran)
  Index iterations = 0;        ///< accepted inner iLQR/DDP steps
  Scalar cost = 0;             ///< the user's J of the returned plan (0 when no solve ran)
  Scalar violation = 0;        ///< its max constraint violation (0 when no solve ran)
  Scalar time = 0;             ///< wall-clock time of the step [s]
  bool fallback = false;       ///< true when u0 is the fall-back input, not the new plan's
};

/// A cost of `ctrl/ilqr/cost.hpp` seen through a stage offset: stage t of the adapter is stage
/// offset + t of `cost`; the terminal cost is `cost`'s, unchanged. `NonlinearMpc` solves with
/// it, so that the user's cost sees absolute stages. A cost that stores a reference per stage
/// must cover the stages the controller reaches (`QuadraticCost`'s reference-trajectory form
/// holds exactly N + 1 states and is meant for one solve; regulation to a goal ignores t). Holds
/// a reference: the cost must outlive it.
template <class Cost>
class StageOffsetCost {
 public:
  /// `cost` with its stages counted from `offset`.
  StageOffsetCost(const Cost& cost, Index offset) : cost_(cost), offset_(offset) {}
  /// The cost's `validate`.
  Outcome validate(Index horizon) const { return cost_.validate(horizon); }
  /// g_{offset+t}(x, u).
  template <class X, class U>
  auto stage(Index t, const X& x, const U& u) const {
    return cost_.stage(offset_ + t, x, u);
  }
  /// h(x).
  template <class X>
  auto terminal(const X& x) const {
    return cost_.terminal(x);
  }
  /// The expansion of g_{offset+t}.
  template <class X, class U, class E>
  void stage_expansion(Index t, const X& x, const U& u, E& e) const {
    cost_.stage_expansion(offset_ + t, x, u, e);
  }
  /// The expansion of h.
  template <class X, class E>
  void terminal_expansion(const X& x, E& e) const {
    cost_.terminal_expansion(x, e);
  }

 private:
  const Cost& cost_;
  Index offset_;
};

/// A constraint set of `ctrl/ilqr/constraints.hpp` seen through a stage offset: its stage
/// members at t call those of `constraints` at offset + t; the terminal ones are forwarded as
/// they are. It has exactly the members `constraints` has (closed-form Jacobians included), so
/// the solver treats it as it treats the original (each member's trailing template parameter C
/// only makes its absence a substitution failure). Holds a reference.
template <class Constraints>
class StageOffsetConstraints {
 public:
  /// `constraints` with its stages counted from `offset`.
  StageOffsetConstraints(const Constraints& constraints, Index offset)
      : c_(constraints), offset_(offset) {}

  /// c_{offset+t}(x, u) ≤ 0.
  template <class X, class U, class C = Constraints>
  auto inequality(Index t, const X& x, const U& u) const
      -> decltype(std::declval<const C&>().inequality(t, x, u)) {
    return c_.inequality(offset_ + t, x, u);
  }
  /// d_{offset+t}(x, u) = 0.
  template <class X, class U, class C = Constraints>
  auto equality(Index t, const X& x, const U& u) const
      -> decltype(std::declval<const C&>().equality(t, x, u)) {
    return c_.equality(offset_ + t, x, u);
  }
  /// c_N(x) ≤ 0.
  template <class X, class C = Constraints>
  auto terminal_inequality(const X& x) const
      -> decltype(std::declval<const C&>().terminal_inequality(x)) {
    return c_.terminal_inequality(x);
  }
  /// d_N(x) = 0.
  template <class X, class C = Constraints>
  auto terminal_equality(const X& x) const
      -> decltype(std::declval<const C&>().terminal_equality(x)) {
    return c_.terminal_equality(x);
  }
  /// The closed-form Jacobians of the stage inequalities at offset + t, when the set has them.
  template <class X, class U, class Jx, class Ju, class C = Constraints>
  auto inequality_jacobians(Index t, const X& x, const U& u, Jx& Cx, Ju& Cu) const
      -> decltype(std::declval<const C&>().inequality_jacobians(t, x, u, Cx, Cu)) {
    return c_.inequality_jacobians(offset_ + t, x, u, Cx, Cu);
  }
  /// The closed-form Jacobians of the stage equalities at offset + t, when the set has them.
  template <class X, class U, class Jx, class Ju, class C = Constraints>
  auto equality_jacobians(Index t, const X& x, const U& u, Jx& Cx, Ju& Cu) const
      -> decltype(std::declval<const C&>().equality_jacobians(t, x, u, Cx, Cu)) {
    return c_.equality_jacobians(offset_ + t, x, u, Cx, Cu);
  }
  /// The closed-form Jacobian of the terminal inequalities, when the set has it.
  template <class X, class Jx, class C = Constraints>
  auto terminal_inequality_jacobian(const X& x, Jx& Cx) const
      -> decltype(std::declval<const C&>().terminal_inequality_jacobian(x, Cx)) {
    return c_.terminal_inequality_jacobian(x, Cx);
  }
  /// The closed-form Jacobian of the terminal equalities, when the set has it.
  template <class X, class Jx, class C = Constraints>
  auto terminal_equality_jacobian(const X& x, Jx& Cx) const
      -> decltype(std::declval<const C&>().terminal_equality_jacobian(x, Cx)) {
    return c_.terminal_equality_jacobian(x, Cx);
  }

 private:
  const Constraints& c_;
  Index offset_;
};

/// Receding-horizon controller over `ConstrainedIlqr` with a horizon of N stages of length dt
/// (the step of the discrete map) and fixed sizes: Nx states, Nu inputs and the constraint
/// counts Ni, Ne, Nti, Nte of `ConstrainedIlqr`.
///
/// Each `step(f, cost, constraints, t, x)`
///
/// 1. maps t to the absolute stage k = stage_index(t, dt) and shifts the stored plan — the
///    inner ū and the multipliers (`ConstrainedIlqr::shift`) — by the number of stages since the
///    previous step (none on the first step, at most N);
/// 2. solves from x with the cost and constraints seen from stage k (`StageOffsetCost`,
///    `StageOffsetConstraints`), warm-started from the shifted plan (or from `set_guess`), with
///    the effort `options.mode` says;
/// 3. sets u0() to the plan's first input and K() to the inner solver's tracking gain at stage
///    0 (`Ilqr::policy_gain(0)`), so that u = clamp(u0 − K (x' − x), lower, upper) (`feedback`)
///    is the plan's local law for a state x' measured between solves (eq. 3.48).
///
/// `policy(f, cost, constraints)` binds a problem and gives the `u = policy(t, x)` form that
/// `simulate` runs. All storage is allocated at construction; a step allocates nothing with
/// these fixed sizes. A policy holds a pointer to this controller: do not copy or move the
/// controller while a policy made from it is in use.
template <typename Scalar, int Nx, int Nu, int Ni = 0, int Ne = 0, int Nti = 0, int Nte = 0>
class NonlinearMpc {
 public:
  using Solver = ConstrainedIlqr<Scalar, Nx, Nu, Ni, Ne, Nti, Nte>;  ///< the optimizer
  using StateVector = Vector<Scalar, Nx>;                            ///< a state x
  using InputVector = Vector<Scalar, Nu>;                            ///< an input u
  using GainMatrix = Matrix<Scalar, Nu, Nx>;                         ///< a feedback gain K
  using Inputs = typename Solver::Inputs;                            ///< u_0..u_{N−1}
  using Options = NonlinearMpcOptions<Scalar>;                       ///< settings
  using Statistics = NonlinearMpcStatistics<Scalar>;                 ///< what a step did

  /// Storage for `horizon` ≥ 1 stages of length dt > 0 (otherwise every step fails with
  /// `InvalidInput` and returns the fall-back input); no input bounds, ū ≡ 0, multipliers 0.
  NonlinearMpc(Index horizon, Scalar dt, const Options& options = {})
      : horizon_(std::max<Index>(horizon, 0)),
        dt_(dt),
        options_(options),
        solver_(horizon, options.solver),
        guess_(static_cast<std::size_t>(horizon_), InputVector::Zero()),
        lower_(InputVector::Constant(-std::numeric_limits<Scalar>::infinity())),
        upper_(InputVector::Constant(std::numeric_limits<Scalar>::infinity())) {
    log_.reserve(static_cast<std::size_t>(std::max<Index>(options.log_capacity, 0)));
  }

  /// Box bounds lower ≤ u ≤ upper, the optimizer's box limits (`ConstrainedIlqr::
  /// set_input_bounds`, whose statuses it returns) and the clamp of the fall-back input and of
  /// `feedback`.
  Outcome set_input_bounds(const InputVector& lower, const InputVector& upper) {
    lower_ = lower;
    upper_ = upper;
    return solver_.set_input_bounds(lower, upper);
  }

  /// The initial guess of the next step's solve (N inputs), instead of the shifted plan; it
  /// stays pending (unshifted) through steps that fail before solving. `InvalidInput` when it
  /// has not N entries or is not finite (nothing is stored then).
  Outcome set_guess(const Inputs& u_guess) {
    if (static_cast<Index>(u_guess.size()) != horizon_)
      return {Status::InvalidInput, "u_guess must hold N inputs"};
    for (const auto& u : u_guess)
      if (!u.allFinite()) return {Status::InvalidInput, "u_guess is not finite"};
    std::copy(u_guess.begin(), u_guess.end(), guess_.begin());
    has_guess_ = true;
    return {};
  }

  /// Forgets the plan's history: the next step is a first step again (no shift), the step
  /// count and the log restart, the multipliers are zero. The stored ū stays as the guess.
  void reset() {
    started_ = false;
    count_ = 0;
    log_.clear();
    solver_.multipliers().set_zero();
  }

  /// One receding-horizon step at time t from the measured state x (see the class comment).
  ///
  /// Statuses: `Ok` when the solve returned `Ok` (its certificate passed: the inner solve
  /// converged, the violation is within `solver.constraint_tolerance`, everything finite) and
  /// u0 and K are finite. `MaxIterations` and `TimeLimit` when the solve stopped at its caps
  /// (every real-time-iteration step that has not converged) or its budget: u0 is then the first
  /// input of the plan the solver returns (its least-violating iterate) and K the last inner
  /// solve's gain, both finite. Every other status is a failed step, with `fallback` set in
  /// `statistics()`: `InvalidInput` when t or x is not finite or dt is not positive and finite,
  /// and the optimizer's `InvalidInput`, `Infeasible`, `NumericalFailure`, `NotConvex`. On a
  /// failed step u0 is the previous plan's input for this stage (after the shift; before any
  /// plan, the guess or 0), clamped to the input bounds, 0 in place of any non-finite entry,
  /// and K the previous step's gain: never NaN.
  template <class Dynamics, class Cost, class Constraints>
  Outcome step(const Dynamics& f, const Cost& cost, const Constraints& constraints, Scalar t,
               const StateVector& x) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    last_ = Statistics{};
    last_.step = count_++;
    last_.t = t;
    const bool valid_time = std::isfinite(t) && dt_ > Scalar(0) && std::isfinite(dt_);
    const Index stage =
        valid_time ? stage_index(t, dt_, std::numeric_limits<Index>::max()) : stage_;
    last_.stage = stage;
    if (started_ && horizon_ >= 1)
      for (Index s = 0; s < std::min(std::max<Index>(stage - stage_, 0), horizon_); ++s)
        solver_.shift();
    stage_ = stage;
    // The effort of this step (set_options allocates nothing: the solver's logs were reserved
    // for options.solver at construction, and the real-time-iteration caps are 1).
    const bool converge =
        options_.mode == NonlinearMpcMode::Converged || (options_.converge_first_step && !started_);
    if (converge != converging_) {
      solver_.set_options(converge ? options_.solver : real_time_options(options_.solver));
      converging_ = converge;
    }
    started_ = true;

    // The fall-back: the previous plan's input for this stage and the previous gain.
    const InputVector fallback_u = horizon_ >= 1
                                       ? (has_guess_ ? guess_.front() : solver_.inputs().front())
                                       : InputVector(InputVector::Zero());
    const StateVector fallback_x = horizon_ >= 1 ? solver_.states().front() : x;

    Outcome outcome;
    if (!valid_time)
      outcome = {Status::InvalidInput,
                 std::isfinite(t) ? "dt must be positive and finite" : "t is not finite"};
    else if (!x.allFinite())
      outcome = {Status::InvalidInput, "x is not finite"};
    else
      outcome = solve(f, cost, constraints, stage, x);
    if (!outcome.ok() && outcome.status() != Status::MaxIterations &&
        outcome.status() != Status::TimeLimit)
      use_fallback(fallback_u, fallback_x);
    last_.status = outcome.status();
    last_.time = std::chrono::duration<Scalar>(Clock::now() - start).count();
    if (static_cast<Index>(log_.size()) < options_.log_capacity) log_.push_back(last_);
    return outcome;
  }

  /// The policy form u = policy(t, x) of this controller on a problem: a callable holding
  /// pointers to this controller and to f, cost and constraints (which must outlive it), whose
  /// call runs `step` and returns `u0()`.
  template <class Dynamics, class Cost, class Constraints>
  auto policy(const Dynamics& f, const Cost& cost, const Constraints& constraints) {
    return BoundPolicy<Dynamics, Cost, Constraints>{this, &f, &cost, &constraints};
  }

  /// The input to apply now: the first input of the last step's plan, or its fall-back.
  const InputVector& u0() const { return u0_; }
  /// The local feedback gain of the last step (the plan's tracking gain at stage 0).
  const GainMatrix& K() const { return K_; }
  /// The state the last step's u0 and K refer to: the measured x, or the previous plan's state
  /// for a fall-back.
  const StateVector& x0() const { return x0_; }
  /// clamp(u0 − K (x − x0()), lower, upper): the plan's local law at a state x measured
  /// before the next step; u0 when x (or x0) is not finite.
  InputVector feedback(const StateVector& x) const {
    if (!x.allFinite() || !x0_.allFinite()) return u0_;
    InputVector u = u0_;
    u.noalias() -= K_ * (x - x0_);
    return u.cwiseMax(lower_).cwiseMin(upper_);
  }

  /// What the last step did.
  const Statistics& statistics() const { return last_; }
  /// The statistics of the first `options.log_capacity` steps.
  const std::vector<Statistics>& log() const { return log_; }
  /// The optimizer: its plan (`states()`, `inputs()`), multipliers, log and inner solver.
  const Solver& solver() const { return solver_; }
  /// The optimizer, writable (e.g. to set multipliers before the first step).
  Solver& solver() { return solver_; }
  /// Number of stages N.
  Index horizon() const { return horizon_; }
  /// The stage length dt [s].
  Scalar dt() const { return dt_; }
  /// The settings given at construction.
  const Options& options() const { return options_; }

 private:
  template <class Dynamics, class Cost, class Constraints>
  struct BoundPolicy {
    NonlinearMpc* mpc;
    const Dynamics* f;
    const Cost* cost;
    const Constraints* constraints;
    /// Runs a step at (t, x) and returns the input to apply.
    InputVector operator()(Scalar t, const StateVector& x) {
      mpc->step(*f, *cost, *constraints, t, x);
      return mpc->u0();
    }
  };

  static ConstrainedIlqrOptions<Scalar> real_time_options(ConstrainedIlqrOptions<Scalar> s) {
    s.max_outer_iterations = 1;
    s.inner.max_iterations = 1;
    s.inner.refresh_gains = false;
    return s;
  }

  template <class Dynamics, class Cost, class Constraints>
  Outcome solve(const Dynamics& f, const Cost& cost, const Constraints& constraints, Index stage,
                const StateVector& x) {
    const StageOffsetCost<Cost> window_cost(cost, stage);
    const StageOffsetConstraints<Constraints> window_constraints(constraints, stage);
    const bool guessed = has_guess_;
    has_guess_ = false;
    const Result<typename Solver::Summary> r =
        guessed ? solver_.solve(f, window_cost, window_constraints, x, guess_)
                : solver_.solve(f, window_cost, window_constraints, x);
    last_.outer_iterations = r->outer_iterations;
    last_.iterations = r->iterations;
    last_.cost = r->cost;
    last_.violation = r->violation;
    const Status status = r.status();
    if (status != Status::Ok && status != Status::MaxIterations && status != Status::TimeLimit)
      return {status, r.message()};
    const InputVector u = solver_.inputs().front().cwiseMax(lower_).cwiseMin(upper_);
    const GainMatrix& K = solver_.inner().policy_gain(0);
    if (!u.allFinite() || !K.allFinite() || !std::isfinite(r->cost) || !std::isfinite(r->violation))
      return {Status::NumericalFailure, "the plan's first input or gain is not finite"};
    u0_ = u;
    K_ = K;
    x0_ = x;
    last_.fallback = false;
    return {status, r.message()};
  }

  void use_fallback(const InputVector& u, const StateVector& x) {
    u0_ = u.unaryExpr([](Scalar v) { return std::isfinite(v) ? v : Scalar(0); })
              .cwiseMax(lower_)
              .cwiseMin(upper_);
    if (!u0_.allFinite()) u0_.setZero();  // NaN bounds: 0 rather than NaN
    if (!K_.allFinite()) K_.setZero();
    x0_ = x;
    last_.fallback = true;
  }

  Index horizon_;
  Scalar dt_;
  Options options_;
  Solver solver_;
  Inputs guess_;
  bool has_guess_ = false;
  InputVector lower_;
  InputVector upper_;
  InputVector u0_ = InputVector::Zero();
  GainMatrix K_ = GainMatrix::Zero();
  StateVector x0_ = StateVector::Zero();
  bool started_ = false;
  bool converging_ = true;  // whether the solver holds options.solver (else the RTI caps)
  Index stage_ = 0;
  Index count_ = 0;
  Statistics last_;
  std::vector<Statistics> log_;
};

}  // namespace ctrl
