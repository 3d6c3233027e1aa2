#pragma once
/// \file
/// Constrained iLQR/DDP by the augmented Lagrangian (ALTRO's outer loop: Howell, Jackson and
/// Manchester 2019; the method of multipliers of Nocedal and Wright, ch. 17):
///
///     minimize h(x_N) + Σ_{t<N} g_t(x_t, u_t)
///     subject to x_{t+1} = f(x_t, u_t),  lower ≤ u_t ≤ upper,
///                c_t(x_t, u_t) ≤ 0,  d_t(x_t, u_t) = 0  (t < N),
///                c_N(x_N) ≤ 0,  d_N(x_N) = 0.
///
/// The constraints are a functor of `ctrl/ilqr/constraints.hpp`. Each outer iteration solves the
/// unconstrained problem whose cost is the user's cost plus the augmented-Lagrangian terms
/// (`AugmentedLagrangianCost`) with the library's `Ilqr` — the same solver, unchanged, with its
/// box limits on u kept as box limits — then updates the multipliers (λ ← max(0, λ + ρc) for an
/// inequality, ν ← ν + ρd for an equality, clipped to ±multiplier_max) and, when the violation
/// did not shrink enough, the penalty ρ (times penalty_factor, up to penalty_max).
///
/// Costs are the ½-weighted ones of docs/conventions.md; the reported cost is the user's J
/// without the augmented-Lagrangian terms.

#include <Eigen/StdVector>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/ilqr/constraints.hpp"
#include "ctrl/ilqr/cost.hpp"
#include "ctrl/ilqr/ilqr.hpp"

namespace ctrl {

/// Settings of `ConstrainedIlqr::solve`. `solve` fails with `InvalidInput`, naming the member,
/// when a setting is outside the range its comment gives.
template <typename Scalar>
struct ConstrainedIlqrOptions {
  /// Settings of every inner iLQR/DDP solve (`second_order` selects DDP); checked by `Ilqr`.
  IlqrOptions<Scalar> inner;
  /// Outer iterations (inner solve + multiplier update) before `MaxIterations`; ≥ 1.
  Index max_outer_iterations = 30;
  /// A solution is feasible when no inequality exceeds 0, and no equality differs from 0, by
  /// more than this (absolute, in the constraints' units); default √ε (1.5e-8 for double);
  /// finite, ≥ 0.
  Scalar constraint_tolerance = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// Penalty ρ of the first outer iteration; finite, > 0.
  Scalar penalty_initial = Scalar(1);
  /// ρ grows by this factor after an outer iteration whose violation exceeds violation_ratio
  /// times the previous one; finite, > 1.
  Scalar penalty_factor = Scalar(10);
  /// The penalty cap, 1/√ε (6.7e7 for double), which bounds the inner problems' conditioning
  /// (ρ·ε ≤ √ε relative to unit weights); finite, ≥ penalty_initial.
  Scalar penalty_max = Scalar(1) / std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// Multipliers are clipped to [−multiplier_max, multiplier_max] (inequalities to
  /// [0, multiplier_max]), default 1/√ε; finite, > 0. With the penalty at its cap, a multiplier
  /// that reaches this bound ends the solve as `Infeasible`: the multipliers of a feasible
  /// problem converge, while those of an infeasible one grow by ρ times the violation each
  /// outer iteration without bound.
  Scalar multiplier_max = Scalar(1) / std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// The penalty stays when the violation fell to this fraction of the previous outer
  /// iteration's (the multiplier update is then doing the work); in (0, 1].
  Scalar violation_ratio = Scalar(0.25);
  /// Wall-clock budget of one solve in seconds; 0 means none. It is checked after each outer
  /// iteration, so a solve overruns it by at most one inner solve (bound that by
  /// inner.max_iterations); the first outer iteration always runs. Status `TimeLimit` when it
  /// is spent before convergence; finite, ≥ 0.
  Scalar time_limit = Scalar(0);
};

/// Lagrange multipliers of the constraints: λ_t ≥ 0 of the stage inequalities, ν_t of the stage
/// equalities (N entries each, t = 0..N−1), and those of the terminal constraints. The solver
/// keeps them between solves (warm start); a caller may set them before a solve.
template <typename Scalar, int Ni, int Ne, int Nti, int Nte>
struct ConstraintMultipliers {
  /// λ_t of the stage inequalities.
  std::vector<Vector<Scalar, Ni>, Eigen::aligned_allocator<Vector<Scalar, Ni>>> inequality;
  /// ν_t of the stage equalities.
  std::vector<Vector<Scalar, Ne>, Eigen::aligned_allocator<Vector<Scalar, Ne>>> equality;
  Vector<Scalar, Nti> terminal_inequality = Vector<Scalar, Nti>::Zero();  ///< λ_N ≥ 0
  Vector<Scalar, Nte> terminal_equality = Vector<Scalar, Nte>::Zero();    ///< ν_N

