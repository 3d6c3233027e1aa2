#pragma once
/// \file
/// Dense, strictly convex quadratic programs
///
///     minimize ½ zᵀHz + gᵀz   subject to   l ≤ Cz ≤ u,   zl ≤ z ≤ zu,
///
/// solved exactly by the dual active-set method of Goldfarb and Idnani (1983). H is factored
/// once (H = LLᵀ); the working set is carried as the factorization J = L⁻ᵀQ, QᵀL⁻¹N = [R; 0] of
/// the active constraint normals N, updated by Givens rotations when a constraint enters or
/// leaves. This is the QP behind the condensed MPC of eqs. 3.55–3.57.
///
/// Multiplier convention (the KKT conditions every optimal answer satisfies):
///   Hz + g + Cᵀy + w = 0,  y_i ≥ 0 when row i sits at its upper bound, y_i ≤ 0 at its lower
///   bound, y_i = 0 when strictly inside (w likewise for the simple bounds).
/// Bounds may be ±infinity; a row with l_i = u_i (or zl_j = zu_j) is an equality.
/// The statuses are those of `ctrl/core/status.hpp`: `Ok` means the KKT conditions above hold,
/// `Infeasible` comes with its Farkas certificate.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/inlining.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/storage.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/definiteness.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/view_norms.hpp"
#include "ctrl/qp/arguments.hpp"

namespace ctrl {

/// How a solve chooses its first working set.
enum class QpStart {
  Cold,  ///< Start from the unconstrained minimizer (only the equalities active).
  Warm,  ///< Start from the working set of the previous solve or of `set_working_set`.
};

/// Options of `DenseQpSolver` (and `solve_qp`).
template <typename Scalar>
struct QpOptions {
  /// Cap on the working-set changes of one solve (status `MaxIterations` when reached).
  Index max_iterations = 1000;
  /// A constraint counts as violated when it misses its bound by more than primal_tolerance ·
  /// max(|bound|, min(1, terms)), distances and bounds measured along the unit row normal, and
  /// terms = Σ_j |c_ij z_j| / ‖c_i‖ the size of the terms of its value (|z_j| for a bound on
  /// z): absolute for values of 1 or more, relative below. The default is max(1e-10, 64ε):
  /// 1e-10 for double; for float, 64ε = 7.6e-6, since a row's value carries the rounding of a
  /// few ε of its terms and a tolerance below that makes a row at its bound look violated
  /// forever (the iteration cycles to `MaxIterations`).
  Scalar primal_tolerance =
      std::max(Scalar(1e-10), Scalar(64) * std::numeric_limits<Scalar>::epsilon());
  /// `setup` accepts H when its smallest eigenvalue exceeds definiteness_tolerance times its
  /// largest, i.e. when κ(H) < 1 / definiteness_tolerance. H is derived data (an MPC's
  /// condensed Hessian), not a user's weight, so the bound is what the solve can use: a
  /// solution carries a relative error of at most about κ(H) ε. The default is
  /// max(1e-10, 16ε): 1e-10 for double, as the input checks (`default_check_tolerance`); for
  /// float, 16ε = 1.9e-6 accepts κ(H) up to 5.2e5, where the input checks' 1e-4 would reject
  /// anything above 1e4. A quadrotor MPC over 9 stages has κ(H) = 1.3e5, and float plans it
  /// within 2.9e-5 of the double optimum (tests/test_mpc_linear_mpc_quadrotor_float.cpp).
  Scalar definiteness_tolerance =
      std::max(Scalar(1e-10), Scalar(16) * std::numeric_limits<Scalar>::epsilon());
  /// Wall-clock budget of one solve in seconds; 0 means none (status `TimeLimit` when spent).
  Scalar time_limit = Scalar(0);
  /// A constraint normal n counts as linearly dependent on the working set when its component
  /// outside the span of the active normals is at most dependence_tolerance · ‖n‖ (in the
  /// metric of H). Such a constraint is skipped when it is consistent and certifies
  /// infeasibility when it is not.
  Scalar dependence_tolerance = Scalar(1e4) * std::numeric_limits<Scalar>::epsilon();
  /// The ratio test of a dual step only considers active inequalities whose entry r_k of the
  /// dual direction exceeds ratio_tolerance · (1 + max_k |r_k|), entries measured per unit
  /// normal (r_k ‖n_k‖); smaller entries are rounding.
  Scalar ratio_tolerance = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon();
};

/// Dual active-set QP solver that keeps the factorization of H and its working set between
/// solves, for repeated problems with the same H and C and changing g and bounds (LTI MPC).
///
/// Sizes: Nz variables and Nc general rows, fixed (the default use) or `Dynamic`. Members too
/// big for Eigen's fixed-size limit live on the heap (`StorageMatrix`), sized by `setup`;
/// `solve` allocates nothing (with run-time sizes too, when its arguments are of the solver's
/// vector types). `setup` must succeed before `solve`. Every matrix and vector argument may be
/// an Eigen expression.
template <typename Scalar, int Nz, int Nc>
class DenseQpSolver {
 public:
  /// Number of constraints: Nc general rows followed by Nz simple bounds.
  static constexpr int Nt = size_sum(Nz, Nc);
  /// A vector of the variables z (and of the bound multipliers w).
  using PrimalVector = StorageVector<Scalar, Nz>;
  /// A vector with one entry per row of C (bounds l, u, multipliers y).
  using ConstraintVector = StorageVector<Scalar, Nc>;
  /// The Hessian H, Nz by Nz.
  using HessianMatrix = StorageMatrix<Scalar, Nz, Nz>;
  /// The constraint matrix C, Nc by Nz.
  using ConstraintMatrix = StorageMatrix<Scalar, Nc, Nz>;
  /// State of every constraint: entry i < nc is row i of C, entry nc + j is the bound on z_j;
  /// −1 active at its lower bound, +1 active at its upper bound, 0 inactive.
  using WorkingSet = StorageVector<int, Nt>;

  /// Factors H (once) and stores C. Fails with `InvalidInput` for non-finite data, a wrong
  /// size (the message names the argument) or an asymmetric H, and `NotConvex` when H is not
  /// positive definite relative to its scale (`QpOptions::definiteness_tolerance`) or is
  /// numerically singular: a Cholesky pivot below the smallest normal number (a denormal H), or an
  /// inverse factor that overflows. The first setup allocates the workspace of the definiteness
  /// certificate; a later one with the same sizes, with H and C plain matrices (not
  /// expressions), allocates nothing, so a time-varying problem can be set up at every step.
  template <class DH, class DC>
  Outcome setup(const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DC>& C) {
    ready_ = false;
    if (H.rows() == 0 || H.rows() != H.cols())
      return {Status::InvalidInput, "H must be square and non-empty"};
    if (Nz != Dynamic && H.rows() != Nz) return {Status::InvalidInput, "H must be Nz by Nz"};
    if (C.cols() != H.rows())
      return {Status::InvalidInput, "C must have nz columns (as many as H)"};
    if (Nc != Dynamic && C.rows() != Nc) return {Status::InvalidInput, "C must have Nc rows"};
    // The checks and the factorization run on run-time sized views (code shared by every
    // size): plain matrices are read in place, other expressions are evaluated into copies.
    if constexpr (is_plain<DH> && is_plain<DC>) {
      return setup_views({H.derived().data(), H.rows(), H.cols()},
                         {C.derived().data(), C.rows(), C.cols()});
    } else {
      const DynMatrix h_copy = H, c_copy = C;
      return setup_views(const_view(h_copy), const_view(c_copy));
    }
  }

