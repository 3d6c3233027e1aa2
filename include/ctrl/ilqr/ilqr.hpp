#pragma once
/// \file
/// Iterative LQR and differential dynamic programming (section 3.3.3) for
///
///     minimize h(x_N) + Σ_{t<N} g_t(x_t, u_t)  subject to  x_{t+1} = f(x_t, u_t)   (eq. 3.45)
///
/// over a discrete-time map f (a continuous model discretized by `ctrl::discretize`, or any
/// functor templated on the scalar), optionally with box bounds on u.
///
/// Each iteration linearizes f and expands the cost about the nominal (x̄, ū) (eq. 3.46), runs
/// the one Riccati recursion of `lqr/riccati_recursion.hpp` on the deviations (eq. 3.47) — with
/// DDP's second-order dynamics terms Σ_i p_{t+1,i} ∇²f_i added to H (eq. 3.49) when
/// `second_order` is set — and rolls the nonlinear map forward under
/// u_t = ū_t − α k_t − K_t (x_t − x̄_t) (eq. 3.48). Globalization follows Tassa, Erez and
/// Todorov (2012): a regularization μ on Huu or on the cost-to-go Hessian with a multiplicative
/// increase/decrease schedule, and a line search over α accepted by the ratio of actual to
/// expected reduction. Control limits use the box QP of control-limited DDP (Tassa, Mansard
/// and Todorov 2014), whose clamped directions are removed from K; the tracking policy of a
/// bounded solve takes its feedback from a time-varying LQR along the limited trajectory
/// instead, so that it corrects model error on saturated arcs too (see `Ilqr::policy`).
///
/// Costs are the ½-weighted ones of docs/conventions.md ("Cost scaling"); the solver reports
/// J = h(x_N) + Σ g_t as the cost type computes it.

#include <Eigen/StdVector>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/ilqr/cost.hpp"
#include "ctrl/ilqr/dynamics_curvature.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/lqr/affine_policy.hpp"
#include "ctrl/lqr/riccati_recursion.hpp"
#include "ctrl/model/jacobians.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/model.hpp"
#include "ctrl/qp/box_qp.hpp"