  /// Zero multipliers for `horizon` stages.
  explicit ConstraintMultipliers(Index horizon = 0)
      : inequality(static_cast<std::size_t>(std::max<Index>(horizon, 0)),
                   Vector<Scalar, Ni>::Zero()),
        equality(static_cast<std::size_t>(std::max<Index>(horizon, 0)),
                 Vector<Scalar, Ne>::Zero()) {}

  /// Sets every multiplier to zero (a cold start).
  void set_zero() {
    for (auto& l : inequality)
      l.setZero();
    for (auto& n : equality)
      n.setZero();
    terminal_inequality.setZero();
    terminal_equality.setZero();
  }
};

namespace detail {

/// g += Aᵀw (when g is not null) and G += Aᵀ diag(h) B for column-major A (nc × na), B (nc × nb)
/// and G (na × nb): the gradient and Gauss–Newton Hessian of the augmented-Lagrangian terms.
/// Plain loops on run-time sizes, so that it is compiled once per scalar type rather than once
/// per block size (these products are a few dozen flops).
template <typename Scalar>
void add_gauss_newton(Index nc, Index na, Index nb, const Scalar* A, const Scalar* B,
                      const Scalar* w, const Scalar* h, Scalar* g, Scalar* G) {
  for (Index k = 0; k < nc; ++k) {
    if (g != nullptr)
      for (Index i = 0; i < na; ++i)
        g[i] += A[k + i * nc] * w[k];
    if (h[k] == Scalar(0)) continue;
    for (Index j = 0; j < nb; ++j) {
      const Scalar hb = h[k] * B[k + j * nc];
      for (Index i = 0; i < na; ++i)
        G[i + j * na] += A[k + i * nc] * hb;
    }
  }
}

}  // namespace detail

/// The user's cost plus the augmented-Lagrangian terms of the constraints, as a cost type of
/// `ilqr/cost.hpp` for `Ilqr` (the inner solve of `ConstrainedIlqr`):
///
///     g̃_t = g_t + Σ_i ψ(c_t,i, λ_t,i, ρ) + Σ_j (ν_t,j d_t,j + ½ ρ d_t,j²),   h̃ likewise,
///
/// with the Powell–Hestenes–Rockafellar term of an inequality c ≤ 0 (Nocedal and Wright, §17.4,
/// written for c ≤ 0 and the penalty ρ), continuously differentiable:
///
///     ψ(c, λ, ρ) = λc + ½ρc²  when λ + ρc > 0,   −λ²/(2ρ)  otherwise.
///
/// The expansions add the exact gradient, Cᵀ max(0, λ + ρc) and Cᵀ(ν + ρd), and the
/// Gauss–Newton Hessian ρ CᵀC over the active inequalities and the equalities (the constraints'
/// own curvature is left out, so the added Hessian is positive semidefinite). C is the
/// constraint Jacobian of `ctrl/ilqr/constraints.hpp`. A NaN constraint value gives a NaN cost
/// (the inner solver rejects that step), never a silently inactive term.
///
/// The constraint set's type is not a template parameter: the constructor stores a pointer to
/// the code for it, so `Ilqr::solve` is compiled once per dynamics and cost, whatever the
/// constraints. Holds references: the cost, constraints and multipliers must outlive it.
template <typename Scalar, int Nx, int Nu, int Ni, int Ne, int Nti, int Nte, class Cost>
class AugmentedLagrangianCost {
 public:
  using StateVector = Vector<Scalar, Nx>;                               ///< a state x
  using InputVector = Vector<Scalar, Nu>;                               ///< an input u
  using Multipliers = ConstraintMultipliers<Scalar, Ni, Ne, Nti, Nte>;  ///< λ, ν

  /// The augmented Lagrangian of `cost` and `constraints` (a constraint set of
  /// `ctrl/ilqr/constraints.hpp` with these counts) with the given multipliers and penalty
  /// ρ > 0.
  template <class Constraints>
  AugmentedLagrangianCost(const Cost& cost, const Constraints& constraints,
                          const Multipliers& multipliers, Scalar penalty)
      : cost_(cost),
        constraints_(&constraints),
        multipliers_(multipliers),
        rho_(penalty),
        stage_terms_(&stage_terms<Constraints>),
        terminal_terms_(&terminal_terms<Constraints>) {
    static_assert(detail::check_constraints<Constraints, Scalar, Nx, Nu, Ni, Ne, Nti, Nte>());
  }

  /// The user cost's `validate`.
  Outcome validate(Index horizon) const { return cost_.validate(horizon); }

  /// g̃_t(x, u).
  Scalar stage(Index t, const StateVector& x, const InputVector& u) const {
    return cost_.stage(t, x, u) + stage_terms_(*this, t, x, u, nullptr);
  }

