#pragma once
/// \file
/// The box-constrained quadratic program of control-limited DDP (Tassa, Mansard and Todorov,
/// "Control-limited differential dynamic programming", ICRA 2014):
///
///     minimize ½ xᵀ H x + gᵀ x   subject to   lower ≤ x ≤ upper,
///
/// solved by a projected Newton method: at each iterate the coordinates resting on a bound
/// with the gradient pushing outward are clamped, a Newton step is taken on the free ones, and
/// a projected Armijo line search keeps the iterate in the box. The Cholesky factor of the free
/// block at the solution is kept, so the caller can form the feedback gain on the free
/// directions only (the clamped rows of the gain are zero).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/qp/arguments.hpp"

namespace ctrl {

/// Options of the projected Newton method (the defaults of the 2014 paper).
template <typename Scalar>
struct BoxQpOptions {
  Index max_iterations = 100;  ///< Newton iterations before `MaxIterations`
  /// Stop when ‖∇_free‖ falls below this, and when a step decreases the objective by less than
  /// relative_improvement times its magnitude. Both default to max(1e-8, 64ε): 1e-8 for
  /// double; 7.6e-6 for float, whose rounding a gradient or a decrease below that cannot clear.
  Scalar gradient_tolerance =
      std::max(Scalar(1e-8), Scalar(64) * std::numeric_limits<Scalar>::epsilon());
  /// See `gradient_tolerance`.
  Scalar relative_improvement =
      std::max(Scalar(1e-8), Scalar(64) * std::numeric_limits<Scalar>::epsilon());
  Scalar step_decrease = Scalar(0.6);  ///< backtracking factor
  Scalar min_step = Scalar(1e-22);     ///< line search gives up below this step
  Scalar armijo = Scalar(0.1);         ///< sufficient-decrease fraction
  /// An `Ok` solution's projected gradient is at most this fraction of the gradient's scale
  /// 1 + ‖Hx‖∞ + ‖g‖∞ (ε^¼: 1.2e-4 for double, as loose as the relative-improvement stop
  /// allows and far above rounding).
  Scalar stationarity_tolerance = std::sqrt(std::sqrt(std::numeric_limits<Scalar>::epsilon()));
};

/// Solver for the box QP with storage for one problem size (fixed Nz: nothing allocates).
template <typename Scalar, int Nz>
class BoxQp {
 public:
  /// A vector of the variables x (and of g and the bounds).
  using PrimalVector = Vector<Scalar, Nz>;
  /// The Hessian H, Nz by Nz.
  using HessianMatrix = SquareMatrix<Scalar, Nz>;

  /// Storage for problems of size n (n = Nz for fixed sizes).
  explicit BoxQp(Index n = Nz)
      : x_(PrimalVector::Zero(n)),
        free_(PrimalVector::Zero(n)),
        grad_(n),
        search_(n),
        trial_(n),
        factor_(n, n) {}

  /// Minimizes ½xᵀHx + gᵀx over the box from the start point x0 (projected into the box).
  /// H must be symmetric; it need only be positive definite on the free coordinates. Every
  /// argument may be an Eigen expression. Failure statuses: `InvalidInput` when a size differs
  /// from the n given at construction (the message names the argument), an entry is not finite
  /// or a bound pair fails `detail::valid_bound_pair` (NaN, lower > upper, lower = +∞, upper =
  /// −∞); `NotConvex` when the free block of H is not positive definite (the solution then
  /// holds the last feasible iterate); `MaxIterations` when the cap is reached (the solution is
  /// feasible and the best found); `NumericalFailure` when the solution is not finite (a huge g
  /// on an unbounded coordinate) or its projected gradient does not vanish (an objective that
  /// overflows before its minimizer). On success (`Ok`) the solution is finite, satisfies the
  /// box exactly, has a projected gradient within `BoxQpOptions::stationarity_tolerance`, and
  /// `free_mask()` marks the coordinates not clamped at it.
  template <class DH, class DG, class DL, class DU, class DX>
  Outcome solve(const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DG>& g,
                const Eigen::MatrixBase<DL>& lower, const Eigen::MatrixBase<DU>& upper,
                const Eigen::MatrixBase<DX>& x0, const BoxQpOptions<Scalar>& options = {}) {
    const Index n = x_.size();
    if (H.rows() != n || H.cols() != n) return {Status::InvalidInput, "H must be n by n"};
    if (g.size() != n) return {Status::InvalidInput, "g must have n entries"};
    if (lower.size() != n) return {Status::InvalidInput, "lower must have n entries"};
    if (upper.size() != n) return {Status::InvalidInput, "upper must have n entries"};
    if (x0.size() != n) return {Status::InvalidInput, "x0 must have n entries"};
    // A matrix of the solver's type is read in place; an expression is evaluated into a
    // temporary that lives until the solve returns (on the stack with fixed sizes).
    const HessianMatrix& H_value = H.derived();
    const PrimalVector& g_value = g.derived();
    const PrimalVector& lower_value = lower.derived();
    const PrimalVector& upper_value = upper.derived();
    h_ = &H_value, g_ = &g_value, lower_ = &lower_value, upper_ = &upper_value;
    trial_ = x0;
    return solve_bound(options);
  }