  /// Solves the QP for this g and these bounds. `QpStart::Warm` starts from the last working
  /// set (or the one given to `set_working_set`); a working set that no longer fits the data is
  /// trimmed, never trusted, so a warm start cannot stick on an earlier infeasibility.
  ///
  /// Statuses: `Ok` (z, y, w satisfy the KKT conditions), `Infeasible` (the certificate
  /// holds), `MaxIterations`, `TimeLimit` (z is then the last dual-feasible iterate),
  /// `InvalidInput` (setup missing, a wrong size, NaN, a bound pair that fails
  /// `detail::valid_bound_pair`: l > u, a lower bound of +∞ or an upper bound of −∞),
  /// `NumericalFailure` (an iterate, z, y, w or the objective is not finite, a step length is
  /// not a number, the multipliers' terms overflow, an active row still misses its bound after
  /// refinement, or infeasibility was detected but its certificate fails the independent
  /// check, which data near the overflow threshold can cause). After `Ok` every active row
  /// meets its bound to primal_tolerance · max(|bound|, 1) along its normal, whatever the scale
  /// of the rest of z. The arguments are never modified.
  template <class DG, class DL, class DU, class DZL, class DZU>
  Outcome solve(const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DL>& l,
                const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DZL>& zl,
                const Eigen::MatrixBase<DZU>& zu, QpStart start = QpStart::Warm) {
    z0_ = nullptr, cz0_ = nullptr;
    return solve_arguments(g, l, u, zl, zu, start);
  }

  /// A cold solve, as `solve(g, l, u, zl, zu, QpStart::Cold)`, that takes the unconstrained
  /// minimizer z0 = −H⁻¹g and its row values cz0 = C z0 from the caller instead of computing
  /// them: 2 nz² + nz nc multiply-adds fewer when z0 violates a constraint (when it violates
  /// none, the point is computed once, as by `solve`). A caller whose g is affine in a
  /// parameter, g = G θ + g₀ (an MPC's state), maps the columns of G and g₀ once with
  /// `unconstrained_minimizer` and combines them the same way at each step. z0 and cz0 only
  /// choose where the iteration starts: the solution is recomputed from g and the factorization
  /// and checked against every constraint, so a wrong z0 can cost iterations but never changes
  /// the answer (a non-finite one is ignored, and so is z0 when the data have equalities).
  /// Statuses as `solve`; `InvalidInput` also when z0 or cz0 has the wrong size.
  template <class DG, class DL, class DU, class DZL, class DZU>
  Outcome solve_cold(const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DL>& l,
                     const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DZL>& zl,
                     const Eigen::MatrixBase<DZU>& zu, const PrimalVector& z0,
                     const ConstraintVector& cz0) {
    iterations_ = 0;
    if (ready_ && z0.size() != n_) return {Status::InvalidInput, "z0 must have nz entries"};
    if (ready_ && cz0.size() != m_) return {Status::InvalidInput, "cz0 must have nc entries"};
    z0_ = &z0, cz0_ = &cz0;
    return solve_arguments(g, l, u, zl, zu, QpStart::Cold);
  }

  /// The unconstrained minimizers z = −H⁻¹b of ½ zᵀHz + bᵀz for the columns b of `gradients`
  /// (nz rows), and their row values Cz, by the factorization of `setup`: the starts of cold
  /// solves (`solve_cold`). `minimizers` must be nz by k and `row_values` nc by k for k columns
  /// of `gradients`. Costs k (2 nz² + nz nc) multiply-adds and allocates nothing. `InvalidInput`
  /// when setup has not succeeded or a size is wrong.
  Outcome unconstrained_minimizer(ConstMatrixMap<Scalar> gradients, MatrixMap<Scalar> minimizers,
                                  MatrixMap<Scalar> row_values) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    const Index k = gradients.cols();
    if (gradients.rows() != n_ || minimizers.rows() != n_ || minimizers.cols() != k ||
        row_values.rows() != m_ || row_values.cols() != k)
      return {Status::InvalidInput,
              "gradients and minimizers must have nz rows, row_values nc, all as many columns"};
    for (Index c = 0; c < k; ++c) {
      for (Index i = 0; i < n_; ++i)
        d_(i) = gradients(i, c);
      // The products of `compute_point` with nothing active (J₀ = L⁻ᵀ, H⁻¹ = J₀J₀ᵀ), on the
      // solver's scratch vectors.
      dot_columns<Scalar>(j0_.data(), j0_.rows(), j0_.rows(), n_, d_.data(), v_.data());
      combine_columns<Scalar>(j0_.data(), j0_.rows(), j0_.rows(), n_, v_.data(), step_.data());
      combine_columns<Scalar>(c_.data(), c_.rows(), c_.rows(), n_, step_.data(), cz_.data());
      for (Index i = 0; i < n_; ++i)
        minimizers(i, c) = -step_(i);
      for (Index i = 0; i < m_; ++i)
        row_values(i, c) = -cz_(i);
    }
    return {};
  }