  /// h̃(x).
  Scalar terminal(const StateVector& x) const {
    return cost_.terminal(x) + terminal_terms_(*this, x, nullptr);
  }

  /// The user cost's expansion plus the gradient and Gauss–Newton Hessian of the terms.
  void stage_expansion(Index t, const StateVector& x, const InputVector& u,
                       StageCostExpansion<Scalar, Nx, Nu>& e) const {
    cost_.stage_expansion(t, x, u, e);
    e.value += stage_terms_(*this, t, x, u, &e);
  }

  /// The user cost's terminal expansion plus the terms of the terminal constraints.
  void terminal_expansion(const StateVector& x, TerminalCostExpansion<Scalar, Nx>& e) const {
    cost_.terminal_expansion(x, e);
    e.value += terminal_terms_(*this, x, &e);
  }

 private:
  using StageTerms = Scalar (*)(const AugmentedLagrangianCost&, Index, const StateVector&,
                                const InputVector&, StageCostExpansion<Scalar, Nx, Nu>*);
  using TerminalTerms = Scalar (*)(const AugmentedLagrangianCost&, const StateVector&,
                                   TerminalCostExpansion<Scalar, Nx>*);

  static constexpr bool is_inequality(ConstraintKind kind) {
    return kind == ConstraintKind::Inequality || kind == ConstraintKind::TerminalInequality;
  }

  // The terms of the stage constraints at (t, x, u); with e, their gradient and Gauss–Newton
  // Hessian are added to it.
  template <class C>
  static Scalar stage_terms(const AugmentedLagrangianCost& self, Index t, const StateVector& x,
                            const InputVector& u, StageCostExpansion<Scalar, Nx, Nu>* e) {
    const C& constraints = *static_cast<const C*>(self.constraints_);
    const auto i = static_cast<std::size_t>(t);
    Scalar value = 0;
    if constexpr (Ni > 0)
      value += self.template stage_kind<ConstraintKind::Inequality, Ni>(
          constraints, t, x, u, self.multipliers_.inequality[i], e);
    if constexpr (Ne > 0)
      value += self.template stage_kind<ConstraintKind::Equality, Ne>(
          constraints, t, x, u, self.multipliers_.equality[i], e);
    (void)constraints;
    (void)i;
    return value;
  }

  template <class C>
  static Scalar terminal_terms(const AugmentedLagrangianCost& self, const StateVector& x,
                               TerminalCostExpansion<Scalar, Nx>* e) {
    const C& constraints = *static_cast<const C*>(self.constraints_);
    Scalar value = 0;
    if constexpr (Nti > 0)
      value += self.template terminal_kind<ConstraintKind::TerminalInequality, Nti>(
          constraints, x, self.multipliers_.terminal_inequality, e);
    if constexpr (Nte > 0)
      value += self.template terminal_kind<ConstraintKind::TerminalEquality, Nte>(
          constraints, x, self.multipliers_.terminal_equality, e);
    (void)constraints;
    return value;
  }

  // Σ ψ(c_k, λ_k, ρ) of inequalities or Σ ν_k d_k + ½ρ d_k² of equalities; with w and h, also
  // the gradient w = ∂/∂c and the Gauss–Newton weights h (ρ or 0). An inequality is inactive
  // only when λ + ρc ≤ 0 holds, so a NaN takes the active branch and propagates.
  template <ConstraintKind Kind, int Nc>
  Scalar terms(const Vector<Scalar, Nc>& c, const Vector<Scalar, Nc>& m, Scalar* w,
               Scalar* h) const {
    Scalar value = 0;
    for (Index k = 0; k < Nc; ++k) {
      const Scalar s = m(k) + rho_ * c(k);
      const bool inactive = is_inequality(Kind) && s <= Scalar(0);
      if (inactive)
        value -= m(k) * m(k) / (Scalar(2) * rho_);
      else
        value += c(k) * (m(k) + Scalar(0.5) * rho_ * c(k));
      if (w != nullptr) {
        w[k] = inactive ? Scalar(0) : s;
        h[k] = inactive ? Scalar(0) : rho_;
      }
    }
    return value;
  }