namespace ctrl {

/// Where the regularization μ enters the backward pass (Tassa, Erez and Todorov 2012).
enum class Regularization {
  Control,  ///< Huu + μI (the book's "Huu + μI")
  State  ///< P_{t+1} + μI inside Huu and Hxu: Huu + μBᵀB, Hxu + μAᵀB (penalizes state change)
};

/// The convergence test that ended a successful solve (`IlqrSummary::converged_by`). Why a
/// solve failed is the status and message of its `Result`, not this.
enum class ConvergenceTest {
  None,               ///< no test fired: the solve did not converge (see the Result's status)
  ExpectedReduction,  ///< the backward pass predicts a reduction below cost_tolerance
  CostChange,         ///< an accepted step changed the cost by less than cost_tolerance
  ControlChange,      ///< a full step changed every control by less than control_tolerance
  /// no step size decreased the cost at μ ≤ mu_min, and the expected reduction of a full step
  /// is below the rounding error of J (`IlqrOptions::rounding_tolerance`): the optimum at the
  /// scalar's precision
  RoundingLimit
};

/// A short description of a convergence test, e.g. "cost change below tolerance". Never null.
constexpr const char* to_string(ConvergenceTest test) noexcept {
  switch (test) {
    case ConvergenceTest::None:
      return "not converged";
    case ConvergenceTest::ExpectedReduction:
      return "expected reduction below tolerance";
    case ConvergenceTest::CostChange:
      return "cost change below tolerance";
    case ConvergenceTest::ControlChange:
      return "control change below tolerance";
    case ConvergenceTest::RoundingLimit:
      return "expected reduction below the rounding error of the cost";
  }
  return "unknown";
}

/// Settings of `Ilqr::solve`. `Ilqr::solve` fails with `InvalidInput`, naming the member, when
/// a setting is outside the range its comment gives.
template <typename Scalar>
struct IlqrOptions {
  bool second_order = false;  ///< DDP: add Σ_i p_{t+1,i} ∇²f_i to H (eq. 3.49)
  /// Iterations (backward pass + line search) before `MaxIterations`; ≥ 0.
  Index max_iterations = 200;
  /// Stop when the expected reduction of a full step (with μ ≤ mu_min), or the actual
  /// reduction of an accepted step, is below cost_tolerance · max(1, |J|); ≥ 0.
  Scalar cost_tolerance = Scalar(1e-10);
  /// Stop when a full step (α = 1) moves every control by less than
  /// control_tolerance · max(1, max|u|); ≥ 0.
  Scalar control_tolerance = Scalar(1e-9);
  /// Rounding bound of the cost, relative to the scalar's epsilon ε. J and a trial J_new are
  /// sums of N + 1 stage terms, so each carries a rounding error of up to about
  /// (N + 1) ε max(1, |J|), and a decrease below rounding_tolerance · (N + 1) · max(1, |J|)
  /// (default 2ε: the two errors together) cannot be measured. When the line search accepts no
  /// step and the expected reduction of a full step is below that bound, the trial costs cannot
  /// rank the steps, and raising μ would only shorten them further: at μ ≤ mu_min the solve has
  /// converged at the scalar's precision (`ConvergenceTest::RoundingLimit`); above mu_min μ is
  /// lowered instead of raised, towards the unregularized step. It matters for float, whose
  /// ε (1.2e-7) exceeds the default cost_tolerance. 0 turns the rule off; finite, ≥ 0.
  Scalar rounding_tolerance = Scalar(2) * std::numeric_limits<Scalar>::epsilon();
  Regularization regularization = Regularization::Control;  ///< where μ enters
  Scalar mu_initial = Scalar(0);  ///< μ of the first backward pass; finite, ≥ 0
  Scalar mu_min = Scalar(1e-6);   ///< smallest nonzero μ, below which μ drops to 0; > 0
  Scalar mu_max = Scalar(1e10);   ///< beyond it the solve gives up; finite, ≥ mu_min
  /// Base factor Δ₀ of the schedule: μ grows by at least Δ₀ after a failure; > 1.
  Scalar mu_factor = Scalar(1.6);
  /// Step sizes α = 1, c, c², … (c = line_search_factor) tried per iteration; ≥ 1.
  Index line_search_steps = 12;
  Scalar line_search_factor = Scalar(0.5);  ///< the factor c of the line search; in (0, 1)
  /// A step is accepted when (J − J_new) / ΔJ_expected(α) exceeds this ratio; finite.
  Scalar acceptance_ratio = Scalar(1e-4);
  Differentiation differentiation = Differentiation::AutoDiff;  ///< for Jacobians and ∇²f
  BoxQpOptions<Scalar> box_qp;  ///< settings of the control-limited gain step
  /// After the last accepted step, expand about the returned nominal and run the backward
  /// pass again (and, with bounds, the tracking LQR of `policy_gain`), so that K, k and the
  /// policy's gains belong to the returned nominal. false ends the solve right after the step:
  /// the gains are then those of the last backward pass, about the nominal before the step, and
  /// `policy_gain` is K_t (clamped directions removed) also with bounds. That halves a
  /// one-iteration solve, the real-time iteration of `NonlinearMpc`.
  bool refresh_gains = true;
};

/// One entry of the per-iteration log.
template <typename Scalar>
struct IlqrIteration {
  Index iteration = 0;            ///< 1-based iteration number
  Scalar cost = 0;                ///< cost after the iteration (unchanged when rejected)
  Scalar step = 0;                ///< accepted α, 0 when no step was accepted
  Scalar regularization = 0;      ///< μ used by this iteration's backward pass
  Scalar expected_reduction = 0;  ///< −ΔJ_expected(α) of the accepted α (of α = 1 otherwise)
  bool accepted = false;          ///< whether the nominal trajectory moved
};

/// Summary of a solve: the value of the `Result` that `Ilqr::solve` returns, on success and on
/// failure alike.
template <typename Scalar>
struct IlqrSummary {
  Index iterations = 0;       ///< accepted steps (nominal updates)
  Scalar cost = 0;            ///< J of the returned nominal trajectory
  Scalar regularization = 0;  ///< μ at the end
  /// The test that ended a successful solve; `ConvergenceTest::None` when the solve failed.
  ConvergenceTest converged_by = ConvergenceTest::None;
};

/// iLQR / DDP solver with storage for a horizon of N stages (fixed sizes Nx, Nu).
///
/// The map f is a discrete model in the sense of `ctrl/model/model.hpp` (e.g. a
/// `DiscreteModel` from `ctrl::discretize`; `solve` checks the concept at compile time with
/// `check_model` when f declares `nx` or `nu`) or a plain functor templated on the scalar,
/// `Vector<T, Nx> f(const Vector<T, Nx>&, const Vector<T, Nu>&)`. Its Jacobians come from
/// `ctrl::linearize` (AutoDiff or central differences, `options.differentiation`) unless f has
/// a member
/// `void jacobians(const StateVector& x, const InputVector& u, Matrix<Scalar, Nx, Nx>& A,
/// Matrix<Scalar, Nx, Nu>& B) const` giving exact A = ∂f/∂x, B = ∂f/∂u, which is then used
/// instead (closed-form derivatives are cheaper than AutoDiff). DDP's second-order term comes
/// from `ctrl::dynamics_curvature`: central differences of those same Jacobians.
///
/// All storage — nominal and trial trajectories, stage expansions, the Riccati recursion, the
/// box QP and the log (capacity max_iterations) — is allocated at construction, so a solve
/// allocates nothing. After a solve, `x_bar`, `u_bar`, `K`, `k` give the nominal trajectory and
/// the gains of the last backward pass, and `policy` the tracking policy of eq. 3.48. A later
/// solve without a guess starts from the stored ū (warm start); `shift` moves it one step
/// for receding-horizon use. Sizes are fixed (a `static_assert` rejects `Dynamic`).
template <typename Scalar, int Nx, int Nu>
class Ilqr {
  static_assert(Nx != Dynamic && Nu != Dynamic, "Ilqr works with fixed sizes");

