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

#include <cmath>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"

namespace ctrl {

/// Settings of the projected Newton method (the defaults of the 2014 paper).
template <typename Scalar>
struct BoxQpOptions {
  int max_iterations = 100;                    ///< Newton iterations before `MaxIterations`
  Scalar gradient_tolerance = Scalar(1e-8);    ///< stop when ‖∇_free‖ falls below this
  Scalar relative_improvement = Scalar(1e-8);  ///< stop when the decrease is this small
  Scalar step_decrease = Scalar(0.6);          ///< backtracking factor
  Scalar min_step = Scalar(1e-22);             ///< line search gives up below this step
  Scalar armijo = Scalar(0.1);                 ///< sufficient-decrease fraction
};

/// Solver for the box QP with storage for one problem size (fixed N: nothing allocates).
template <typename Scalar, int N>
class BoxQp {
 public:
  using VectorN = Vector<Scalar, N>;
  using MatrixN = Matrix<Scalar, N, N>;

  /// Storage for problems of size n (n = N for fixed sizes).
  explicit BoxQp(Index n = N)
      : x_(VectorN::Zero(n)),
        free_(VectorN::Zero(n)),
        grad_(n),
        search_(n),
        trial_(n),
        factor_(n, n) {}

  /// Minimizes ½xᵀHx + gᵀx over the box from the start point x0 (projected into the box).
  /// H must be symmetric; it need only be positive definite on the free coordinates.
  /// Failure statuses: `InvalidInput` when sizes differ, an entry is not finite or some
  /// lower > upper; `NotConvex` when the free block of H is not positive definite (the
  /// solution then holds the last feasible iterate); `MaxIterations` when the cap is reached
  /// (the solution is feasible and the best found). On success the solution satisfies the
  /// box exactly and `free_mask()` marks the coordinates not clamped at it.
  Outcome solve(const MatrixN& H, const VectorN& g, const VectorN& lower, const VectorN& upper,
                const VectorN& x0, const BoxQpOptions<Scalar>& options = {}) {
    const Index n = x_.size();
    if (H.rows() != n || H.cols() != n || g.size() != n || lower.size() != n || upper.size() != n ||
        x0.size() != n)
      return {Status::InvalidInput, "box QP sizes differ"};
    if (!H.allFinite() || !g.allFinite() || !x0.allFinite())
      return {Status::InvalidInput, "box QP data is not finite"};
    if ((lower.array() > upper.array()).any() || lower.array().isNaN().any() ||
        upper.array().isNaN().any())
      return {Status::InvalidInput, "a lower bound exceeds its upper bound"};

    x_ = x0.cwiseMax(lower).cwiseMin(upper);
    Scalar value = objective(H, g, x_);
    Scalar old_value = value;
    free_.setConstant(Scalar(-1));  // no factorization yet
    iterations_ = 0;
    for (int it = 0; it < options.max_iterations; ++it) {
      iterations_ = it + 1;
      if (it > 0 && old_value - value < options.relative_improvement * std::abs(old_value))
        return {};
      old_value = value;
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
      if (n_free == 0) return {};
      if (changed && !factor(H)) return {Status::NotConvex, "the free block of H is not definite"};
      if (grad_.cwiseProduct(free_).norm() < options.gradient_tolerance) return {};

      // Newton step on the free coordinates with the clamped ones held: the free part of the
      // minimizer solves H_ff y_f = −(g + H_fc x_c).
      search_ = x_.cwiseProduct(VectorN::Ones(n) - free_);
      trial_.noalias() = H * search_;
      trial_ += g;
      trial_ = -trial_.cwiseProduct(free_);
      cholesky_solve_in_place(factor_, trial_);
      search_ = (trial_ - x_).cwiseProduct(free_);
      const Scalar slope = search_.dot(grad_);
      if (!(slope < 0)) return {};  // no descent left: at the minimizer to rounding

      Scalar step = 1;
      trial_ = (x_ + step * search_).cwiseMax(lower).cwiseMin(upper);
      Scalar trial_value = objective(H, g, trial_);
      while ((trial_value - value) / (step * slope) < options.armijo) {
        step *= options.step_decrease;
        if (step < options.min_step) return {};
        trial_ = (x_ + step * search_).cwiseMax(lower).cwiseMin(upper);
        trial_value = objective(H, g, trial_);
      }
      x_ = trial_;
      value = trial_value;
    }
    return {Status::MaxIterations, "box QP iteration cap reached"};
  }

  /// The minimizer (or the last feasible iterate when solve failed).
  const VectorN& solution() const { return x_; }
  /// 1 for a free coordinate, 0 for a clamped one, at the last iterate.
  const VectorN& free_mask() const { return free_; }
  /// Number of Newton iterations of the last solve.
  int iterations() const { return iterations_; }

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
  static Scalar objective(const MatrixN& H, const VectorN& g, const VectorN& x) {
    return x.dot(g) + Scalar(0.5) * x.dot(H * x);
  }

  /// Cholesky of D H D + (I − D) with D = diag(free): the free block, identity elsewhere, so
  /// one fixed-size factorization serves every free set.
  bool factor(const MatrixN& H) {
    const Index n = x_.size();
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i)
        factor_(i, j) = free_(i) * free_(j) * H(i, j) + (i == j ? Scalar(1) - free_(i) : Scalar(0));
    return cholesky_in_place(factor_);
  }

  VectorN x_;
  VectorN free_;
  VectorN grad_;
  VectorN search_;
  VectorN trial_;
  MatrixN factor_;  // Cholesky factor of the masked free block (see factor)
  int iterations_ = 0;
};

}  // namespace ctrl