  template <ConstraintKind Kind, int Nc, class C>
  Scalar stage_kind(const C& constraints, Index t, const StateVector& x, const InputVector& u,
                    const Vector<Scalar, Nc>& m, StageCostExpansion<Scalar, Nx, Nu>* e) const {
    if (e == nullptr) {
      const Vector<Scalar, Nc> c = detail::stage_constraint_value<Kind>(constraints, t, x, u);
      return terms<Kind, Nc>(c, m, nullptr, nullptr);
    }
    Vector<Scalar, Nc> c, w, h;
    Matrix<Scalar, Nc, Nx> Cx;
    Matrix<Scalar, Nc, Nu> Cu;
    stage_constraint_jacobians<Kind>(constraints, t, x, u, c, Cx, Cu);
    const Scalar value = terms<Kind, Nc>(c, m, w.data(), h.data());
    detail::add_gauss_newton(Nc, Nx, Nx, Cx.data(), Cx.data(), w.data(), h.data(), e->q.data(),
                             e->Q.data());
    detail::add_gauss_newton(Nc, Nu, Nu, Cu.data(), Cu.data(), w.data(), h.data(), e->r.data(),
                             e->R.data());
    detail::add_gauss_newton(Nc, Nx, Nu, Cx.data(), Cu.data(), w.data(), h.data(),
                             static_cast<Scalar*>(nullptr), e->S.data());
    return value;
  }

  template <ConstraintKind Kind, int Nc, class C>
  Scalar terminal_kind(const C& constraints, const StateVector& x, const Vector<Scalar, Nc>& m,
                       TerminalCostExpansion<Scalar, Nx>* e) const {
    if (e == nullptr) {
      const Vector<Scalar, Nc> c = detail::terminal_constraint_value<Kind>(constraints, x);
      return terms<Kind, Nc>(c, m, nullptr, nullptr);
    }
    Vector<Scalar, Nc> c, w, h;
    Matrix<Scalar, Nc, Nx> Cx;
    terminal_constraint_jacobian<Kind>(constraints, x, c, Cx);
    const Scalar value = terms<Kind, Nc>(c, m, w.data(), h.data());
    detail::add_gauss_newton(Nc, Nx, Nx, Cx.data(), Cx.data(), w.data(), h.data(), e->q.data(),
                             e->Q.data());
    return value;
  }

  const Cost& cost_;
  const void* constraints_;
  const Multipliers& multipliers_;
  Scalar rho_;
  StageTerms stage_terms_;
  TerminalTerms terminal_terms_;
};

/// One outer iteration of `ConstrainedIlqr::solve`.
template <typename Scalar>
struct ConstrainedIlqrIteration {
  Index iteration = 0;               ///< 1-based outer iteration number
  Index inner_iterations = 0;        ///< accepted steps of this inner solve
  Status inner_status = Status::Ok;  ///< status of this inner solve
  Scalar cost = 0;                   ///< the user's J of the inner solution
  Scalar lagrangian = 0;             ///< the augmented-Lagrangian cost it minimized
  Scalar violation = 0;              ///< max constraint violation of the inner solution
  Scalar penalty = 0;                ///< ρ of this inner solve
  Scalar multiplier = 0;             ///< largest |multiplier| after the update
};

/// Summary of a constrained solve: the value of the `Result` that `ConstrainedIlqr::solve`
/// returns, on success and on failure alike. It describes the returned trajectory.
template <typename Scalar>
struct ConstrainedIlqrSummary {
  Index outer_iterations = 0;  ///< inner solves run
  Index iterations = 0;        ///< accepted inner iLQR/DDP steps, summed over the inner solves
  Scalar cost = 0;             ///< the user's J of the returned trajectory
  Scalar violation = 0;        ///< its max constraint violation
  Scalar penalty = 0;          ///< ρ of the last inner solve
  /// On success, the test that ended the last inner solve; `ConvergenceTest::None` on failure.
  ConvergenceTest converged_by = ConvergenceTest::None;
};

/// Constrained iLQR/DDP by the augmented Lagrangian, with storage for a horizon of N stages and
/// fixed sizes: Nx states, Nu inputs, Ni stage inequalities, Ne stage equalities, Nti terminal
/// inequalities and Nte terminal equalities (see the file comment for the problem and
/// `ctrl/ilqr/constraints.hpp` for the constraint functor).
///
/// The inner solver is an `Ilqr<Scalar, Nx, Nu>` (`inner()`), which holds the box limits on u,
/// the last inner nominal and its gains (`inner().policy(dt)` is the tracking policy of the last
/// inner solve). All storage — the inner solver, the multipliers, the returned trajectory and
/// the log (capacity max_outer_iterations) — is allocated at construction, so a solve allocates
/// nothing. With no constraints (all four counts 0, `NoConstraints`) a solve is one inner solve
/// and returns exactly `Ilqr`'s result.
///
/// Warm start: the multipliers and the inner ū are kept between solves; a solve without a guess
/// starts from them, and `shift` moves both one stage earlier for receding-horizon use. The
/// penalty starts at `penalty_initial` in every solve.
template <typename Scalar, int Nx, int Nu, int Ni, int Ne = 0, int Nti = 0, int Nte = 0>
class ConstrainedIlqr {
  static_assert(Nx != Dynamic && Nu != Dynamic && Ni != Dynamic && Ne != Dynamic &&
                    Nti != Dynamic && Nte != Dynamic,
                "ConstrainedIlqr works with fixed sizes");
  static_assert(Ni >= 0 && Ne >= 0 && Nti >= 0 && Nte >= 0, "constraint counts are >= 0");