 public:
  using StateVector = Vector<Scalar, Nx>;                ///< a state x
  using InputVector = Vector<Scalar, Nu>;                ///< an input u
  using StateMatrix = Matrix<Scalar, Nx, Nx>;            ///< an nx-square matrix
  using GainMatrix = Matrix<Scalar, Nu, Nx>;             ///< a feedback gain K
  using Stage = AffineQuadraticStage<Scalar, Nx, Nu>;    ///< stage data of the recursion
  using Hamiltonian = StageHamiltonian<Scalar, Nx, Nu>;  ///< local quadratic model
  /// A state trajectory x_0..x_N.
  using States = std::vector<StateVector, Eigen::aligned_allocator<StateVector>>;
  /// An input sequence u_0..u_{N−1}.
  using Inputs = std::vector<InputVector, Eigen::aligned_allocator<InputVector>>;
  using Policy = AffinePolicy<Scalar, Nx, Nu>;  ///< the tracking policy of eq. 3.48

  /// Storage for `horizon` ≥ 1 stages (a smaller horizon makes every solve fail with
  /// `InvalidInput`). The initial guess is ū ≡ 0 and there are no input bounds.
  explicit Ilqr(Index horizon, const IlqrOptions<Scalar>& options = {})
      : horizon_(std::max<Index>(horizon, 0)),
        valid_(horizon >= 1),
        options_(options),
        riccati_(horizon_),
        tracking_(horizon_),
        x_bar_(size(horizon_ + 1), StateVector::Zero()),
        u_bar_(size(horizon_), InputVector::Zero()),
        x_new_(x_bar_),
        u_new_(u_bar_),
        stages_(size(horizon_), Stage::zero()),
        lower_(InputVector::Constant(-std::numeric_limits<Scalar>::infinity())),
        upper_(InputVector::Constant(std::numeric_limits<Scalar>::infinity())) {
    log_.reserve(size(std::max<Index>(options.max_iterations, 0)));
  }

  /// Replaces the options; the log keeps room for options.max_iterations entries (this
  /// allocates when the cap grows). Returns `InvalidInput`, naming the member, when a setting
  /// is out of its range; the options are stored anyway, and solves fail the same way until
  /// valid ones are set.
  Outcome set_options(const IlqrOptions<Scalar>& options) {
    options_ = options;
    log_.reserve(size(std::max<Index>(options.max_iterations, 0)));
    if (const char* bad = invalid_option(options)) return {Status::InvalidInput, bad};
    return {};
  }
  /// The options of the next solve.
  const IlqrOptions<Scalar>& options() const { return options_; }

  /// Box bounds lower ≤ u_t ≤ upper at every stage (±∞ entries for unbounded inputs). Returns
  /// `InvalidInput` when an entry is NaN or a lower bound exceeds its upper bound; the bounds
  /// are stored anyway, and solves fail the same way until valid ones are set.
  Outcome set_input_bounds(const InputVector& lower, const InputVector& upper) {
    lower_ = lower;
    upper_ = upper;
    bounded_ = lower.array().isFinite().any() || upper.array().isFinite().any() ||
               lower.array().isNaN().any() || upper.array().isNaN().any();
    if (!bounds_valid()) return {Status::InvalidInput, bounds_message};
    return {};
  }

  /// Solves eq. 3.45 for the map f and the cost from x0, starting from the initial guess
  /// u_guess (N inputs, projected into the bounds).
  ///
  /// f is a functor templated on the scalar (see the class comment) and `cost` a cost type of
  /// `ilqr/cost.hpp`. The returned summary says, on success, which convergence test ended the
  /// solve (`converged_by`). Statuses: `Ok` (converged), `MaxIterations` (max_iterations
  /// reached first; the last accepted trajectory and its gains are kept), `InvalidInput`
  /// (non-finite x0 or guess, a guess of the wrong length, NaN or crossed bounds, an option out
  /// of range, or a cost whose `validate` fails), `NumericalFailure` (the guess rolls out to a
  /// non-finite trajectory, the expansion about the nominal is not finite, or no step size gave
  /// a finite, decreasing cost up to mu_max), `NotConvex` (the backward pass, or with bounds
  /// the tracking LQR, stayed indefinite up to mu_max). On every failure after the first
  /// rollout the stored trajectory is the last accepted one, never NaN; the summary then
  /// has `converged_by == ConvergenceTest::None`.
  template <class Dynamics, class Cost>
  Result<IlqrSummary<Scalar>> solve(const Dynamics& f, const Cost& cost, const StateVector& x0,
                                    const Inputs& u_guess) {
    static_assert(detail::check_if_model<Dynamics>());
    if (static_cast<Index>(u_guess.size()) != horizon_)
      return fail(Status::InvalidInput, "u_guess must hold N inputs");
    for (const auto& u : u_guess)
      if (!u.allFinite()) return fail(Status::InvalidInput, "u_guess is not finite");
    std::copy(u_guess.begin(), u_guess.end(), u_bar_.begin());
    return solve(f, cost, x0);
  }