  /// Sets the working set the next warm solve starts from (entries as in `working_set()`;
  /// out-of-range values count as inactive). Takes effect at the next `solve(…, Warm)`.
  /// `InvalidInput` when setup has not succeeded or ws does not have nc + nz entries.
  Outcome set_working_set(const WorkingSet& ws) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (ws.size() != target_.size()) return {Status::InvalidInput, "ws must have nc + nz entries"};
    for (Index i = 0; i < ws.size(); ++i)
      target_(i) = ws(i) < 0 ? -1 : (ws(i) > 0 ? 1 : 0);
    return {};
  }

  /// Whether a primal step updates the row values C z (nc nz multiply-adds to compute) through
  /// G = C H⁻¹ [Cᵀ I], in nc (q + 1) multiply-adds for a working set of q, while q + 1 ≤ nz / 2.
  /// The updated values only propose the next constraint: it enters when its own row confirms
  /// it, and the search that ends a solve runs on computed values, so the answers are those of
  /// computed values (tested on the cvxopt problems). Worth it where one setup serves many cold
  /// solves; off by default. Turning it on forms G, now when set up and at every later `setup`
  /// (nc (nc + nz) entries on the heap, about nc nz (nc + nz) multiply-adds); off frees it.
  void set_row_value_updates(bool on) {
    update_rows_ = on;
    if (!on)
      row_gram_.resize(0, 0);
    else if (ready_ && row_gram_.cols() != m_ + n_)
      form_row_gram();
  }
  /// Whether steps update the row values (`set_row_value_updates`).
  bool row_value_updates() const { return update_rows_; }

  /// The working set at the end of the last solve.
  const WorkingSet& working_set() const { return state_; }
  /// Solution of the last solve (the last iterate when it did not succeed). After `Ok`, a
  /// variable whose bound is in the working set equals that bound exactly: an actuator limit
  /// holds as written even when the rest of z is many orders of magnitude larger.
  const PrimalVector& z() const { return z_; }
  /// Multipliers of the rows of C (sign convention in the file comment).
  const ConstraintVector& y() const { return y_; }
  /// Multipliers of the simple bounds.
  const PrimalVector& w() const { return w_; }
  /// After `Infeasible`: y and w with Cᵀy + w = 0 and Σ max(u_i y_i, l_i y_i) +
  /// Σ max(zu_j w_j, zl_j w_j) < 0, which no feasible z allows (Farkas).
  const ConstraintVector& certificate_y() const { return cert_y_; }
  /// Bound part of the infeasibility certificate.
  const PrimalVector& certificate_w() const { return cert_w_; }
  /// ½ zᵀHz + gᵀz at z.
  Scalar objective() const { return objective_; }
  /// Working-set changes made by the last solve.
  Index iterations() const { return iterations_; }
  /// How many times the last solve computed all row values C z (nc nz multiply-adds each): for
  /// every search for a violated constraint, fewer with `set_row_value_updates`.
  Index row_evaluations() const { return row_evaluations_; }
  /// Number of active constraints after the last solve.
  Index active_count() const { return q_; }
  /// The options (iteration cap, time budget, tolerances), writable between solves.
  QpOptions<Scalar>& options() { return options_; }
  /// The options.
  const QpOptions<Scalar>& options() const { return options_; }

 private:
  // Run-time sized views of the fixed storage: the heavy expressions below are then the same
  // types for every size, compiled once, and a view never allocates.
  using DynMatrix = Matrix<Scalar, Dynamic, Dynamic>;
  using DynVector = Vector<Scalar, Dynamic>;
  template <class M>
  static Eigen::Map<DynMatrix> mat(M& m) {
    return {m.data(), m.rows(), m.cols()};
  }
  template <class V>
  static Eigen::Map<DynVector> vec(V& v) {
    return {v.data(), v.size()};
  }
  template <class V>
  static Eigen::Map<const DynVector> cvec(const V& v) {
    return {v.data(), v.size()};
  }

  // The checks and the binding of `solve`'s arguments, shared with `solve_cold` (one copy of
  // the code when both are called with the same argument types, as an MPC does).
  template <class DG, class DL, class DU, class DZL, class DZU>
  Outcome solve_arguments(const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DL>& l,
                          const Eigen::MatrixBase<DU>& u, const Eigen::MatrixBase<DZL>& zl,
                          const Eigen::MatrixBase<DZU>& zu, QpStart start) {
    iterations_ = 0, row_evaluations_ = 0;
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (g.size() != n_) return {Status::InvalidInput, "g must have nz entries"};
    if (l.size() != m_) return {Status::InvalidInput, "l must have nc entries (one per row of C)"};
    if (u.size() != m_) return {Status::InvalidInput, "u must have nc entries (one per row of C)"};
    if (zl.size() != n_) return {Status::InvalidInput, "zl must have nz entries"};
    if (zu.size() != n_) return {Status::InvalidInput, "zu must have nz entries"};
    // A vector of the solver's type is read in place; an expression is evaluated into a
    // temporary that lives until the solve returns (on the stack with fixed sizes).
    const PrimalVector& g_value = g.derived();
    const ConstraintVector& l_value = l.derived();
    const ConstraintVector& u_value = u.derived();
    const PrimalVector& zl_value = zl.derived();
    const PrimalVector& zu_value = zu.derived();
    g_ = &g_value, l_ = &l_value, u_ = &u_value, zl_ = &zl_value, zu_ = &zu_value;
    return solve_bound(start);
  }

  // Matrices read in place by `setup`: column-major storage (or a single row) with direct
  // access and no gaps between columns.
  template <class D>
  static constexpr bool is_plain = std::is_base_of_v<Eigen::PlainObjectBase<D>, D> &&
                                   (!D::IsRowMajor || D::RowsAtCompileTime == 1);

  Outcome setup_views(ConstMatrixMap<Scalar> h, ConstMatrixMap<Scalar> C) {
    if (!all_finite(h, C)) return {Status::InvalidInput, "H or C is not finite"};
    if (!is_symmetric(h)) return {Status::InvalidInput, "H is not symmetric"};
    const Index n = h.rows(), m = C.rows();
    setup_work_.resize(2 * n * n + 2 * n);  // no allocation when the size is unchanged
    if (!detail::definite_view<Scalar>(h, default_check_tolerance<Scalar>(),
                                       options_.definiteness_tolerance, true,
                                       {setup_work_.data(), setup_work_.size()}))
      return {Status::NotConvex, "H is not positive definite"};
    resize(n, m);
    auto factor = mat(r_mat_);  // free until the first solve
    factor = h;
    if (!cholesky_in_place(factor)) return {Status::NotConvex, "H is not positive definite"};
    // A pivot below the smallest normal number (a denormal H) leaves L⁻¹ without accuracy and
    // its products overflow: such an H is numerically singular, whatever its relative test says.
    for (Index j = 0; j < n; ++j)
      if (!(factor(j, j) * factor(j, j) >= std::numeric_limits<Scalar>::min()))
        return {Status::NotConvex, "H is numerically singular (a Cholesky pivot underflows)"};
    auto j0 = mat(j0_);
    j0.setIdentity();
    lower_transpose_solve_in_place(factor, j0);  // J0 = L⁻ᵀ, so J0ᵀ H J0 = I
    if (!all_finite(j0))
      return {Status::NotConvex, "H is numerically singular (its inverse factor overflows)"};
    for (Index j = 0; j < n; ++j)  // U = Lᵀ
      for (Index i = 0; i < n; ++i)
        upper_(i, j) = i <= j ? factor(j, i) : Scalar(0);
    mat(c_) = C;
    for (Index i = 0; i < m; ++i) {
      const Scalar norm = row_norm<Scalar>(const_view(c_), i);
      row_norm_(i) = norm > Scalar(0) ? norm : Scalar(1);
    }
    if (update_rows_) form_row_gram();
    reset_factorization();
    target_.setZero();
    ready_ = true;
    return {};
  }

  // The solve on the bound arguments g_, l_, u_, zl_, zu_ (one instantiation per solver type,
  // whatever expressions the caller passes); a cold start begins at the caller's unconstrained
  // minimizer z0_ and its row values cz0_ when `solve_cold` gave them.
  Outcome solve_bound(QpStart start) {
    const Index n = n_, m = m_;
    const auto& g = *g_;
    const auto& l = *l_;
    const auto& u = *u_;
    const auto& zl = *zl_;
    const auto& zu = *zu_;
    if (!all_finite(g)) return {Status::InvalidInput, "g is not finite"};
    if (const Outcome rows =
            detail::check_bounds<Scalar>(cvec(l), cvec(u), "l, u: a bound on Cz is NaN or crossed");
        !rows.ok())
      return rows;
    if (const Outcome box = detail::check_bounds<Scalar>(cvec(zl), cvec(zu),
                                                         "zl, zu: a bound on z is NaN or crossed");
        !box.ok())
      return box;
    // The clock is read only under a time budget (a read costs about as much as a scan); the
    // elapsed time is compared in Scalar, so that a float program does no double arithmetic.
    using Clock = std::chrono::steady_clock;
    const bool timed = options_.time_limit > Scalar(0);
    const Clock::time_point clock_start = timed ? Clock::now() : Clock::time_point();

    if (start == QpStart::Cold) {
      reset_factorization();
    } else {
      // Drop what the target leaves out or the data no longer supports, from the back so that
      // positions stay valid.
      for (Index k = q_ - 1; k >= 0; --k) {
        const Index id = active_id_(k);
        const int side = active_side_(k);
        if ((target_(id) != side && !is_equality(id)) || !std::isfinite(bound(id, side))) drop(k);
      }
    }
    for (Index id = 0; id < m + n; ++id)  // equalities first, then the rest of the target
      if (state_(id) == 0 && is_equality(id)) add(id, -1);
    if (start == QpStart::Warm)
      for (Index id = 0; id < m + n; ++id)
        if (state_(id) == 0 && target_(id) != 0 && std::isfinite(bound(id, target_(id))))
          add(id, target_(id));
    // The caller's minimizer is the start only while nothing is active (no equalities). It is
    // never the answer: until the point is computed from the factorization, `polished` stays
    // false, which recomputes it before the solve can end.
    const bool given = start == QpStart::Cold && take_given_point();
    bool computed = !given;  // whether z is the factorization's point
    if (!given) compute_point();
    bool values_current = false;  // whether cz_ holds C z for the current z
    bool values_exact = true;     // whether cz_ is C z as computed, not as updated by steps
    if (start == QpStart::Cold) {
      // Rows of C that the unconstrained minimizer violates join the working set at once: in a
      // condensed MPC such a row is a state bound that the free response crosses, and it is
      // usually active at the solution over the stretch where it is crossed (input bounds are
      // not: the unconstrained plan overshoots them at both ends, so they enter one by one).
      // Any independent set is a valid start once its negative multipliers are dropped below.
      if (!given) evaluate_rows();
      values_current = true;
      const Index before = q_;
      for (Index id = 0; id < m; ++id)
        if (state_(id) == 0) {
          if (cz_(id) < l(id))
            add(id, -1);
          else if (cz_(id) > u(id))
            add(id, 1);
        }
      if (q_ > before) compute_point(), values_current = false, computed = true;
    }
    // Make the start dual feasible: drop inequalities with negative multipliers.
    if (drop_negative_multipliers(Scalar(0)) != 0) values_current = false;
    clamp_multipliers();

    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    bool polished = computed, refined = false;
    for (;;) {
      // The most violated constraint, measured along its unit normal.
      Index p = -1;
      int p_side = 0;
      Scalar p_violation = Scalar(0);
      if (!values_current) {
        evaluate_rows();
        values_current = values_exact = true;
      }
      // Rows of C, then the bounds on z (two loops: no per-entry choice between them).
      const auto scan = [&](Index id, Scalar value, Scalar lo, Scalar hi, Scalar scale) {
        // Divisions only for a bound that is missed at all (the rare case).
        if (value < lo) {
          const Scalar below = (lo - value) / scale;
          if (below > p_violation && missed(id, below, lo / scale, scale))
            p_violation = below, p = id, p_side = -1;
        } else if (value > hi) {
          const Scalar above = (value - hi) / scale;
          if (above > p_violation && missed(id, above, hi / scale, scale))
            p_violation = above, p = id, p_side = 1;
        }
      };
      for (Index i = 0; i < m; ++i)
        if (state_(i) == 0) scan(i, cz_(i), l(i), u(i), row_norm_(i));
      for (Index j = 0; j < n; ++j)
        if (state_(m + j) == 0) scan(m + j, z_(j), zl(j), zu(j), Scalar(1));
      if (!values_exact && !row_confirmed(p, p_side)) {
        values_current = false;  // updated values proposed a row that its own value refuses
        continue;
      }
      if (p < 0) {
        // A NaN in z misses no bound: a step that overflowed must not end in Ok.
        if (!all_finite(vec(z_)))
          return finish(Status::NumericalFailure, "the iterate is not finite");
        if (!polished) {
          compute_point();  // recompute the point from the factorization, then re-check
          values_current = false;
          // Rounding leaves recomputed multipliers slightly negative (clamped to 0); one that is
          // negative beyond √ε of the largest marks a point that is not optimal (data near the
          // overflow threshold): it leaves the working set and the iteration goes on.
          if (!all_finite(vec(mult_).head(q_)))
            return finish(Status::NumericalFailure, "a multiplier is not finite");
          const Index dropped =
              drop_negative_multipliers(std::sqrt(std::numeric_limits<Scalar>::epsilon()));
          clamp_multipliers();
          polished = dropped == 0;
          continue;
        }
        // `finish` sets active bounds exactly, which moves every row through those variables:
        // beyond the primal tolerance (z = J v far from a bound by the rounding of a huge entry
        // of z), the rows are scanned again at the exact bounds.
        const Scalar gap = active_bound_gap();
        if (std::sqrt(Scalar(n)) * gap > options_.primal_tolerance) {
          snap_active_bounds();
          values_current = false;
          continue;
        }
        if (active_rows_met(gap)) break;
        if (refined)
          return finish(Status::NumericalFailure,
                        "an active constraint is not met to the rounding of its own terms");
        refine_active_set();  // then re-check every constraint once more
        values_current = values_exact = true;
        refined = true;
        continue;
      }
      polished = false, refined = false;
      // s = n_pᵀz − b_p < 0 is the signed slack of the chosen side.
      Scalar slack = p_side * (bound(p, p_side) - (p < m ? cz_(p) : z_(p - m)));
      Scalar mult_p = Scalar(0);
      for (;;) {
        if (iterations_ >= options_.max_iterations)
          return finish(Status::MaxIterations, "iteration cap reached");
        if (timed &&
            std::chrono::duration<Scalar>(Clock::now() - clock_start).count() > options_.time_limit)
          return finish(Status::TimeLimit, "time budget spent");
        ++iterations_;
        normal_in_basis(p, p_side);  // d = Jᵀ n_p
        const Index free = n - q_;
        const Scalar d_norm2 = vec(d_).squaredNorm();
        const Scalar d2_norm2 = vec(d_).tail(free).squaredNorm();
        const bool dependent = !(d2_norm2 > dependence_tol2() * d_norm2);  // NaN: dependent
        // Dual direction r = R⁻¹ d₁ (upper triangular back substitution).
        for (Index i = 0; i < q_; ++i)
          r_(i) = d_(i);
        upper_solve_in_place(r_);
        Scalar t1 = inf;
        Index leave = -1;
        // In units of the unit normals: a row of norm 1e78 has multipliers and a dual direction
        // of order 1e-78, which an absolute threshold would take for rounding.
        const Scalar r_max =
            q_ > 0 ? vec(r_).head(q_).cwiseProduct(vec(active_norm_).head(q_)).cwiseAbs().maxCoeff()
                   : Scalar(0);
        const Scalar r_tol = options_.ratio_tolerance * (Scalar(1) + r_max);
        for (Index k = 0; k < q_; ++k) {
          if (!(r_(k) * active_norm_(k) > r_tol) || is_equality(active_id_(k))) continue;
          const Scalar t = mult_(k) / r_(k);
          if (t < t1) t1 = t, leave = k;
        }
        const Scalar t2 = dependent ? inf : -slack / d2_norm2;
        if (leave < 0 && dependent) {
          certify_infeasible(p, p_side);
          if (!certificate_holds())
            return finish(Status::NumericalFailure,
                          "infeasibility was detected but its certificate does not hold");
          return finish(Status::Infeasible, "the constraints admit no point (certificate set)");
        }
        if (dependent) {  // dual step only, then drop the blocking constraint
          for (Index k = 0; k < q_; ++k)
            mult_(k) -= t1 * r_(k);
          mult_p += t1;
          drop(leave);
          continue;
        }
        const Scalar t = t1 < t2 ? t1 : t2;
        free_step();
        vec(z_) += t * vec(step_);
        if (values_current)
          values_current = row_gram_.cols() == m + n && update_row_values(p, p_side, t),
          values_exact = false;
        for (Index k = 0; k < q_; ++k)
          mult_(k) -= t * r_(k);
        mult_p += t;
        slack += t * d2_norm2;
        if (t2 <= t1) {  // full step: p joins the working set
          append(p, p_side, mult_p);
          break;
        }
        // Partial step: a multiplier reached zero. Without a blocking multiplier the primal step
        // length was not a number (data at the edge of the floating-point range).
        if (leave < 0) return finish(Status::NumericalFailure, "the step length is not finite");
        drop(leave);
      }
    }
    return finish(Status::Ok, "");
  }

  // cz_ = C z, counted by `row_evaluations`.
  CTRL_SPEED_INLINE void evaluate_rows() {
    combine_columns<Scalar>(c_.data(), c_.rows(), c_.rows(), n_, z_.data(), cz_.data());
    ++row_evaluations_;
  }

  // G = C H⁻¹ [Cᵀ I] = (C J0)(C J0)ᵀ beside (C J0) J0ᵀ, by the shared product kernel. Without
  // rows there is nothing to update: G stays empty, and steps take no update.
  void form_row_gram() {
    if (m_ == 0) {
      row_gram_.resize(0, 0);
      return;
    }
    DynMatrix cj(m_, n_);
    row_gram_.resize(m_, m_ + n_);
    view_product<Scalar>(strided_view(c_), false, strided_view(j0_), false,
                         writable_strided_view(cj));
    view_product<Scalar>(strided_view(cj), false, strided_view(cj), true,
                         writable_strided_view(row_gram_.leftCols(m_)));
    view_product<Scalar>(strided_view(cj), false, strided_view(j0_), true,
                         writable_strided_view(row_gram_.rightCols(n_)));
  }

  // cz_ += t C J₂d₂ for the step of length t towards constraint (p, side), G formed, while
  // q + 1 ≤ nz / 2 (an update costs nc (q + 1), C z once more nc nz, and one search may
  // take several steps); returns whether it did. C J₂d₂ = C H⁻¹(n_p − N r) with
  // n_k = −side_k a_k, from the columns of G = C H⁻¹ [Cᵀ I] for p and the working set
  // (r = R⁻¹d₁ of the current working set).
  CTRL_NOINLINE bool update_row_values(Index p, int side, Scalar t) {
    if (2 * (q_ + 1) > n_) return false;
    for (Index k = -1; k < q_; ++k) {
      const bool entering = k < 0;
      const Scalar weight = entering ? Scalar(-side) * t : active_side_(k) * r_(k) * t;
      const Scalar* column = &row_gram_.coeffRef(0, entering ? p : active_id_(k));
      for (Index i = 0; i < m_; ++i)
        cz_(i) += weight * column[i];
    }
    return true;
  }

  // Whether the constraint (p, side) that updated row values proposed is violated: a bound on
  // z or no proposal as it stands, a row of C by its own value c_p z (which replaces the
  // updated one).
  CTRL_NOINLINE bool row_confirmed(Index p, int side) {
    if (p < 0 || p >= m_) return true;
    Scalar value = Scalar(0);
    for (Index j = 0; j < n_; ++j)
      value += c_(p, j) * z_(j);
    cz_(p) = value;
    const Scalar b = bound(p, side), scale = row_norm_(p);
    const Scalar miss = side * (value - b) / scale;
    return missed(p, miss, b / scale, scale);  // false for miss ≤ 0 or NaN
  }

  // Takes the unconstrained minimizer that `solve_cold` gave as the point, when nothing is
  // active and it is finite; returns whether it did.
  bool take_given_point() {
    if (z0_ == nullptr || q_ != 0 || !all_finite(cvec(*z0_), cvec(*cz0_))) return false;
    z_ = *z0_, cz_ = *cz0_;
    return true;
  }

  // The largest distance |z_j − b_j| of a variable from its active bound.
  Scalar active_bound_gap() const {
    Scalar gap = Scalar(0);
    for (Index k = 0; k < q_; ++k) {
      const Index id = active_id_(k);
      if (id >= m_) gap = std::max(gap, std::abs(z_(id - m_) - bound(id, active_side_(k))));
    }
    return gap;
  }

  // Whether every active row of C holds as an equality to primal_tolerance · max(|b|, 1) along
  // its unit normal (cz_ is C z), also after the active bounds move z by up to `gap` (which
  // moves c·z by at most √n ‖c‖ gap). Not relative to the row's terms as in `missed`: a row
  // whose variables are all near 0 at a bound of 0 is met to the rounding of the largest entry
  // of z, never to that of its own terms.
  bool active_rows_met(Scalar gap) const {
    const Scalar moved = std::sqrt(Scalar(n_)) * gap;
    for (Index k = 0; k < q_; ++k) {
      const Index id = active_id_(k);
      if (id >= m_) continue;
      // |b − c·z| / ‖c‖ + √n gap > tol · max(1, |b| / ‖c‖), without the divisions
      const Scalar b = bound(id, active_side_(k)), norm = row_norm_(id);
      if (std::abs(b - cz_(id)) + moved * norm >
          options_.primal_tolerance * std::max(norm, std::abs(b)))
        return false;
    }
    return true;
  }

  void snap_active_bounds() {
    for (Index k = 0; k < q_; ++k) {
      const Index id = active_id_(k);
      if (id >= m_) z_(id - m_) = bound(id, active_side_(k));
    }
  }

  // z = J v meets the active constraints only to the rounding of its largest entry: an input of
  // 100 beside inputs of 1e40 missed its row by 5e24. Newton steps z += J₁R⁻ᵀ(b − Nᵀz) on the
  // active set (Nᵀ J₁ = Rᵀ), each followed by setting the active bounds exactly, restore the
  // rows to the rounding of their own terms; the multipliers keep the accuracy of the data's
  // scale. Leaves cz_ = C z.
  void refine_active_set() {
    snap_active_bounds();
    evaluate_rows();
    for (int step = 0; step < 3 && !active_rows_met(Scalar(0)); ++step) {
      for (Index i = 0; i < q_; ++i) {  // forward substitution Rᵀ r = b − Nᵀz
        const Index id = active_id_(i);
        const int side = active_side_(i);
        Scalar s = side * ((id < m_ ? cz_(id) : z_(id - m_)) - bound(id, side));
        for (Index k = 0; k < i; ++k)
          s -= r_mat_(k, i) * r_(k);
        r_(i) = s * inverse_diagonal_(i);
      }
      // z += J₁ r
      combine_columns<Scalar>(j_.data(), j_.rows(), j_.rows(), q_, r_.data(), step_.data());
      vec(z_) += vec(step_);
      snap_active_bounds();
      evaluate_rows();
    }
  }

  Scalar dependence_tol2() const {
    const Scalar e = options_.dependence_tolerance;
    return e * e;
  }
  // Whether constraint id, missed by `miss` along its unit normal (bound b and norm `scale` in
  // the same units), counts as violated: by more than primal_tolerance · max(|b|, min(1, t)),
  // t = Σ_j |c_ij z_j| / ‖c_i‖ the size of the terms of its value (|z_j| for a bound). The
  // terms keep the test meaningful where z is tiny (a row of norm 1e66 on inputs of 1e-67 is
  // missed by 3 in its own units, 5e-67 along its normal); above 1 the test is absolute.
  bool missed(Index id, Scalar miss, Scalar b, Scalar scale) const {
    const Scalar tol = options_.primal_tolerance, a = std::abs(b);
    if (a >= Scalar(1) && std::isfinite(a)) return miss > tol * a;
    if (miss > tol) return true;  // missed beyond the largest allowance (terms of 1 or more)
    Scalar terms = Scalar(0);
    if (id < m_) {
      for (Index j = 0; j < n_; ++j)
        terms += std::abs(c_(id, j) * z_(j));
      terms /= scale;
    } else {
      terms = std::abs(z_(id - m_));
    }
    return miss > tol * std::max(a, std::min(Scalar(1), terms));
  }
  Scalar lower(Index id) const { return id < m_ ? (*l_)(id) : (*zl_)(id - m_); }
  Scalar upper(Index id) const { return id < m_ ? (*u_)(id) : (*zu_)(id - m_); }
  Scalar bound(Index id, int side) const { return side < 0 ? lower(id) : upper(id); }
  bool is_equality(Index id) const { return lower(id) == upper(id); }

  void resize(Index n, Index m) {
    n_ = n, m_ = m;
    j0_.resize(n, n), j_.resize(n, n), r_mat_.resize(n, n), upper_.resize(n, n);
    c_.resize(m, n), row_norm_.resize(m), cz_.resize(m);
    active_id_.resize(n), active_side_.resize(n), mult_.resize(n);
    d_.resize(n), r_.resize(n), step_.resize(n), v_.resize(n), z_.resize(n);
    inverse_diagonal_.resize(n), active_norm_.resize(n);
    y_.resize(m), w_.resize(n), cert_y_.resize(m), cert_w_.resize(n);
    state_.resize(n + m), target_.resize(n + m);
    z_.setZero(), y_.setZero(), w_.setZero(), cert_y_.setZero(), cert_w_.setZero();
  }

  void reset_factorization() {
    j_ = j0_;
    q_ = 0;
    state_.setZero();
  }

  // d = Jᵀ n for the normal n = −side · (row id of C or unit vector e_j).
  void normal_in_basis(Index id, int side) {
    if (id < m_) {
      for (Index i = 0; i < n_; ++i)  // the row, contiguous (step_ is free until J₂d₂)
        step_(i) = c_(id, i);
      dot_columns<Scalar>(j_.data(), j_.rows(), j_.rows(), n_, step_.data(), d_.data());
    } else {
      vec(d_) = mat(j_).row(id - m_).transpose();
    }
    if (side > 0) vec(d_) = -vec(d_);
  }

  // Adds constraint (id, side) to the factorization, with d = Jᵀn and step = J₂d₂ already
  // computed: one Householder reflection of J's columns q..n−1 maps d[q..n) onto −sign(d_q)
  // ‖d[q..n)‖ e_q. With v = d[q..n) + sign(d_q) ‖d[q..n)‖ e_q (no cancellation), the update
  // J₂ −= β (J₂v) vᵀ reuses the step for J₂v = step + sign(d_q) ‖d[q..n)‖ J e_q: a rank-one
  // update, where a chain of Givens rotations would wait on a square root per column.
  void append(Index id, int side, Scalar multiplier) {
    const Index rest = n_ - q_ - 1;  // entries of d below d[q]
    const Scalar below2 = rest > 0 ? vec(d_).segment(q_ + 1, rest).squaredNorm() : Scalar(0);
    if (below2 > Scalar(0)) {
      const Scalar head = d_(q_), norm = std::sqrt(head * head + below2);
      const Scalar signed_norm = head < Scalar(0) ? -norm : norm;
      d_(q_) = head + signed_norm;
      const Scalar beta = Scalar(1) / (norm * (norm + std::abs(head)));       // 2 / vᵀv
      add_scaled(j_.rows(), signed_norm, &j_.coeffRef(0, q_), step_.data());  // J₂v
      vec(step_) *= beta;
      for (Index j = q_; j < n_; ++j)  // J₂ −= (β J₂v) vᵀ, column by column
        add_scaled(j_.rows(), -d_(j), step_.data(), &j_.coeffRef(0, j));
      d_(q_) = -signed_norm;
    }
    for (Index i = 0; i <= q_; ++i)
      r_mat_(i, q_) = d_(i);
    inverse_diagonal_(q_) = Scalar(1) / d_(q_);
    active_id_(q_) = id, active_side_(q_) = side, mult_(q_) = multiplier;
    active_norm_(q_) = id < m_ ? row_norm_(id) : Scalar(1);
    state_(id) = side;
    ++q_;
  }

  // step = J₂d₂, the columns of J from q on combined by d[q..n).
  void free_step() {
    combine_columns<Scalar>(&j_.coeffRef(0, q_), j_.rows(), j_.rows(), n_ - q_, &d_.coeffRef(q_),
                            step_.data());
  }

  // Adds (id, side) unless its normal depends on the working set; returns whether it did.
  bool add(Index id, int side) {
    normal_in_basis(id, side);
    // A full working set, or a NaN from data at the edge of the range, counts as dependent.
    if (q_ >= n_ ||
        !(vec(d_).tail(n_ - q_).squaredNorm() > dependence_tol2() * vec(d_).squaredNorm()))
      return false;
    free_step();
    append(id, side, Scalar(0));
    return true;
  }

  // Removes the constraint at position k and restores R to triangular form.
  void drop(Index k) {
    state_(active_id_(k)) = 0;
    for (Index j = k; j < q_ - 1; ++j) {
      for (Index i = 0; i <= j + 1; ++i)
        r_mat_(i, j) = r_mat_(i, j + 1);
      active_id_(j) = active_id_(j + 1), active_side_(j) = active_side_(j + 1);
      mult_(j) = mult_(j + 1), active_norm_(j) = active_norm_(j + 1);
    }
    --q_;
    for (Index j = k; j < q_; ++j) {  // R is Hessenberg from column k on
      const Scalar a = r_mat_(j, j), b = r_mat_(j + 1, j);
      if (b == Scalar(0)) {
        inverse_diagonal_(j) = Scalar(1) / a;
        continue;
      }
      const Scalar h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
      r_mat_(j, j) = h, r_mat_(j + 1, j) = Scalar(0);
      inverse_diagonal_(j) = Scalar(1) / h;
      for (Index col = j + 1; col < q_; ++col) {
        const Scalar x = r_mat_(j, col), y = r_mat_(j + 1, col);
        r_mat_(j, col) = c * x + s * y;
        r_mat_(j + 1, col) = -s * x + c * y;
      }
      rotate_columns(j, j + 1, c, s);
    }
  }

  void rotate_columns(Index a, Index b, Scalar c, Scalar s) {
    for (Index i = 0; i < n_; ++i) {
      const Scalar x = j_(i, a), y = j_(i, b);
      j_(i, a) = c * x + s * y;
      j_(i, b) = -s * x + c * y;
    }
  }

  // Overwrites the first q entries of v with R⁻¹v, R the upper triangle of r_mat_, column by
  // column: each solved entry updates the ones above it down a contiguous column of R
  // (independent updates), where the dot-product form walks a row of the column-major R with
  // one dependent chain per entry. The stored reciprocals of R's diagonal keep divisions off
  // that chain.
  template <class V>
  void upper_solve_in_place(V& v) const {
    for (Index k = q_ - 1; k >= 0; --k) {
      const Scalar vk = v(k) * inverse_diagonal_(k);
      v(k) = vk;
      const Scalar* column = &r_mat_.coeffRef(0, k);
      for (Index i = 0; i < k; ++i)
        v(i) -= column[i] * vk;
    }
  }

  // Minimizer of the objective on the working set (as equalities) and its multipliers:
  // z = J [R⁻ᵀ b_A; −J₂ᵀg], multipliers R⁻¹(R⁻ᵀ b_A + J₁ᵀg).
  void compute_point() {
    dot_columns<Scalar>(j_.data(), j_.rows(), j_.rows(), n_, g_->data(), v_.data());  // Jᵀg
    for (Index i = 0; i < q_; ++i) {  // forward substitution Rᵀ x = b_A
      const Index id = active_id_(i);
      const int side = active_side_(i);
      Scalar s = -side * bound(id, side);
      for (Index k = 0; k < i; ++k)
        s -= r_mat_(k, i) * r_(k);
      r_(i) = s * inverse_diagonal_(i);
    }
    for (Index i = 0; i < q_; ++i)  // back substitution R λ = x + J₁ᵀg
      mult_(i) = r_(i) + v_(i);
    upper_solve_in_place(mult_);
    for (Index i = 0; i < q_; ++i)
      v_(i) = r_(i);
    for (Index i = q_; i < n_; ++i)
      v_(i) = -v_(i);
    combine_columns<Scalar>(j_.data(), j_.rows(), j_.rows(), n_, v_.data(), z_.data());
  }

  // Drops the inequality with the most negative multiplier, recomputes the point, and repeats
  // while one is below −relative · max_k |mult_k| ‖n_k‖; returns how many were dropped.
  // Multipliers are compared per unit normal, mult_k ‖n_k‖: a row of norm 3e-122 carries a
  // multiplier of 1.6e245 for a force of 4.7e123, next to which the −4.5e121 of a row of norm 4
  // (a force of −1.8e122, the sign of a row that must leave) is not rounding. The norms enter
  // relative to the largest active one, so that a force cannot overflow (−3e307 on a row of
  // norm 64 would be −∞, and −ε·∞ a threshold that nothing passes).
  Index drop_negative_multipliers(Scalar relative) {
    Index dropped = 0;
    for (;;) {
      Scalar norm_max = Scalar(0);
      for (Index k = 0; k < q_; ++k)
        norm_max = std::max(norm_max, active_norm_(k));
      Scalar largest = Scalar(0);
      if (relative > Scalar(0))
        for (Index k = 0; k < q_; ++k)
          largest = std::max(largest, std::abs(mult_(k)) * (active_norm_(k) / norm_max));
      Index worst = -1;
      Scalar worst_force = -relative * largest;
      for (Index k = 0; k < q_; ++k) {
        const Scalar force = mult_(k) * (active_norm_(k) / norm_max);
        if (!is_equality(active_id_(k)) && force < worst_force) worst_force = force, worst = k;
      }
      if (worst < 0) return dropped;
      drop(worst);
      ++iterations_, ++dropped;
      compute_point();
    }
  }

  void clamp_multipliers() {
    for (Index k = 0; k < q_; ++k)
      if (!is_equality(active_id_(k)) && mult_(k) < Scalar(0)) mult_(k) = Scalar(0);
  }

  // Farkas certificate from the last step: weight 1 on p, −r on the working set.
  void certify_infeasible(Index p, int p_side) {
    cert_y_.setZero(), cert_w_.setZero();
    auto put = [&](Index id, int side, Scalar weight) {
      if (id < m_)
        cert_y_(id) += side * weight;
      else
        cert_w_(id - m_) += side * weight;
    };
    put(p, p_side, Scalar(1));
    for (Index k = 0; k < q_; ++k) {
      // An inequality's weight is −r_k ≥ 0 up to rounding (r_k below the ratio-test threshold).
      const bool equality = is_equality(active_id_(k));
      put(active_id_(k), active_side_(k), equality || r_(k) < Scalar(0) ? -r_(k) : Scalar(0));
    }
  }

  // Checks the Farkas certificate independently of how it was built: Σ max(u_i y_i, l_i y_i) +
  // Σ max(zu_j w_j, zl_j w_j) < 0 (an infinite bound on the side a weight needs makes it +∞)
  // and Cᵀy + w = 0 up to √ε of the size of its largest column of terms. Data near the overflow
  // threshold can make the dual steps claim infeasibility of a feasible problem; then this fails.
  bool certificate_holds() const {
    // An infinite weight (a dual step at the overflow threshold) proves nothing: ∞ − ∞ in
    // Cᵀy + w would pass any relative test.
    if (!all_finite(cvec(cert_y_), cvec(cert_w_))) return false;
    const auto support = [](Scalar lo, Scalar hi, Scalar weight) {
      if (weight == Scalar(0)) return Scalar(0);
      return weight > Scalar(0) ? hi * weight : lo * weight;
    };
    Scalar value = Scalar(0);
    for (Index i = 0; i < m_; ++i)
      value += support(lower(i), upper(i), cert_y_(i));
    for (Index j = 0; j < n_; ++j)
      value += support(lower(m_ + j), upper(m_ + j), cert_w_(j));
    // A sum that overflows (−∞ here, ∞ in a column's terms below) proves nothing either.
    if (!(value < Scalar(0)) || !std::isfinite(value)) return false;
    // Cᵀy + w against the size of the certificate's largest column of terms.
    Scalar largest = Scalar(0), worst = Scalar(0);
    for (Index j = 0; j < n_; ++j) {
      Scalar normal = cert_w_(j), size = std::abs(cert_w_(j));
      for (Index i = 0; i < m_; ++i) {
        normal += c_(i, j) * cert_y_(i);
        size += std::abs(c_(i, j) * cert_y_(i));
      }
      largest = std::max(largest, size);
      worst = std::max(worst, std::abs(normal));
    }
    const Scalar tol = std::sqrt(std::numeric_limits<Scalar>::epsilon());
    return largest < std::numeric_limits<Scalar>::infinity() &&
           worst <= tol * largest + std::numeric_limits<Scalar>::min();
  }

  Outcome finish(Status status, const char* message) {
    y_.setZero(), w_.setZero();
    for (Index k = 0; k < q_; ++k) {
      const Index id = active_id_(k);
      const Scalar value = active_side_(k) * mult_(k);
      if (id < m_) {
        y_(id) = value;
      } else {
        w_(id - m_) = value;
        // z = J v meets an active bound only to the rounding of the largest entry of z.
        if (status == Status::Ok) z_(id - m_) = bound(id, active_side_(k));
      }
    }
    // An optimal z is J v from the last compute_point, and JᵀHJ = I makes ½zᵀHz = ½‖v‖²;
    // any other iterate is measured as ½‖Lᵀz‖².
    if (status != Status::Ok)
      for (Index i = 0; i < n_; ++i) {  // v = Lᵀz, Lᵀ the upper triangle of upper_
        Scalar sum = Scalar(0);
        for (Index j = i; j < n_; ++j)
          sum += upper_(i, j) * z_(j);
        v_(i) = sum;
      }
    objective_ = Scalar(0.5) * vec(v_).squaredNorm() + cvec(*g_).dot(vec(z_));
    target_ = state_;
    if (status == Status::Ok && !all_finite(vec(z_), vec(y_), vec(w_), objective_))
      return {Status::NumericalFailure, "the solution or a multiplier is not finite"};
    if (status == Status::Ok) {
      // √n Σ_k |λ_k| ‖n_k‖ bounds Cᵀy + w; where it overflows (g of DBL_MAX balanced by
      // multipliers of 4e307 on rows of 4), stationarity cannot be evaluated, let alone hold.
      Scalar terms = Scalar(0);
      for (Index k = 0; k < q_; ++k)
        terms += std::abs(mult_(k)) * active_norm_(k);
      if (!(std::sqrt(Scalar(n_)) * terms < std::numeric_limits<Scalar>::infinity()))
        return {Status::NumericalFailure, "the multipliers' terms overflow"};
    }
    return {status, message};
  }

  Index n_ = Nz == Dynamic ? 0 : Nz, m_ = Nc == Dynamic ? 0 : Nc;
  QpOptions<Scalar> options_{};
  HessianMatrix j0_, j_, r_mat_, upper_;
  ConstraintMatrix c_;
  ConstraintVector row_norm_, cz_;
  DynMatrix row_gram_;                  // C H⁻¹ [Cᵀ I], nc by nc + nz, with row-value updates
  Vector<Scalar, Dynamic> setup_work_;  // the definiteness certificate's workspace
  StorageVector<Index, Nz> active_id_;
  StorageVector<int, Nz> active_side_;
  PrimalVector mult_, d_, r_, step_, v_, z_, w_, cert_w_;
  PrimalVector inverse_diagonal_;  // 1 / R(k, k) for k < q
  PrimalVector active_norm_;       // ‖n_k‖ of the k-th active normal (row norm, 1 for a bound)
  ConstraintVector y_, cert_y_;
  WorkingSet state_, target_;
  Index q_ = 0;
  Index iterations_ = 0;
  Index row_evaluations_ = 0;
  Scalar objective_ = Scalar(0);
  bool ready_ = false;
  bool update_rows_ = false;  // set_row_value_updates
  // The arguments of the running solve (valid only during `solve`).
  const PrimalVector* g_ = nullptr;
  const ConstraintVector* l_ = nullptr;
  const ConstraintVector* u_ = nullptr;
  const PrimalVector* zl_ = nullptr;
  const PrimalVector* zu_ = nullptr;
  const PrimalVector* z0_ = nullptr;
  const ConstraintVector* cz0_ = nullptr;
};