 public:
  using Inner = Ilqr<Scalar, Nx, Nu>;                                   ///< the inner solver
  using StateVector = Vector<Scalar, Nx>;                               ///< a state x
  using InputVector = Vector<Scalar, Nu>;                               ///< an input u
  using States = typename Inner::States;                                ///< x_0..x_N
  using Inputs = typename Inner::Inputs;                                ///< u_0..u_{N−1}
  using Multipliers = ConstraintMultipliers<Scalar, Ni, Ne, Nti, Nte>;  ///< λ, ν
  using Options = ConstrainedIlqrOptions<Scalar>;                       ///< settings
  using Summary = ConstrainedIlqrSummary<Scalar>;                       ///< value of a solve
  using Iteration = ConstrainedIlqrIteration<Scalar>;                   ///< log entry

  /// Storage for `horizon` ≥ 1 stages (a smaller horizon makes every solve fail with
  /// `InvalidInput`); multipliers zero, no input bounds, ū ≡ 0.
  explicit ConstrainedIlqr(Index horizon, const Options& options = {})
      : horizon_(std::max<Index>(horizon, 0)),
        options_(options),
        inner_(horizon, options.inner),
        multipliers_(horizon_),
        x_(size(horizon_ + 1), StateVector::Zero()),
        u_(size(horizon_), InputVector::Zero()) {
    log_.reserve(size(std::max<Index>(options.max_outer_iterations, 0)));
  }

  /// Replaces the options (the inner solver's too); the logs keep room for the new caps (this
  /// allocates when a cap grows). `InvalidInput`, naming the member, when a setting is out of its
  /// range; the options are stored anyway, and solves fail the same way until valid ones are set.
  Outcome set_options(const Options& options) {
    options_ = options;
    log_.reserve(size(std::max<Index>(options.max_outer_iterations, 0)));
    if (const Outcome inner = inner_.set_options(options.inner); !inner.ok()) return inner;
    if (const char* bad = invalid_option(options)) return {Status::InvalidInput, bad};
    return {};
  }
  /// The options of the next solve.
  const Options& options() const { return options_; }

  /// Box bounds lower ≤ u_t ≤ upper at every stage, kept as box limits of the inner solver
  /// (`Ilqr::set_input_bounds`, whose statuses it returns).
  Outcome set_input_bounds(const InputVector& lower, const InputVector& upper) {
    return inner_.set_input_bounds(lower, upper);
  }

  /// Solves the constrained problem for the map f, the cost and the constraints from x0,
  /// starting from the guess u_guess (N inputs, projected into the bounds) and the stored
  /// multipliers.
  ///
  /// Statuses: `Ok` when the last inner solve converged and the returned trajectory's violation
  /// is at most constraint_tolerance, with finite cost and values (the certificate checked
  /// before success is reported). `InvalidInput` (an option out of range, multipliers of the
  /// wrong length, not finite or a negative inequality multiplier, and every `InvalidInput` of
  /// `Ilqr::solve`: x0, the guess, the bounds, the cost; the message names the argument).
  /// `Infeasible` when, with the penalty at penalty_max, a multiplier reaches multiplier_max.
  /// `TimeLimit` when options.time_limit seconds have passed after an outer iteration that did
  /// not converge (and before the last one).
  /// `MaxIterations` when max_outer_iterations outer iterations end without a feasible converged
  /// solution. `NumericalFailure` and `NotConvex` when an inner solve fails so: a constraint value
  /// that is NaN along the trajectory ("a constraint is not finite along the trajectory"), a NaN
  /// constraint Jacobian (the inner solver's "the expansion about the nominal is not finite"), a
  /// NaN cost. On every failure the returned trajectory (`states`, `inputs`, the summary) is the
  /// outer iterate of smallest violation (the later one on ties), finite, or the previous contents
  /// when no inner solve produced one; `converged_by` is then `None`.
  template <class Dynamics, class Cost, class Constraints>
  Result<Summary> solve(const Dynamics& f, const Cost& cost, const Constraints& constraints,
                        const StateVector& x0, const Inputs& u_guess) {
    return run(f, cost, constraints, x0, &u_guess);
  }

  /// Solves from x0 starting from the inner solver's stored ū and the stored multipliers (warm
  /// start). Statuses as for the solve with a guess.
  template <class Dynamics, class Cost, class Constraints>
  Result<Summary> solve(const Dynamics& f, const Cost& cost, const Constraints& constraints,
                        const StateVector& x0) {
    return run(f, cost, constraints, x0, nullptr);
  }