  /// Solves from x0 starting from the stored ū (zeros, or the previous solution: warm start).
  /// Statuses as for the solve with a guess.
  template <class Dynamics, class Cost>
  Result<IlqrSummary<Scalar>> solve(const Dynamics& f, const Cost& cost, const StateVector& x0) {
    static_assert(detail::check_if_model<Dynamics>());
    log_.clear();
    summary_ = IlqrSummary<Scalar>{};
    tracking_from_lqr_ = false;
    schedule_ = MuSchedule{};
    if (!valid_) return fail(Status::InvalidInput, "the horizon must be at least 1");
    if (const char* bad = invalid_option(options_)) return fail(Status::InvalidInput, bad);
    if (!x0.allFinite()) return fail(Status::InvalidInput, "x0 is not finite");
    if (!bounds_valid()) return fail(Status::InvalidInput, bounds_message);
    if (const Outcome valid = cost.validate(horizon_); !valid.ok())
      return fail(valid.status(), valid.message());
    for (auto& u : u_bar_) {
      if (!u.allFinite())
        return fail(Status::InvalidInput, "the stored initial guess is not finite");
      u = u.cwiseMax(lower_).cwiseMin(upper_);
    }
    x0_ = x0;
    // Initial rollout of the guess: x̄ and J.
    {
      Scalar J = 0;
      StateVector x = x0;
      bool finite = true;
      for (Index t = 0; t < horizon_ && finite; ++t) {
        x_bar_[size(t)] = x;
        J += cost.stage(t, x, u_bar_[size(t)]);
        x = f(x, u_bar_[size(t)]);
        finite = all_finite(x, J);
      }
      if (finite) {
        x_bar_.back() = x;
        J += cost.terminal(x);
      }
      if (!finite || !std::isfinite(J))
        return fail(Status::NumericalFailure, "the initial guess rolls out to a non-finite cost");
      summary_.cost = J;
    }

    schedule_ = MuSchedule{options_.mu_initial, Scalar(1)};
    for (Index iteration = 1; iteration <= options_.max_iterations; ++iteration) {
      expand(f, cost);
      if (const Outcome back = backward(f); !back.ok()) return fail(back.status(), back.message());
      IlqrIteration<Scalar> entry;
      entry.iteration = iteration;
      entry.regularization = schedule_.mu;
      entry.cost = summary_.cost;
      const Scalar scale = std::max(Scalar(1), std::abs(summary_.cost));
      const Scalar full = expected_reduction(Scalar(1));
      entry.expected_reduction = full;
      if (schedule_.mu <= options_.mu_min && full <= options_.cost_tolerance * scale) {
        log_.push_back(entry);
        return finish(ConvergenceTest::ExpectedReduction);
      }
      Scalar alpha = Scalar(1);
      bool accepted = false;
      Scalar J_new = 0;
      for (Index s = 0; s < options_.line_search_steps; ++s, alpha *= options_.line_search_factor) {
        const Scalar expected = expected_reduction(alpha);
        if (!(expected > Scalar(0))) continue;
        if (!forward(f, cost, alpha, J_new)) continue;  // NaN or Inf: reject this step
        if ((summary_.cost - J_new) / expected > options_.acceptance_ratio) {
          accepted = true;
          entry.expected_reduction = expected;
          break;
        }
      }
      if (!accepted) {
        log_.push_back(entry);
        if (full < options_.rounding_tolerance * Scalar(horizon_ + 1) * scale) {
          if (schedule_.mu <= options_.mu_min) return finish(ConvergenceTest::RoundingLimit);
          schedule_.decrease(options_);
          continue;
        }
        if (!schedule_.increase(options_))
          return fail(Status::NumericalFailure,
                      "no step decreased the cost up to the largest regularization");
        continue;
      }
      Scalar control_change = 0;
      Scalar control_size = 0;
      for (Index t = 0; t < horizon_; ++t) {
        control_change =
            std::max(control_change, (u_new_[size(t)] - u_bar_[size(t)]).cwiseAbs().maxCoeff());
        control_size = std::max(control_size, u_new_[size(t)].cwiseAbs().maxCoeff());
      }
      const Scalar reduction = summary_.cost - J_new;
      std::swap(x_bar_, x_new_);
      std::swap(u_bar_, u_new_);
      summary_.cost = J_new;
      ++summary_.iterations;
      schedule_.decrease(options_);
      entry.cost = J_new;
      entry.step = alpha;
      entry.accepted = true;
      log_.push_back(entry);
      if (reduction <= options_.cost_tolerance * scale)
        return finalize(f, cost, ConvergenceTest::CostChange);
      if (alpha == Scalar(1) &&
          control_change <= options_.control_tolerance * std::max(Scalar(1), control_size))
        return finalize(f, cost, ConvergenceTest::ControlChange);
    }
    // Gains for the returned nominal: expand again unless the last iteration was rejected
    // (its expansion is already about the nominal).
    if (log_.empty() || log_.back().accepted) return finalize(f, cost, ConvergenceTest::None);
    return finish(ConvergenceTest::None);
  }

