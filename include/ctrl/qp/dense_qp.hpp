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

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/symmetric.hpp"

namespace ctrl {

/// How a solve chooses its first working set.
enum class QpStart {
  Cold,  ///< Start from the unconstrained minimizer (only the equalities active).
  Warm,  ///< Start from the working set of the previous solve or of `set_working_set`.
};

/// Settings of `DenseQpSolver`.
template <typename Scalar>
struct QpSettings {
  /// Cap on the working-set changes of one solve (status `MaxIterations` when reached).
  int max_iterations = 1000;
  /// A constraint counts as violated when it misses its bound by more than
  /// primal_tolerance · max(1, |bound|) (distance measured along the unit row normal).
  Scalar primal_tolerance = Scalar(1e-10);
  /// Wall-clock budget of one solve in seconds; 0 means none (status `TimeLimit` when spent).
  double time_limit = 0.0;
};

/// Dual active-set QP solver that keeps the factorization of H and its working set between
/// solves, for repeated problems with the same H and C and changing g and bounds (LTI MPC).
///
/// Sizes: Nz variables and Nc general rows, fixed (the default use) or `Dynamic`. With fixed
/// sizes, `solve` allocates nothing on the heap. `setup` must succeed before `solve`.
template <typename Scalar, int Nz, int Nc>
class DenseQpSolver {
 public:
  /// Number of constraints: Nc general rows followed by Nz simple bounds.
  static constexpr int Nt = (Nz == Dynamic || Nc == Dynamic) ? Dynamic : Nz + Nc;
  using VectorZ = Vector<Scalar, Nz>;
  using VectorC = Vector<Scalar, Nc>;
  using MatrixZ = SquareMatrix<Scalar, Nz>;
  using MatrixCZ = Matrix<Scalar, Nc, Nz>;
  /// State of every constraint: entry i < nc is row i of C, entry nc + j is the bound on z_j;
  /// −1 active at its lower bound, +1 active at its upper bound, 0 inactive.
  using WorkingSet = Eigen::Matrix<int, Nt, 1>;

  /// Factors H (once) and stores C. Fails with `InvalidInput` for non-finite or mismatched data
  /// or an asymmetric H, and `NotConvex` when H is not positive definite.
  Outcome setup(const MatrixZ& H, const MatrixCZ& C) {
    ready_ = false;
    if (H.rows() != H.cols() || C.cols() != H.rows() || H.rows() == 0)
      return {Status::InvalidInput, "H must be square and non-empty, C must have H's columns"};
    if (!all_finite(H, C)) return {Status::InvalidInput, "H or C is not finite"};
    // The checks and the factorization run on run-time sized copies: setup may allocate, and
    // the code is shared by every fixed size.
    const DynMatrix h_copy = H;
    if (!is_symmetric(h_copy)) return {Status::InvalidInput, "H is not symmetric"};
    const Index n = H.rows(), m = C.rows();
    resize(n, m);
    DynMatrix factor = h_copy;
    if (!cholesky_in_place(factor)) return {Status::NotConvex, "H is not positive definite"};
    const auto diag = factor.diagonal();
    const Scalar low = diag.minCoeff(), high = diag.maxCoeff();  // pivots of H = LLᵀ
    if (!(low * low > default_check_tolerance<Scalar>() * high * high))
      return {Status::NotConvex, "H is not positive definite (numerically singular)"};
    DynMatrix j0 = DynMatrix::Identity(n, n);
    lower_transpose_solve_in_place(factor, j0);  // J0 = L⁻ᵀ, so J0ᵀ H J0 = I
    j0_ = j0;
    for (Index j = 0; j < n; ++j)  // U = Lᵀ
      for (Index i = 0; i < n; ++i)
        upper_(i, j) = i <= j ? factor(j, i) : Scalar(0);
    c_ = C;
    for (Index i = 0; i < m; ++i) {
      const Scalar norm = mat(c_).row(i).norm();
      row_norm_(i) = norm > Scalar(0) ? norm : Scalar(1);
    }
    reset_factorization();
    target_.setZero();
    ready_ = true;
    return {};
  }