  /// The max constraint violation of a trajectory: the largest of max(c, 0) over the
  /// inequalities and |d| over the equalities, stage and terminal; 0 without constraints. NaN
  /// when a constraint value is NaN. x holds N+1 states, u N inputs (precondition).
  template <class Constraints>
  static Scalar max_violation(const Constraints& constraints, const States& x, const Inputs& u) {
    static_assert(detail::check_constraints<Constraints, Scalar, Nx, Nu, Ni, Ne, Nti, Nte>());
    Scalar v = 0;
    const Index n = static_cast<Index>(u.size());
    for (Index t = 0; t < n; ++t) {
      if constexpr (Ni > 0)
        v = worse(v, constraints.inequality(t, x[size(t)], u[size(t)]).maxCoeff());
      if constexpr (Ne > 0)
        v = worse(v, constraints.equality(t, x[size(t)], u[size(t)]).cwiseAbs().maxCoeff());
    }
    if constexpr (Nti > 0) v = worse(v, constraints.terminal_inequality(x[size(n)]).maxCoeff());
    if constexpr (Nte > 0)
      v = worse(v, constraints.terminal_equality(x[size(n)]).cwiseAbs().maxCoeff());
    return v;
  }

  /// Moves the inner ū, the stored trajectory and the multipliers one stage earlier for
  /// receding-horizon use (the last entries repeated); the next solve without a guess starts
  /// there.
  void shift() {
    if (horizon_ < 1) return;
    inner_.shift();
    shift_entries(u_);
    shift_entries(x_);
    shift_entries(multipliers_.inequality);
    shift_entries(multipliers_.equality);
  }

  /// The multipliers: those of the last solve, or what the caller set (warm start).
  Multipliers& multipliers() { return multipliers_; }
  /// The multipliers, read-only.
  const Multipliers& multipliers() const { return multipliers_; }

  /// Number of stages N.
  Index horizon() const { return horizon_; }
  /// State x_t of the returned trajectory, t = 0..N.
  const StateVector& x_bar(Index t) const { return x_[size(t)]; }
  /// Input u_t of the returned trajectory, t = 0..N−1.
  const InputVector& u_bar(Index t) const { return u_[size(t)]; }
  /// The returned states x_0..x_N.
  const States& states() const { return x_; }
  /// The returned inputs u_0..u_{N−1}.
  const Inputs& inputs() const { return u_; }
  /// The inner solver: its nominal, gains and policy are those of the last inner solve (the
  /// returned trajectory after a success).
  const Inner& inner() const { return inner_; }
  /// One entry per outer iteration of the last solve.
  const std::vector<Iteration>& log() const { return log_; }
  /// Summary of the last solve.
  const Summary& summary() const { return summary_; }

  /// Prints the outer log as a table (iteration, inner steps, cost, violation, ρ, max |λ|).
  void print_log(std::FILE* out) const {
    std::fprintf(out, "%5s %6s %16s %12s %10s %10s %s\n", "outer", "inner", "cost", "violation",
                 "penalty", "max|mult|", "inner status");
    for (const auto& e : log_)
      std::fprintf(out, "%5lld %6lld %16.9g %12.4g %10.3g %10.3g %s\n",
                   static_cast<long long>(e.iteration), static_cast<long long>(e.inner_iterations),
                   static_cast<double>(e.cost), static_cast<double>(e.violation),
                   static_cast<double>(e.penalty), static_cast<double>(e.multiplier),
                   to_string(e.inner_status));
  }

 private:
  static std::size_t size(Index i) { return static_cast<std::size_t>(i); }

  // max that lets NaN through (std::max(v, NaN) would drop it).
  static Scalar worse(Scalar v, Scalar c) { return (c > v || std::isnan(c)) ? c : v; }

  template <class Entries>
  static void shift_entries(Entries& e) {
    if (e.size() < 2) return;
    std::rotate(e.begin(), e.begin() + 1, e.end());
    e.back() = e[e.size() - 2];
  }

  // The first option out of its documented range, as a message naming it; null when all are
  // valid. The comparisons are written so that NaN fails them.
  static const char* invalid_option(const Options& o) {
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    if (o.max_outer_iterations < 1) return "options.max_outer_iterations must be >= 1";
    if (!(o.constraint_tolerance >= Scalar(0) && o.constraint_tolerance < inf))
      return "options.constraint_tolerance must be finite and >= 0";
    if (!(o.penalty_initial > Scalar(0) && o.penalty_initial < inf))
      return "options.penalty_initial must be finite and > 0";
    if (!(o.penalty_factor > Scalar(1) && o.penalty_factor < inf))
      return "options.penalty_factor must be finite and > 1";
    if (!(o.penalty_max >= o.penalty_initial && o.penalty_max < inf))
      return "options.penalty_max must be finite and >= options.penalty_initial";
    if (!(o.multiplier_max > Scalar(0) && o.multiplier_max < inf))
      return "options.multiplier_max must be finite and > 0";
    if (!(o.violation_ratio > Scalar(0) && o.violation_ratio <= Scalar(1)))
      return "options.violation_ratio must lie in (0, 1]";
    if (!(o.time_limit >= Scalar(0) && o.time_limit < inf))
      return "options.time_limit must be finite and >= 0";
    return nullptr;
  }