  /// Shifts the stored nominal one stage earlier for receding-horizon use: ū_t ← ū_{t+1},
  /// x̄_t ← x̄_{t+1}, the last entries repeated. The next solve without a guess starts there.
  void shift() {
    if (!valid_) return;
    std::rotate(u_bar_.begin(), u_bar_.begin() + 1, u_bar_.end());
    if (u_bar_.size() >= 2) u_bar_.back() = u_bar_[u_bar_.size() - 2];
    std::rotate(x_bar_.begin(), x_bar_.begin() + 1, x_bar_.end());
    x_bar_.back() = x_bar_[x_bar_.size() - 2];
  }

  /// The tracking policy u = clamp(ū_t − K_t (x − x̄_t), lower, upper) of eq. 3.48 along the
  /// stored nominal, for `simulate` with sample time dt (the step of the discrete map): an
  /// `AffinePolicy` whose stage at time t is `stage_index(t, dt, N)`. Copies the trajectory and
  /// the gains (this allocates). Fails with `InvalidInput` when dt is not positive and finite,
  /// the horizon is below 1, the bounds are NaN or crossed, or the stored trajectory or gains
  /// are not finite (the policy's own checks).
  ///
  /// Without bounds K_t is the gain of the last backward pass. With bounds it is not: the
  /// optimizer's gain has the rows of the inputs clamped at the bound removed (control-limited
  /// DDP: at the optimum a small state change does not move a clamped input, which is what the
  /// backward pass needs), so along a saturated arc it gives no feedback at all and the model
  /// error of the plan is never corrected. The policy instead uses `policy_gain(t)`, the gain
  /// of the time-varying LQR of the linearization about the returned nominal with the cost's
  /// Hessians as weights, computed through the same Riccati recursion at the end of a bounded
  /// solve. Every row acts; when the plant is off the plan the correction pushes the input
  /// off the bound in the direction that helps, and the clip keeps the output in the box.
  Result<Policy> policy(Scalar dt) const {
    typename Policy::Gains gains(size(horizon_));
    for (Index t = 0; t < horizon_; ++t)
      gains[size(t)] = policy_gain(t);
    return Policy::create(x_bar_, u_bar_, std::move(gains), dt, lower_, upper_);
  }

  /// Number of stages N.
  Index horizon() const { return horizon_; }
  /// Nominal state x̄_t, t = 0..N.
  const StateVector& x_bar(Index t) const { return x_bar_[size(t)]; }
  /// Nominal input ū_t, t = 0..N−1.
  const InputVector& u_bar(Index t) const { return u_bar_[size(t)]; }
  /// The nominal states x̄_0..x̄_N.
  const States& states() const { return x_bar_; }
  /// The nominal inputs ū_0..ū_{N−1}.
  const Inputs& inputs() const { return u_bar_; }
  /// Feedback gain K_t of the last backward pass (δu = −K δx − k, eq. 3.47).
  const GainMatrix& K(Index t) const { return riccati_.K(t); }
  /// Feedforward k_t of the last backward pass.
  const InputVector& k(Index t) const { return riccati_.k(t); }
  /// Feedback gain of the tracking policy at stage t: K_t itself for an unbounded solve (or with
  /// `refresh_gains` off after an accepted step); for a bounded one the gain of the
  /// time-varying LQR along the returned nominal (see `policy`).
  const GainMatrix& policy_gain(Index t) const {
    return tracking_from_lqr_ ? tracking_.K(t) : riccati_.K(t);
  }
  /// One entry per iteration of the last solve.
  const std::vector<IlqrIteration<Scalar>>& log() const { return log_; }
  /// Summary of the last solve.
  const IlqrSummary<Scalar>& summary() const { return summary_; }

  /// Prints the log as a table (iteration, cost, step, μ, expected reduction).
  void print_log(std::FILE* out) const {
    std::fprintf(out, "%5s %16s %10s %10s %12s\n", "iter", "cost", "step", "mu", "expected");
    for (const auto& e : log_)
      std::fprintf(out, "%5lld %16.9g %10.3g %10.3g %12.4g%s\n",
                   static_cast<long long>(e.iteration), static_cast<double>(e.cost),
                   static_cast<double>(e.step), static_cast<double>(e.regularization),
                   static_cast<double>(e.expected_reduction), e.accepted ? "" : "  rejected");
  }