  /// The minimizer (or the last feasible iterate when solve failed).
  const PrimalVector& solution() const { return x_; }
  /// 1 for a free coordinate, 0 for a clamped one, at the last iterate.
  const PrimalVector& free_mask() const { return free_; }
  /// Number of Newton iterations of the last solve.
  Index iterations() const { return iterations_; }

  /// Solves H_ff Y_f = B_f for the free rows, with the clamped rows of the result zero
  /// (the feedback gain of control-limited DDP). Valid after a solve that reached a free set
  /// with at least one coordinate; with every coordinate clamped the result is zero.
  template <class Rhs>
  void solve_free(Eigen::MatrixBase<Rhs>& rhs) const {
    for (Index i = 0; i < x_.size(); ++i)
      if (free_(i) == Scalar(0)) rhs.row(i).setZero();
    if (free_.sum() > Scalar(0)) cholesky_solve_in_place(factor_, rhs);
  }

 private:
  // The solve on the bound arguments h_, g_, lower_, upper_ and the start point in trial_ (one
  // instantiation per solver type, whatever expressions the caller passes).
  Outcome solve_bound(const BoxQpOptions<Scalar>& options) {
    const HessianMatrix& H = *h_;
    const PrimalVector& g = *g_;
    const PrimalVector& lower = *lower_;
    const PrimalVector& upper = *upper_;
    const Index n = x_.size();
    iterations_ = 0;
    if (!all_finite(H, g, trial_)) return {Status::InvalidInput, "H, g or x0 is not finite"};
    if (const Outcome box = detail::check_bounds<Scalar>(ConstVectorMap<Scalar>(lower.data(), n),
                                                         ConstVectorMap<Scalar>(upper.data(), n),
                                                         "lower, upper: a bound is NaN or crossed");
        !box.ok())
      return box;

    x_ = trial_.cwiseMax(lower).cwiseMin(upper);
    Scalar value = objective(H, g, x_);
    Scalar old_value = value;
    free_.setConstant(Scalar(-1));  // no factorization yet
    for (Index it = 0; it < options.max_iterations; ++it) {
      iterations_ = it + 1;
      grad_.noalias() = H * x_;
      grad_ += g;
      bool changed = false;
      Index n_free = 0;
      for (Index i = 0; i < n; ++i) {
        const bool clamped =
            (x_(i) == lower(i) && grad_(i) > 0) || (x_(i) == upper(i) && grad_(i) < 0);
        const Scalar f = clamped ? Scalar(0) : Scalar(1);
        changed = changed || f != free_(i);
        free_(i) = f;
        if (!clamped) ++n_free;
      }
      // A small decrease ends the search only on an unchanged free set: after a step that
      // clamped a coordinate, the coordinates left free are one Newton step from their
      // minimizer, and their gradient can still be 1e-4 of its scale.
      if (it > 0 && !changed &&
          old_value - value < options.relative_improvement * std::abs(old_value))
        return converged(options);
      old_value = value;
      if (n_free == 0) return converged(options);
      if (changed && !factor(H)) return {Status::NotConvex, "the free block of H is not definite"};
      if (grad_.cwiseProduct(free_).norm() < options.gradient_tolerance) return converged(options);

      // Newton step on the free coordinates with the clamped ones held: the free part of the
      // minimizer solves H_ff y_f = −(g + H_fc x_c).
      search_ = x_.cwiseProduct(PrimalVector::Ones(n) - free_);
      trial_.noalias() = H * search_;
      trial_ += g;
      trial_ = -trial_.cwiseProduct(free_);
      cholesky_solve_in_place(factor_, trial_);
      search_ = (trial_ - x_).cwiseProduct(free_);
      if (!all_finite(search_)) return {Status::NumericalFailure, "the Newton step overflows"};
      const Scalar slope = search_.dot(grad_);
      if (!(slope < 0)) return converged(options);  // no descent left: at the minimizer to rounding

      Scalar step = 1;
      trial_ = (x_ + step * search_).cwiseMax(lower).cwiseMin(upper);
      Scalar trial_value = objective(H, g, trial_);
      // Armijo along the projected path (Bertsekas): the decrease is compared with the one the
      // gradient predicts for the step actually taken, trial − x, which clamping can make far
      // shorter than step · search (a huge gradient against a near bound).
      while (!((trial_value - value) <= options.armijo * grad_.dot(trial_ - x_))) {
        step *= options.step_decrease;
        if (step < options.min_step) return converged(options);
        trial_ = (x_ + step * search_).cwiseMax(lower).cwiseMin(upper);
        trial_value = objective(H, g, trial_);
      }
      x_ = trial_;
      value = trial_value;
    }
    return {Status::MaxIterations, "box QP iteration cap reached"};
  }