  // The first problem with the stored multipliers, as a message; null when they are usable.
  const char* invalid_multipliers() const {
    const Scalar cap = options_.multiplier_max;
    if (static_cast<Index>(multipliers_.inequality.size()) != horizon_ ||
        static_cast<Index>(multipliers_.equality.size()) != horizon_)
      return "multipliers must hold N stage entries";
    for (const auto& l : multipliers_.inequality)
      if (!(l.array() >= Scalar(0)).all() || !(l.array() <= cap).all())
        return "inequality multipliers must lie in [0, options.multiplier_max]";
    if (!(multipliers_.terminal_inequality.array() >= Scalar(0)).all() ||
        !(multipliers_.terminal_inequality.array() <= cap).all())
      return "inequality multipliers must lie in [0, options.multiplier_max]";
    for (const auto& n : multipliers_.equality)
      if (!(n.array().abs() <= cap).all())
        return "equality multipliers must lie in [-options.multiplier_max, "
               "options.multiplier_max]";
    if (!(multipliers_.terminal_equality.array().abs() <= cap).all())
      return "equality multipliers must lie in [-options.multiplier_max, options.multiplier_max]";
    return nullptr;
  }

  Result<Summary> fail(Status status, const char* message) {
    summary_.converged_by = ConvergenceTest::None;
    return Result<Summary>(status, message, summary_);
  }

  // λ ← clamp(max(0, λ + ρc)) for inequalities, ν ← clamp(ν + ρd) for equalities, at the inner
  // solution. Returns the largest |multiplier|; sets `clipped` when one reached the cap.
  template <class Constraints>
  Scalar update_multipliers(const Constraints& constraints, bool& clipped) {
    const Scalar rho = penalty_;
    const Scalar cap = options_.multiplier_max;
    Scalar largest = 0;
    clipped = false;
    const auto update = [&](auto& m, const auto& c, bool inequality) {
      for (Index k = 0; k < m.size(); ++k) {
        Scalar v = m(k) + rho * c(k);
        if (inequality) v = std::max(v, Scalar(0));
        if (v > cap || v < -cap) clipped = true;
        v = std::min(std::max(v, -cap), cap);
        m(k) = v;
        largest = std::max(largest, std::abs(v));
      }
    };
    const States& x = inner_.states();
    const Inputs& u = inner_.inputs();
    for (Index t = 0; t < horizon_; ++t) {
      if constexpr (Ni > 0)
        update(multipliers_.inequality[size(t)], constraints.inequality(t, x[size(t)], u[size(t)]),
               true);
      if constexpr (Ne > 0)
        update(multipliers_.equality[size(t)], constraints.equality(t, x[size(t)], u[size(t)]),
               false);
    }
    if constexpr (Nti > 0)
      update(multipliers_.terminal_inequality, constraints.terminal_inequality(x.back()), true);
    if constexpr (Nte > 0)
      update(multipliers_.terminal_equality, constraints.terminal_equality(x.back()), false);
    return largest;
  }

  // The user's J along the inner solver's nominal, summed as `Ilqr` sums it.
  template <class Cost>
  Scalar user_cost(const Cost& cost) const {
    const States& x = inner_.states();
    const Inputs& u = inner_.inputs();
    Scalar J = 0;
    for (Index t = 0; t < horizon_; ++t)
      J += cost.stage(t, x[size(t)], u[size(t)]);
    return J + cost.terminal(x.back());
  }

  bool inner_trajectory_finite() const {
    for (const auto& x : inner_.states())
      if (!x.allFinite()) return false;
    for (const auto& u : inner_.inputs())
      if (!u.allFinite()) return false;
    return true;
  }

  void keep_inner_trajectory(Scalar cost, Scalar violation) {
    std::copy(inner_.states().begin(), inner_.states().end(), x_.begin());
    std::copy(inner_.inputs().begin(), inner_.inputs().end(), u_.begin());
    summary_.cost = cost;
    summary_.violation = violation;
  }

  static constexpr bool unconstrained = Ni == 0 && Ne == 0 && Nti == 0 && Nte == 0;