 private:
  static std::size_t size(Index i) { return static_cast<std::size_t>(i); }

  static constexpr const char* bounds_message =
      "a lower input bound exceeds its upper bound or is NaN";
  bool bounds_valid() const { return (lower_.array() <= upper_.array()).all(); }

  // The first option out of its documented range, as a message naming it; null when all are
  // valid. The comparisons are written so that NaN fails them.
  static const char* invalid_option(const IlqrOptions<Scalar>& o) {
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    if (o.max_iterations < 0) return "options.max_iterations must be >= 0";
    if (!(o.cost_tolerance >= Scalar(0))) return "options.cost_tolerance must be >= 0";
    if (!(o.control_tolerance >= Scalar(0))) return "options.control_tolerance must be >= 0";
    if (!(o.rounding_tolerance >= Scalar(0) && o.rounding_tolerance < inf))
      return "options.rounding_tolerance must be finite and >= 0";
    if (!(o.mu_initial >= Scalar(0) && o.mu_initial < inf))
      return "options.mu_initial must be finite and >= 0";
    if (!(o.mu_min > Scalar(0))) return "options.mu_min must be > 0";
    if (!(o.mu_max >= o.mu_min && o.mu_max < inf))
      return "options.mu_max must be finite and >= options.mu_min";
    if (!(o.mu_factor > Scalar(1) && o.mu_factor < inf))
      return "options.mu_factor must be finite and > 1";
    if (o.line_search_steps < 1) return "options.line_search_steps must be >= 1";
    if (!(o.line_search_factor > Scalar(0) && o.line_search_factor < Scalar(1)))
      return "options.line_search_factor must lie in (0, 1)";
    if (!(std::abs(o.acceptance_ratio) < inf)) return "options.acceptance_ratio must be finite";
    return nullptr;
  }

  Result<IlqrSummary<Scalar>> fail(Status status, const char* message) {
    summary_.converged_by = ConvergenceTest::None;
    summary_.regularization = schedule_.mu;
    return Result<IlqrSummary<Scalar>>(status, message, summary_);
  }

  // The end of a solve that returns a trajectory with its gains: with bounds, the tracking
  // gains of the policy come from the time-varying LQR along the returned nominal. `test` is
  // the convergence test that fired, None when max_iterations ran out.
  // The end of a solve: with bounds and `tracking`, the tracking LQR of `policy_gain` along the
  // nominal (whose expansion `stages_` holds).
  Result<IlqrSummary<Scalar>> finish(ConvergenceTest test, bool tracking = true) {
    tracking = tracking && bounded_;
    if (tracking) {
      if (const Outcome lqr = tracking_lqr(); !lqr.ok()) return fail(lqr.status(), lqr.message());
    }
    tracking_from_lqr_ = tracking;
    summary_.regularization = schedule_.mu;
    summary_.converged_by = test;
    if (test == ConvergenceTest::None)
      return Result<IlqrSummary<Scalar>>(Status::MaxIterations,
                                         "max_iterations reached before convergence", summary_);
    return Result<IlqrSummary<Scalar>>(summary_);
  }

  // After an accepted step: one more expansion and backward pass so that K and k belong to
  // the returned nominal (unless options.refresh_gains is off).
  template <class Dynamics, class Cost>
  Result<IlqrSummary<Scalar>> finalize(const Dynamics& f, const Cost& cost, ConvergenceTest test) {
    if (!options_.refresh_gains) return finish(test, false);
    expand(f, cost);
    if (const Outcome back = backward(f); !back.ok()) return fail(back.status(), back.message());
    return finish(test);
  }

  // Eq. 3.46 about the nominal: A_t, B_t from the map's own `jacobians` when it has one, by
  // differentiation of f otherwise; the cost expansion; c_t = 0. Non-finite entries are left
  // for the Riccati recursion to detect (it checks every stage it reads).
  template <class Dynamics, class Cost>
  void expand(const Dynamics& f, const Cost& cost) {
    for (Index t = 0; t < horizon_; ++t) {
      Stage& s = stages_[size(t)];
      jacobians(f, x_bar_[size(t)], u_bar_[size(t)], options_.differentiation, s.A, s.B);
      cost.stage_expansion(t, x_bar_[size(t)], u_bar_[size(t)], stage_cost_);
      s.Q = stage_cost_.Q;
      s.R = stage_cost_.R;
      s.S = stage_cost_.S;
      s.q = stage_cost_.q;
      s.r = stage_cost_.r;
      s.alpha = stage_cost_.value;
    }
    cost.terminal_expansion(x_bar_.back(), terminal_cost_);
  }