  /// Ok for a finite solution whose projected gradient vanishes: every coordinate off its
  /// bounds, or on one with the gradient pointing into the box, has |(Hx + g)_i| within
  /// `stationarity_tolerance`. A huge g can drive x to ±∞; an objective that overflows before
  /// its minimizer (a tiny H) stops the line search short. Both are NumericalFailure.
  Outcome converged(const BoxQpOptions<Scalar>& options) {
    if (!all_finite(x_)) return {Status::NumericalFailure, "the solution is not finite"};
    const HessianMatrix& H = *h_;
    const PrimalVector& g = *g_;
    trial_.noalias() = H * x_;  // trial_ is free once the search has stopped
    const Scalar scale = Scalar(1) + trial_.cwiseAbs().maxCoeff() + g.cwiseAbs().maxCoeff();
    trial_ += g;
    for (Index i = 0; i < x_.size(); ++i) {
      const Scalar d = trial_(i);
      const bool at_lower = x_(i) <= (*lower_)(i), at_upper = x_(i) >= (*upper_)(i);
      const Scalar projected = at_lower && at_upper ? Scalar(0)
                               : at_lower           ? std::min(d, Scalar(0))
                               : at_upper           ? std::max(d, Scalar(0))
                                                    : d;
      if (!(std::abs(projected) <= options.stationarity_tolerance * scale))
        return {Status::NumericalFailure,
                "the projected gradient does not vanish (the objective overflows or the free "
                "block is too ill-conditioned)"};
    }
    return {};
  }

  static Scalar objective(const HessianMatrix& H, const PrimalVector& g, const PrimalVector& x) {
    return x.dot(g) + Scalar(0.5) * x.dot(H * x);
  }

  /// Cholesky of D H D + (I − D) with D = diag(free): the free block, identity elsewhere, so
  /// one fixed-size factorization serves every free set.
  bool factor(const HessianMatrix& H) {
    const Index n = x_.size();
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i)
        factor_(i, j) = free_(i) * free_(j) * H(i, j) + (i == j ? Scalar(1) - free_(i) : Scalar(0));
    return cholesky_in_place(factor_);
  }

  PrimalVector x_;
  PrimalVector free_;
  PrimalVector grad_;
  PrimalVector search_;
  PrimalVector trial_;
  HessianMatrix factor_;  // Cholesky factor of the masked free block (see factor)
  Index iterations_ = 0;
  // The arguments of the running solve (valid only during `solve`).
  const HessianMatrix* h_ = nullptr;
  const PrimalVector* g_ = nullptr;
  const PrimalVector* lower_ = nullptr;
  const PrimalVector* upper_ = nullptr;
};

/// One-off box QP with the scalar and size given, `solve_box_qp<double, 3>(H, g, lower, upper,
/// x0)` (Nz may be `Dynamic`): min ½xᵀHx + gᵀx s.t. lower ≤ x ≤ upper from x0, by `BoxQp`.
/// Every argument may be an Eigen expression. value() is the minimizer; statuses as
/// `BoxQp::solve` (value() then holds the last feasible iterate, or zeros when the data were
/// rejected).
template <typename Scalar, int Nz, class DH, class DG, class DL, class DU, class DX>
Result<Vector<Scalar, Nz>> solve_box_qp(const Eigen::MatrixBase<DH>& H,
                                        const Eigen::MatrixBase<DG>& g,
                                        const Eigen::MatrixBase<DL>& lower,
                                        const Eigen::MatrixBase<DU>& upper,
                                        const Eigen::MatrixBase<DX>& x0,
                                        const BoxQpOptions<Scalar>& options = {}) {
  BoxQp<Scalar, Nz> qp(Nz == Dynamic ? g.size() : Nz);
  const Outcome out = qp.solve(H, g, lower, upper, x0, options);
  if (!out.ok()) return {out.status(), out.message(), qp.solution()};
  return Result<Vector<Scalar, Nz>>(qp.solution());
}

/// `solve_box_qp` with the scalar and the size taken from the arguments (Nz is g's
/// compile-time size, `Dynamic` for a run-time sized vector).
template <class DH, class DG, class DL, class DU, class DX>
Result<Vector<typename DG::Scalar, DG::SizeAtCompileTime>> solve_box_qp(
    const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DG>& g,
    const Eigen::MatrixBase<DL>& lower, const Eigen::MatrixBase<DU>& upper,
    const Eigen::MatrixBase<DX>& x0, const BoxQpOptions<typename DG::Scalar>& options = {}) {
  return solve_box_qp<typename DG::Scalar, DG::SizeAtCompileTime>(H, g, lower, upper, x0, options);
}

}  // namespace ctrl