/// One-off solve of min ½ zᵀHz + gᵀz s.t. l ≤ Cz ≤ u, zl ≤ z ≤ zu with the sizes given:
/// `solve_qp<double, 5, 3>(H, g, C, l, u, zl, zu)` (Nz or Nc may be `Dynamic`). Every argument
/// may be an Eigen expression. value() is z; statuses as `DenseQpSolver::setup` and `solve`
/// (value() then holds the last iterate, or zeros when the data were rejected).
template <typename Scalar, int Nz, int Nc, class DH, class DG, class DC, class DL, class DU,
          class DZL, class DZU>
Result<Vector<Scalar, Nz>> solve_qp(const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DG>& g,
                                    const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DL>& l,
                                    const Eigen::MatrixBase<DU>& u,
                                    const Eigen::MatrixBase<DZL>& zl,
                                    const Eigen::MatrixBase<DZU>& zu,
                                    const QpOptions<Scalar>& options = {}) {
  DenseQpSolver<Scalar, Nz, Nc> solver;
  solver.options() = options;
  const Outcome set = solver.setup(H, C);
  if (!set.ok())
    return {set.status(), set.message(), Vector<Scalar, Nz>::Zero(Nz == Dynamic ? H.cols() : Nz)};
  const Outcome solved = solver.solve(g, l, u, zl, zu, QpStart::Cold);
  if (!solved.ok()) return {solved.status(), solved.message(), solver.z()};
  return Result<Vector<Scalar, Nz>>(solver.z());
}

/// `solve_qp` with the scalar and the sizes taken from the arguments: Nz is H's compile-time
/// row count, Nc is C's (`Dynamic` for run-time sized matrices), so
/// `solve_qp(H, VectorXd::Ones(3), C, l, u, zl, zu)` solves with run-time sizes.
template <class DH, class DG, class DC, class DL, class DU, class DZL, class DZU>
Result<Vector<typename DH::Scalar, DH::RowsAtCompileTime>> solve_qp(
    const Eigen::MatrixBase<DH>& H, const Eigen::MatrixBase<DG>& g, const Eigen::MatrixBase<DC>& C,
    const Eigen::MatrixBase<DL>& l, const Eigen::MatrixBase<DU>& u,
    const Eigen::MatrixBase<DZL>& zl, const Eigen::MatrixBase<DZU>& zu,
    const QpOptions<typename DH::Scalar>& options = {}) {
  return solve_qp<typename DH::Scalar, DH::RowsAtCompileTime, DC::RowsAtCompileTime>(
      H, g, C, l, u, zl, zu, options);
}

}  // namespace ctrl