  // The three hooks of the Riccati recursion for both of its uses here (the backward pass and
  // the tracking LQR of bounded solves), as named types, so that the recursion is compiled once.
  // The stage data of the last expansion:
  struct StageAt {
    const Ilqr* solver;
    const Stage& operator()(Index t) const { return solver->stages_[size(t)]; }
  };
  // DDP's second-order dynamics terms Σ_i p_{t+1,i} ∇²f_i added to H (eq. 3.49) through a
  // pointer to the code for the dynamics type, or nothing when `add` is null:
  struct SecondOrderTerm {
    Ilqr* solver;
    const void* dynamics;
    void (*add)(Ilqr&, const void*, Index, Hamiltonian&, const StateVector&);
    template <class NextP>
    void operator()(Index t, Hamiltonian& H, const NextP&, const StateVector& p) const {
      if (add != nullptr) add(*solver, dynamics, t, H, p);
    }
  };
  // The gain step: the regularized one of the backward pass, or the Cholesky step with μI of the
  // tracking LQR:
  struct GainStep {
    Ilqr* solver;
    bool tracking;
    Scalar mu;
    Outcome operator()(Index t, const Hamiltonian& H, GainMatrix& K, InputVector& k) const {
      return tracking ? solver->tracking_gains(H, mu, K, k) : solver->gain_step(t, H, K, k);
    }
  };

  template <class Dynamics>
  static void add_second_order(Ilqr& self, const void* dynamics, Index t, Hamiltonian& H,
                               const StateVector& p) {
    const Dynamics& f = *static_cast<const Dynamics*>(dynamics);
    self.ddp_hessian_ = detail::dynamics_curvature_of<Scalar, Nx, Nu>(
        f, self.x_bar_[size(t)], self.u_bar_[size(t)], p, self.options_.differentiation);
    H.Hxx += self.ddp_hessian_.template topLeftCorner<Nx, Nx>();
    H.Hxu += self.ddp_hessian_.template topRightCorner<Nx, Nu>();
    H.Huu += self.ddp_hessian_.template bottomRightCorner<Nu, Nu>();
  }

  // Eq. 3.47 through the Riccati recursion, raising μ until the gain step succeeds.
  template <class Dynamics>
  Outcome backward(const Dynamics& f) {
    for (;;) {
      const Outcome out = riccati_.solve(
          StageAt{this}, terminal_cost_.Q, terminal_cost_.q, terminal_cost_.value,
          SecondOrderTerm{this, &f, options_.second_order ? &add_second_order<Dynamics> : nullptr},
          GainStep{this, false, Scalar(0)});
      if (out.ok()) return out;
      // With fixed sizes the recursion reports InvalidInput only for non-finite stage data:
      // the derivatives of f or of the cost at the nominal.
      if (out.status() == Status::InvalidInput)
        return {Status::NumericalFailure, "the expansion about the nominal is not finite"};
      if (!schedule_.increase(options_))
        return {Status::NotConvex,
                "the backward pass stayed indefinite up to the largest "
                "regularization"};
    }
  }

  // The regularized gain step: K = H̃uu⁻¹ H̃xuᵀ, k = H̃uu⁻¹ hu (unbounded), or the box QP of
  // control-limited DDP with the clamped rows of K zeroed (bounded).
  Outcome gain_step(Index t, const Hamiltonian& H, GainMatrix& K, InputVector& k) {
    const Stage& s = stages_[size(t)];
    Huu_reg_ = H.Huu;
    Hux_reg_ = H.Hxu.transpose();
    const Scalar mu = schedule_.mu;
    if (options_.regularization == Regularization::Control) {
      Huu_reg_.diagonal().array() += mu;
    } else if (mu > Scalar(0)) {
      Huu_reg_.noalias() += mu * (s.B.transpose() * s.B);
      Hux_reg_.noalias() += mu * (s.B.transpose() * s.A);
    }
    if (!bounded_) return cholesky_gains(H.hu, K, k);
    const InputVector& u = u_bar_[size(t)];
    const Outcome qp =
        box_qp_.solve(Huu_reg_, H.hu, lower_ - u, upper_ - u, InputVector(-k), options_.box_qp);
    if (qp.status() == Status::NotConvex || qp.status() == Status::InvalidInput) return qp;
    k = -box_qp_.solution();
    K = Hux_reg_;
    box_qp_.solve_free(K);
    return {};
  }

  // K = Huu_reg_⁻¹ Hux_reg_, k = Huu_reg_⁻¹ hu by Cholesky; NotConvex when Huu_reg_ is not
  // numerically positive definite (the policy of `cholesky_in_place`).
  Outcome cholesky_gains(const InputVector& hu, GainMatrix& K, InputVector& k) {
    huu_factor_ = Huu_reg_;
    if (!cholesky_in_place(huu_factor_)) return {Status::NotConvex, "Huu is not definite"};
    K = Hux_reg_;
    cholesky_solve_in_place(huu_factor_, K);
    k = hu;
    cholesky_solve_in_place(huu_factor_, k);
    return {};
  }