  // One inner solve of the augmented Lagrangian with the current multipliers and penalty, from
  // the guess or warm-started. Without constraints the user's cost is passed as it is, so the
  // solve is the very `Ilqr::solve` a caller of `Ilqr` runs (same instantiation, same result).
  template <class Dynamics, class Cost, class Constraints>
  Result<IlqrSummary<Scalar>> inner_solve(const Dynamics& f, const Cost& cost,
                                          const Constraints& constraints, const StateVector& x0,
                                          const Inputs* u_guess) {
    if constexpr (unconstrained) {
      (void)constraints;
      return u_guess != nullptr ? inner_.solve(f, cost, x0, *u_guess) : inner_.solve(f, cost, x0);
    } else {
      using AlCost = AugmentedLagrangianCost<Scalar, Nx, Nu, Ni, Ne, Nti, Nte, Cost>;
      const AlCost al(cost, constraints, multipliers_, penalty_);
      return u_guess != nullptr ? inner_.solve(f, al, x0, *u_guess) : inner_.solve(f, al, x0);
    }
  }

  template <class Dynamics, class Cost, class Constraints>
  Result<Summary> run(const Dynamics& f, const Cost& cost, const Constraints& constraints,
                      const StateVector& x0, const Inputs* u_guess) {
    static_assert(detail::check_constraints<Constraints, Scalar, Nx, Nu, Ni, Ne, Nti, Nte>());
    log_.clear();
    summary_ = Summary{};
    if (horizon_ < 1) return fail(Status::InvalidInput, "the horizon must be at least 1");
    if (const char* bad = invalid_option(options_)) return fail(Status::InvalidInput, bad);
    if (const char* bad = invalid_multipliers()) return fail(Status::InvalidInput, bad);
    // The clock is read only under a time budget; the elapsed time is compared in Scalar.
    using Clock = std::chrono::steady_clock;
    const bool timed = options_.time_limit > Scalar(0);
    const Clock::time_point clock_start = timed ? Clock::now() : Clock::time_point();
    penalty_ = options_.penalty_initial;
    summary_.penalty = penalty_;
    Scalar best = std::numeric_limits<Scalar>::infinity();
    Scalar previous = std::numeric_limits<Scalar>::infinity();
    for (Index outer = 1; outer <= options_.max_outer_iterations; ++outer) {
      if (timed && outer > 1 &&
          std::chrono::duration<Scalar>(Clock::now() - clock_start).count() > options_.time_limit)
        return fail(Status::TimeLimit, "options.time_limit ran out before convergence");
      const Result<IlqrSummary<Scalar>> inner =
          inner_solve(f, cost, constraints, x0, outer == 1 ? u_guess : nullptr);
      summary_.outer_iterations = outer;
      summary_.iterations += inner->iterations;
      summary_.penalty = penalty_;
      const Status status = inner.status();
      if (status != Status::Ok && status != Status::MaxIterations) {
        // Name the constraints when they are what broke the inner solve.
        if (status == Status::NumericalFailure && inner_trajectory_finite() &&
            std::isnan(max_violation(constraints, inner_.states(), inner_.inputs())))
          return fail(status, "a constraint is not finite along the trajectory");
        return fail(status, inner.message());
      }
      const Scalar J = user_cost(cost);
      const Scalar violation = max_violation(constraints, inner_.states(), inner_.inputs());
      if (!inner_trajectory_finite() || !all_finite(J, violation))
        return fail(Status::NumericalFailure,
                    "the cost or a constraint is not finite along the inner solution");
      Iteration entry;
      entry.iteration = outer;
      entry.inner_iterations = inner->iterations;
      entry.inner_status = status;
      entry.cost = J;
      entry.lagrangian = inner->cost;
      entry.violation = violation;
      entry.penalty = penalty_;
      if (violation <= best) {
        keep_inner_trajectory(J, violation);
        best = violation;
      }
      bool clipped = false;
      entry.multiplier = update_multipliers(constraints, clipped);
      log_.push_back(entry);
      if (status == Status::Ok && violation <= options_.constraint_tolerance) {
        keep_inner_trajectory(J, violation);
        summary_.converged_by = inner->converged_by;
        return Result<Summary>(summary_);
      }
      if (violation <= options_.constraint_tolerance) {
        previous = violation;  // feasible: the next inner solve only has to converge
        continue;
      }
      // A stalled violation alone is no proof: with the penalty fixed the violation of a
      // feasible problem need not decrease monotonically, and the inner solve's own tolerance
      // bounds the violation it can still reduce. Unbounded multipliers are.
      if (penalty_ >= options_.penalty_max && clipped)
        return fail(Status::Infeasible,
                    "a multiplier reached options.multiplier_max at the largest penalty: the "
                    "constraints appear infeasible");
      if (violation > options_.violation_ratio * previous)
        penalty_ = std::min(penalty_ * options_.penalty_factor, options_.penalty_max);
      previous = violation;
    }
    return fail(Status::MaxIterations, "max_outer_iterations reached before convergence");
  }

  Index horizon_;
  Options options_;
  Inner inner_;
  Multipliers multipliers_;
  States x_;
  Inputs u_;
  Scalar penalty_ = 0;
  std::vector<Iteration> log_;
  Summary summary_;
};

}  // namespace ctrl