  /// Solves the QP for this g and these bounds. `QpStart::Warm` starts from the last working
  /// set (or the one given to `set_working_set`); a working set that no longer fits the data is
  /// trimmed, never trusted, so a warm start cannot stick on an earlier infeasibility.
  ///
  /// Statuses: `Optimal` (z, y, w satisfy the KKT conditions), `Infeasible` (the certificate
  /// holds), `MaxIterations`, `TimeLimit` (z is then the last dual-feasible iterate),
  /// `InvalidInput` (setup missing, wrong sizes, NaN, l > u, a lower bound of +∞ or an upper
  /// bound of −∞), `NumericalFailure` (the result is not finite). The arguments are never
  /// modified.
  Outcome solve(const VectorZ& g, const VectorC& l, const VectorC& u, const VectorZ& zl,
                const VectorZ& zu, QpStart start = QpStart::Warm) {
    iterations_ = 0;
    if (!ready_) return fail(Status::InvalidInput, "setup has not succeeded");
    const Index n = n_, m = m_;
    if (g.size() != n || l.size() != m || u.size() != m || zl.size() != n || zu.size() != n)
      return fail(Status::InvalidInput, "g, l, u, zl, zu have the wrong sizes");
    if (!all_finite(g)) return fail(Status::InvalidInput, "g is not finite");
    for (Index i = 0; i < m; ++i)
      if (!bounds_valid(l(i), u(i))) return fail(Status::InvalidInput, "bad bounds l, u on Cz");
    for (Index j = 0; j < n; ++j)
      if (!bounds_valid(zl(j), zu(j))) return fail(Status::InvalidInput, "bad bounds zl, zu on z");
    g_ = &g, l_ = &l, u_ = &u, zl_ = &zl, zu_ = &zu;
    const auto clock_start = std::chrono::steady_clock::now();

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
    // Make the start dual feasible: drop inequalities with negative multipliers.
    compute_point();
    for (;;) {
      Index worst = -1;
      Scalar worst_mult = Scalar(0);
      for (Index k = 0; k < q_; ++k)
        if (!is_equality(active_id_(k)) && mult_(k) < worst_mult) worst_mult = mult_(k), worst = k;
      if (worst < 0) break;
      drop(worst);
      ++iterations_;
      compute_point();
    }
    clamp_multipliers();

    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    bool polished = true;
    for (;;) {
      // The most violated constraint, measured along its unit normal.
      Index p = -1;
      int p_side = 0;
      Scalar p_violation = Scalar(0);
      vec(cz_).noalias() = mat(c_) * vec(z_);
      for (Index id = 0; id < m + n; ++id) {
        if (state_(id) != 0) continue;
        const Scalar lo = id < m ? l(id) : zl(id - m), hi = id < m ? u(id) : zu(id - m);
        const Scalar value = id < m ? cz_(id) : z_(id - m);
        const Scalar scale = id < m ? row_norm_(id) : Scalar(1);
        if (value < lo - tolerance(lo)) {
          const Scalar v = (lo - value) / scale;
          if (v > p_violation) p_violation = v, p = id, p_side = -1;
        } else if (value > hi + tolerance(hi)) {
          const Scalar v = (value - hi) / scale;
          if (v > p_violation) p_violation = v, p = id, p_side = 1;
        }
      }
      if (p < 0) {
        if (polished) break;
        compute_point();  // recompute the point from the factorization, then re-check
        clamp_multipliers();
        polished = true;
        continue;
      }
      polished = false;
      // s = n_pᵀz − b_p < 0 is the signed slack of the chosen side.
      Scalar slack = p_side * (bound(p, p_side) - (p < m ? cz_(p) : z_(p - m)));
      Scalar mult_p = Scalar(0);
      for (;;) {
        if (iterations_ >= settings_.max_iterations)
          return finish(Status::MaxIterations, "iteration cap reached");
        if (settings_.time_limit > 0.0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count() >
                settings_.time_limit)
          return finish(Status::TimeLimit, "time budget spent");
        ++iterations_;
        normal_in_basis(p, p_side);  // d = Jᵀ n_p
        const Index free = n - q_;
        const Scalar d_norm2 = vec(d_).squaredNorm();
        const Scalar d2_norm2 = vec(d_).tail(free).squaredNorm();
        const bool dependent = d2_norm2 <= dependence_tol2() * d_norm2;
        // Dual direction r = R⁻¹ d₁ (upper triangular back substitution).
        for (Index i = q_ - 1; i >= 0; --i) {
          Scalar s = d_(i);
          for (Index k = i + 1; k < q_; ++k)
            s -= r_mat_(i, k) * r_(k);
          r_(i) = s / r_mat_(i, i);
        }
        Scalar t1 = inf;
        Index leave = -1;
        const Scalar r_tol =
            Scalar(1e3) * std::numeric_limits<Scalar>::epsilon() *
            (Scalar(1) + (q_ > 0 ? vec(r_).head(q_).cwiseAbs().maxCoeff() : Scalar(0)));
        for (Index k = 0; k < q_; ++k) {
          if (is_equality(active_id_(k)) || !(r_(k) > r_tol)) continue;
          const Scalar t = mult_(k) / r_(k);
          if (t < t1) t1 = t, leave = k;
        }
        const Scalar t2 = dependent ? inf : -slack / d2_norm2;
        if (leave < 0 && dependent) {
          certify_infeasible(p, p_side);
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
        vec(step_).noalias() = mat(j_).rightCols(free) * vec(d_).tail(free);
        vec(z_) += t * vec(step_);
        for (Index k = 0; k < q_; ++k)
          mult_(k) -= t * r_(k);
        mult_p += t;
        slack += t * d2_norm2;
        if (t2 <= t1) {  // full step: p joins the working set
          append(p, p_side, mult_p);
          break;
        }
        drop(leave);  // partial step: a multiplier reached zero
      }
    }
    return finish(Status::Optimal, "");
  }

  /// Sets the working set the next warm solve starts from (entries as in `working_set()`;
  /// out-of-range values count as inactive). Takes effect at the next `solve(…, Warm)`.
  Outcome set_working_set(const WorkingSet& ws) {
    if (!ready_ || ws.size() != target_.size())
      return {Status::InvalidInput, "working set has the wrong size or setup has not succeeded"};
    for (Index i = 0; i < ws.size(); ++i)
      target_(i) = ws(i) < 0 ? -1 : (ws(i) > 0 ? 1 : 0);
    return {};
  }

  /// The working set at the end of the last solve.
  const WorkingSet& working_set() const { return state_; }
  /// Solution of the last solve (the last iterate when it did not succeed).
  const VectorZ& z() const { return z_; }
  /// Multipliers of the rows of C (sign convention in the file comment).
  const VectorC& y() const { return y_; }
  /// Multipliers of the simple bounds.
  const VectorZ& w() const { return w_; }
  /// After `Infeasible`: y and w with Cᵀy + w = 0 and Σ max(u_i y_i, l_i y_i) +
  /// Σ max(zu_j w_j, zl_j w_j) < 0, which no feasible z allows (Farkas).
  const VectorC& certificate_y() const { return cert_y_; }
  /// Bound part of the infeasibility certificate.
  const VectorZ& certificate_w() const { return cert_w_; }
  /// ½ zᵀHz + gᵀz at z.
  Scalar objective() const { return objective_; }
  /// Working-set changes made by the last solve.
  int iterations() const { return iterations_; }
  /// Number of active constraints after the last solve.
  Index active_count() const { return q_; }
  QpSettings<Scalar>& settings() { return settings_; }
  const QpSettings<Scalar>& settings() const { return settings_; }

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

  static bool bounds_valid(Scalar lo, Scalar hi) {
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    return !std::isnan(lo) && !std::isnan(hi) && lo <= hi && lo != inf && hi != -inf;
  }
  static Scalar dependence_tol2() {
    const Scalar e = Scalar(1e4) * std::numeric_limits<Scalar>::epsilon();
    return e * e;
  }
  Scalar tolerance(Scalar b) const {
    const Scalar a = std::abs(b);
    return settings_.primal_tolerance * (a > Scalar(1) && std::isfinite(a) ? a : Scalar(1));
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
    if (id < m_)
      vec(d_).noalias() = mat(j_).transpose() * mat(c_).row(id).transpose();
    else
      vec(d_) = mat(j_).row(id - m_).transpose();
    if (side > 0) vec(d_) = -vec(d_);
  }

  // Adds constraint (id, side) to the factorization with d already computed.
  void append(Index id, int side, Scalar multiplier) {
    for (Index i = n_ - 1; i > q_; --i) {  // rotate d[q+1..n) into d[q]
      const Scalar a = d_(i - 1), b = d_(i);
      if (b == Scalar(0)) continue;
      const Scalar h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
      d_(i - 1) = h, d_(i) = Scalar(0);
      rotate_columns(i - 1, i, c, s);
    }
    for (Index i = 0; i <= q_; ++i)
      r_mat_(i, q_) = d_(i);
    active_id_(q_) = id, active_side_(q_) = side, mult_(q_) = multiplier;
    state_(id) = side;
    ++q_;
  }

  // Adds (id, side) unless its normal depends on the working set; returns whether it did.
  bool add(Index id, int side) {
    normal_in_basis(id, side);
    if (vec(d_).tail(n_ - q_).squaredNorm() <= dependence_tol2() * vec(d_).squaredNorm())
      return false;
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
      mult_(j) = mult_(j + 1);
    }
    --q_;
    for (Index j = k; j < q_; ++j) {  // R is Hessenberg from column k on
      const Scalar a = r_mat_(j, j), b = r_mat_(j + 1, j);
      if (b == Scalar(0)) continue;
      const Scalar h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
      r_mat_(j, j) = h, r_mat_(j + 1, j) = Scalar(0);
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

  // Minimizer of the objective on the working set (as equalities) and its multipliers:
  // z = J [R⁻ᵀ b_A; −J₂ᵀg], multipliers R⁻¹(R⁻ᵀ b_A + J₁ᵀg).
  void compute_point() {
    vec(v_).noalias() = mat(j_).transpose() * cvec(*g_);  // Jᵀg
    for (Index i = 0; i < q_; ++i) {                      // forward substitution Rᵀ x = b_A
      const Index id = active_id_(i);
      const int side = active_side_(i);
      Scalar s = -side * bound(id, side);
      for (Index k = 0; k < i; ++k)
        s -= r_mat_(k, i) * r_(k);
      r_(i) = s / r_mat_(i, i);
    }
    for (Index i = q_ - 1; i >= 0; --i) {  // back substitution R λ = x + J₁ᵀg
      Scalar s = r_(i) + v_(i);
      for (Index k = i + 1; k < q_; ++k)
        s -= r_mat_(i, k) * mult_(k);
      mult_(i) = s / r_mat_(i, i);
    }
    for (Index i = 0; i < q_; ++i)
      v_(i) = r_(i);
    for (Index i = q_; i < n_; ++i)
      v_(i) = -v_(i);
    vec(z_).noalias() = mat(j_) * vec(v_);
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

  Outcome finish(Status status, const char* message) {
    y_.setZero(), w_.setZero();
    for (Index k = 0; k < q_; ++k) {
      const Index id = active_id_(k);
      const Scalar value = active_side_(k) * mult_(k);
      if (id < m_)
        y_(id) = value;
      else
        w_(id - m_) = value;
    }
    vec(v_).noalias() = mat(upper_).template triangularView<Eigen::Upper>() * vec(z_);
    objective_ = Scalar(0.5) * vec(v_).squaredNorm() + cvec(*g_).dot(vec(z_));
    target_ = state_;
    if (status == Status::Ok && !vec(z_).allFinite())
      return {Status::NumericalFailure, "the solution is not finite"};
    return {status, message};
  }

  Outcome fail(Status status, const char* message) { return {status, message}; }

  Index n_ = Nz == Dynamic ? 0 : Nz, m_ = Nc == Dynamic ? 0 : Nc;
  QpSettings<Scalar> settings_{};
  MatrixZ j0_, j_, r_mat_, upper_;
  Matrix<Scalar, Nc, Nz> c_;
  VectorC row_norm_, cz_;
  Eigen::Matrix<Index, Nz, 1> active_id_;
  Eigen::Matrix<int, Nz, 1> active_side_;
  VectorZ mult_, d_, r_, step_, v_, z_, w_, cert_w_;
  VectorC y_, cert_y_;
  WorkingSet state_, target_;
  Index q_ = 0;
  int iterations_ = 0;
  Scalar objective_ = Scalar(0);
  bool ready_ = false;
  const VectorZ* g_ = nullptr;
  const VectorC* l_ = nullptr;
  const VectorC* u_ = nullptr;
  const VectorZ* zl_ = nullptr;
  const VectorZ* zu_ = nullptr;
};

/// One-off solve of min ½ zᵀHz + gᵀz s.t. l ≤ Cz ≤ u, zl ≤ z ≤ zu (see `DenseQpSolver`).
/// value() is z; statuses as `DenseQpSolver::setup` and `solve` (value() then holds the last
/// iterate, or zeros when the data were rejected).
template <typename Scalar, int Nz, int Nc>
Result<Vector<Scalar, Nz>> solve_qp(const SquareMatrix<Scalar, Nz>& H, const Vector<Scalar, Nz>& g,
                                    const Matrix<Scalar, Nc, Nz>& C, const Vector<Scalar, Nc>& l,
                                    const Vector<Scalar, Nc>& u, const Vector<Scalar, Nz>& zl,
                                    const Vector<Scalar, Nz>& zu) {
  DenseQpSolver<Scalar, Nz, Nc> solver;
  const Outcome set = solver.setup(H, C);
  if (!set.ok()) return {set.status(), set.message(), Vector<Scalar, Nz>::Zero(g.size())};
  const Outcome solved = solver.solve(g, l, u, zl, zu, QpStart::Cold);
  if (!solved.ok()) return {solved.status(), solved.message(), solver.z()};
  return Result<Vector<Scalar, Nz>>(solver.z());
}

}  // namespace ctrl