  // The tracking gains for bounded problems: the time-varying LQR of the linearization about
  // the returned nominal with the cost's Hessians as weights (eqs. 3.29–3.31 through the same
  // recursion, without bounds), K_t = (R + BᵀPB)⁻¹(Sᵀ + BᵀPA). Every row of the gain acts, also
  // at stages where the plan rides a bound; the policy clips its output to the box. If the
  // cost's Hessian makes Huu indefinite, μI is added with the same schedule; NotConvex beyond
  // mu_max.
  Outcome tracking_lqr() {
    MuSchedule schedule;
    for (;;) {
      const Outcome out = tracking_.solve(
          StageAt{this}, terminal_cost_.Q, terminal_cost_.q, terminal_cost_.value,
          SecondOrderTerm{this, nullptr, nullptr}, GainStep{this, true, schedule.mu});
      if (out.ok()) return out;
      if (!schedule.increase(options_))
        return {Status::NotConvex, "the tracking LQR along the limited trajectory is indefinite"};
    }
  }

  // The gain step of the tracking LQR: Cholesky with μI added to Huu.
  Outcome tracking_gains(const Hamiltonian& H, Scalar mu, GainMatrix& K, InputVector& k) {
    Huu_reg_ = H.Huu;
    Huu_reg_.diagonal().array() += mu;
    Hux_reg_ = H.Hxu.transpose();
    return cholesky_gains(H.hu, K, k);
  }

  // −ΔJ_expected(α) = α Σ huᵀk − ½α² Σ kᵀHuu k (positive for a descent step).
  Scalar expected_reduction(Scalar alpha) const {
    return alpha * riccati_.expected_linear() -
           Scalar(0.5) * alpha * alpha * riccati_.expected_quadratic();
  }

  // Rollout of eq. 3.48 with step α into the trial trajectory; false on a non-finite value.
  template <class Dynamics, class Cost>
  bool forward(const Dynamics& f, const Cost& cost, Scalar alpha, Scalar& J) {
    J = 0;
    StateVector x = x0_;
    for (Index t = 0; t < horizon_; ++t) {
      const auto i = size(t);
      x_new_[i] = x;
      InputVector u = u_bar_[i] - alpha * riccati_.k(t);
      u.noalias() -= riccati_.K(t) * (x - x_bar_[i]);
      u = u.cwiseMax(lower_).cwiseMin(upper_);
      u_new_[i] = u;
      J += cost.stage(t, x, u);
      x = f(x, u);
      if (!all_finite(x, J)) return false;
    }
    x_new_.back() = x;
    J += cost.terminal(x);
    return std::isfinite(J);
  }

  // The regularization schedule of Tassa, Erez and Todorov (2012), the only place it is
  // written: on failure Δ ← max(Δ₀, Δ·Δ₀), μ ← max(μ_min, μΔ), and `increase` returns false
  // once μ exceeds μ_max (the caller gives up); on success Δ ← min(1/Δ₀, Δ/Δ₀), μ ← μΔ, or 0
  // below μ_min.
  struct MuSchedule {
    Scalar mu = 0;
    Scalar delta = 1;
    bool increase(const IlqrOptions<Scalar>& o) {
      delta = std::max(o.mu_factor, delta * o.mu_factor);
      mu = std::max(o.mu_min, mu * delta);
      return mu <= o.mu_max;
    }
    void decrease(const IlqrOptions<Scalar>& o) {
      delta = std::min(Scalar(1) / o.mu_factor, delta / o.mu_factor);
      mu = mu * delta >= o.mu_min ? mu * delta : Scalar(0);
    }
  };

  Index horizon_;
  bool valid_;
  IlqrOptions<Scalar> options_;
  RiccatiRecursion<Scalar, Nx, Nu> riccati_;
  RiccatiRecursion<Scalar, Nx, Nu> tracking_;  // the tracking LQR of bounded solves
  bool tracking_from_lqr_ = false;
  States x_bar_;
  Inputs u_bar_;
  States x_new_;
  Inputs u_new_;
  std::vector<Stage, Eigen::aligned_allocator<Stage>> stages_;
  StageCostExpansion<Scalar, Nx, Nu> stage_cost_;
  TerminalCostExpansion<Scalar, Nx> terminal_cost_;
  Matrix<Scalar, size_sum(Nx, Nu), size_sum(Nx, Nu)> ddp_hessian_;
  Matrix<Scalar, Nu, Nu> Huu_reg_;
  Matrix<Scalar, Nu, Nx> Hux_reg_;
  Matrix<Scalar, Nu, Nu> huu_factor_;
  BoxQp<Scalar, Nu> box_qp_;
  InputVector lower_;
  InputVector upper_;
  bool bounded_ = false;
  StateVector x0_ = StateVector::Zero();
  MuSchedule schedule_;
  std::vector<IlqrIteration<Scalar>> log_;
  IlqrSummary<Scalar> summary_;
};

}  // namespace ctrl
