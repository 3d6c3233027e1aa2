#pragma once
/// \file
/// Linear MPC by a primal-dual interior-point method whose Newton steps run the Riccati
/// recursion: the problem of `LinearMpc` (eqs. 3.55–3.57, ½-weighted, with references),
///
///     minimize  Σ_{k<N} ½ (δx_kᵀ Q δx_k + δu_kᵀ R δu_k) + ½ δx_Nᵀ Qf δx_N
///     subject to x_{k+1} = A x_k + B u_k,  u_min ≤ u_k ≤ u_max,  x_min ≤ x_k ≤ x_max (k ≥ 1),
///                ‖δx_N‖∞ ≤ r_N,
///
/// kept in its stage-wise (uncondensed) form. Each bound gets a multiplier λ ≥ 0; a Newton step
/// on the perturbed KKT conditions is an equality-constrained LQ problem whose weights are
/// Q and R plus the barrier's curvature Σ = λ/s (s the distance to the bound), solved by the
/// backward Riccati recursion of eqs. 3.19–3.20 and a forward pass. With Mehrotra's
/// predictor-corrector (two right-hand sides per factorization) an iteration costs
/// O(N (Nx³ + Nx² Nu + Nu³)): linear in the horizon, where the condensed QP of `LinearMpc`
/// grows as N² per active-set change and N³ to set up. Every success is certified by the KKT
/// conditions of the stage-wise problem (stationarity through the costates, dynamics,
/// complementarity) before `Ok` is returned.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/storage.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/mpc/linear_mpc_problem.hpp"
#include "ctrl/mpc/linear_mpc_qp.hpp"
#include "ctrl/mpc/mpc_plan.hpp"

namespace ctrl {

/// Options of `RiccatiMpc`.
template <typename Scalar>
struct RiccatiMpcOptions {
  /// Cap on the interior-point iterations of one step (status `MaxIterations` when reached).
  Index max_iterations = 60;
  /// The step is solved when the stationarity and dynamics residuals are at most `tolerance`
  /// times the scale of the data, and every complementarity product s·λ at most
  /// `complementarity_tolerance` times it. The residuals' floor is rounding summed along the
  /// horizon's costates, so their default is √ε/10 (1.5e-9 in double); s·λ goes to zero
  /// quadratically near the solution, and its tight default ε^¾ (1.8e-12 in double, 6.5e-6 in
  /// float) keeps the inputs within about 1e-7 of the exact optimum in double.
  Scalar tolerance = std::sqrt(std::numeric_limits<Scalar>::epsilon()) / Scalar(10);
  /// See `tolerance`.
  Scalar complementarity_tolerance = std::pow(std::numeric_limits<Scalar>::epsilon(), Scalar(0.75));
  /// Fraction of the distance to the boundary a step may go (0 < η < 1).
  Scalar boundary_fraction = Scalar(0.995);
};

/// Receding-horizon controller for x_{t+1} = A x_t + B u_t with boxes on u and x and a
/// terminal box, solved by the interior-point method of the file comment. Nx and Nu are fixed;
/// the horizon N is fixed or `Dynamic`. `setup` allocates (once); a step allocates nothing.
/// Takes the `LinearMpcProblem` of `LinearMpc` (polyhedral rows, soft constraints and the
/// terminal equality r_N = 0 are `LinearMpc`'s only). A policy: `u = mpc(t, x)`.
template <typename Scalar, int Nx, int Nu, int N>
class RiccatiMpc {
 public:
  static_assert(Nx >= 1 && Nu >= 1, "the Riccati path needs fixed state and input sizes");
  static_assert(N >= 1 || N == Dynamic, "the horizon is positive or Dynamic");
  /// Data of the problem (Np = 0).
  using Problem = LinearMpcProblem<Scalar, Nx, Nu, N, 0>;
  /// The plan of a step.
  using Plan = MpcPlan<Scalar, Nx, Nu, N>;
  /// A state x.
  using StateVector = Vector<Scalar, Nx>;
  /// An input u.
  using InputVector = Vector<Scalar, Nu>;
  /// State references x_ref,0 … x_ref,N, one per column.
  using StateReference = typename Plan::StateMatrix;
  /// Input references u_ref,0 … u_ref,N−1, one per column.
  using InputReference = typename Plan::InputMatrix;

  /// Checks the problem as `LinearMpc::setup` does and sizes the controller (the only
  /// allocations). The references are kept when the horizon is unchanged, zero otherwise.
  /// `InvalidInput` as there, and also for r_N = 0, polyhedral rows or soft prices that are
  /// not the defaults' (not supported here). `NotConvex`: R not positive definite or Q, Qf not
  /// positive semidefinite (checked by their Cholesky factorizations with a relative floor).
  Outcome setup(const Problem& p) {
    ready_ = false;
    has_plan_ = false;
    if (N != Dynamic && p.horizon != N) return {Status::InvalidInput, "the horizon must be N"};
    const detail::LinearMpcShape shape{Nx, Nu, p.horizon, 0, false};
    const detail::LinearMpcData<Scalar> data = detail::linear_mpc_data(p);
    if (const Outcome valid = detail::check_linear_mpc(shape, data); !valid.ok()) return valid;
    if (!(p.terminal_radius > Scalar(0)))
      return {Status::InvalidInput, "the Riccati path needs a terminal radius r_N > 0"};
    if (!definite(p.R, true)) return {Status::NotConvex, "R is not positive definite"};
    if (!definite(p.Q, false) || !definite(p.Qf, false))
      return {Status::NotConvex, "Q and Qf must be positive semidefinite"};
    problem_ = p;
    const bool same = p.horizon == horizon_;
    horizon_ = p.horizon;
    resize(same);
    ready_ = true;
    return {};
  }

  /// Sets the references of the cost and of the terminal box, as `LinearMpc::set_reference`:
  /// x_ref an Nx-vector or Nx × (N+1), u_ref an Nu-vector or Nu × N. Allocates nothing.
  /// `InvalidInput` when setup has not succeeded, a size is wrong or a value is not finite.
  template <class DX, class DU>
  Outcome set_reference(const Eigen::MatrixBase<DX>& x_ref, const Eigen::MatrixBase<DU>& u_ref) {
    if (!ready_) return {Status::InvalidInput, "setup has not succeeded"};
    if (x_ref.rows() != Nx || (x_ref.cols() != 1 && x_ref.cols() != horizon_ + 1))
      return {Status::InvalidInput, "x_ref must be an Nx-vector or Nx by N + 1"};
    if (u_ref.rows() != Nu || (u_ref.cols() != 1 && u_ref.cols() != horizon_))
      return {Status::InvalidInput, "u_ref must be an Nu-vector or Nu by N"};
    if (!all_finite(x_ref, u_ref)) return {Status::InvalidInput, "a reference is not finite"};
    detail::assign_stages(x_ref_, x_ref);
    detail::assign_stages(u_ref_, u_ref);
    return {};
  }

  /// One MPC step from the measured state x: the interior-point solve from a fresh interior
  /// start (interior points do not warm-start well), then `plan()` (states re-simulated from
  /// x). Statuses: `Ok` (the KKT certificate holds); `MaxIterations`; `NumericalFailure` (the
  /// iterates diverge, which is how infeasible constraints end here: there is no certificate
  /// of infeasibility, for which use `LinearMpc`; or the predicted states or cost overflow);
  /// `InvalidInput` (setup missing, x not finite). On
  /// failure `plan()` is the fall-back of `LinearMpc`: the previous plan shifted, or the
  /// reference inputs clamped to the box.
  template <class DX>
  Outcome solve(const Eigen::MatrixBase<DX>& x) {
    static_assert(DX::SizeAtCompileTime == Dynamic || DX::SizeAtCompileTime == Nx,
                  "x must have Nx entries");
    if (!ready_) return fall_back(false, Status::InvalidInput, "setup has not succeeded", 0);
    if (x.size() != Nx) return fall_back(false, Status::InvalidInput, "x must have Nx entries", 0);
    if (!all_finite(x)) return fall_back(false, Status::InvalidInput, "x is not finite", 0);
    x_.col(0) = x;
    return solve_state();
  }

  /// The policy form u = π(x): `solve(x)`, then u_0 of `plan()`; t is ignored (LTI problem).
  InputVector operator()(Scalar /*t*/, const StateVector& x) {
    solve(x);
    return plan_.u0();
  }

  /// The last plan (`iterations` counts interior-point iterations).
  const Plan& plan() const { return plan_; }
  /// The options (iteration cap, tolerance), writable between steps.
  RiccatiMpcOptions<Scalar>& options() { return options_; }
  /// The options.
  const RiccatiMpcOptions<Scalar>& options() const { return options_; }
  /// The problem given to the last successful `setup`.
  const Problem& problem() const { return problem_; }

 private:
  using Square = SquareMatrix<Scalar, Nx>;
  using Gain = Matrix<Scalar, Nu, Nx>;
  using InputSquare = SquareMatrix<Scalar, Nu>;
  static Scalar inf() { return std::numeric_limits<Scalar>::infinity(); }

  // m ⪰ 0 (strict: m ≻ 0) by the Cholesky factorization of m, or of m plus a floor relative to
  // its scale for the semidefinite test.
  template <class M>
  static bool definite(const M& m, bool strict) {
    M f = m;
    if (!strict)
      f.diagonal().array() += default_check_tolerance<Scalar>() * (m.cwiseAbs().maxCoeff() + 1);
    return cholesky_in_place(f);
  }

  void resize(bool keep_references) {
    const Index n = horizon_;
    x_.resize(Nx, n + 1), dx_.resize(Nx, n + 1), dlxlo_.resize(Nx, n + 1);
    dlxhi_.resize(Nx, n + 1), cxlo_.resize(Nx, n + 1), cxhi_.resize(Nx, n + 1);
    u_.resize(Nu, n), du_.resize(Nu, n), dlulo_.resize(Nu, n), dluhi_.resize(Nu, n);
    culo_.resize(Nu, n), cuhi_.resize(Nu, n);
    xlo_.resize(Nx, n + 1), xhi_.resize(Nx, n + 1), lxlo_.resize(Nx, n + 1);
    lxhi_.resize(Nx, n + 1), gx_.resize(Nx, n + 1), nu_.resize(Nx, n + 1);
    lulo_.resize(Nu, n), luhi_.resize(Nu, n), gu_.resize(Nu, n);
    e_.resize(Nx, n), P_.resize(Nx, Nx * (n + 1)), K_.resize(Nu, Nx * n), kff_.resize(Nu, n);
    L_.resize(Nu, Nu * n), hold_.resize(Nu, n);
    plan_.inputs.setZero(Nu, n), plan_.states.setZero(Nx, n + 1);
    if (!keep_references || x_ref_.cols() != n + 1) x_ref_.setZero(Nx, n + 1);
    if (!keep_references || u_ref_.cols() != n) u_ref_.setZero(Nu, n);
  }

  // The bounds of x_k: the state box for k = 1 … N, intersected at k = N with the terminal box
  // around x_ref,N; none at k = 0 (x_0 is measured).
  void set_state_bounds() {
    xlo_.col(0).setConstant(-inf()), xhi_.col(0).setConstant(inf());
    for (Index k = 1; k <= horizon_; ++k)
      xlo_.col(k) = problem_.x_min, xhi_.col(k) = problem_.x_max;
    const Scalar r = problem_.terminal_radius;
    for (Index i = 0; i < Nx; ++i) {
      xlo_(i, horizon_) = std::max(xlo_(i, horizon_), x_ref_(i, horizon_) - r);
      xhi_(i, horizon_) = std::min(xhi_(i, horizon_), x_ref_(i, horizon_) + r);
    }
  }

  // A point strictly inside [lo, hi] near v (the middle when the box is narrower than 2).
  static Scalar interior(Scalar v, Scalar lo, Scalar hi) {
    const Scalar width = hi - lo;
    const Scalar margin =
        std::isfinite(width) ? std::min(Scalar(1), Scalar(0.25) * width) : Scalar(1);
    if (std::isfinite(lo)) v = std::max(v, lo + margin);
    if (std::isfinite(hi)) v = std::min(v, hi - margin);
    return v;
  }

  // The interior start: the reference inputs pushed inside their box, the states they give
  // pushed inside theirs, multiplier 1 on every finite bound.
  void start() {
    for (Index k = 0; k < horizon_; ++k)
      for (Index i = 0; i < Nu; ++i) {
        u_(i, k) = interior(u_ref_(i, k), problem_.u_min(i), problem_.u_max(i));
        lulo_(i, k) = std::isfinite(problem_.u_min(i)) ? Scalar(1) : Scalar(0);
        luhi_(i, k) = std::isfinite(problem_.u_max(i)) ? Scalar(1) : Scalar(0);
      }
    lxlo_.col(0).setZero(), lxhi_.col(0).setZero();
    for (Index k = 1; k <= horizon_; ++k) {
      x_.col(k).noalias() = problem_.A * x_.col(k - 1);
      x_.col(k).noalias() += problem_.B * u_.col(k - 1);
      for (Index i = 0; i < Nx; ++i) {
        x_(i, k) = interior(x_(i, k), xlo_(i, k), xhi_(i, k));
        lxlo_(i, k) = std::isfinite(xlo_(i, k)) ? Scalar(1) : Scalar(0);
        lxhi_(i, k) = std::isfinite(xhi_(i, k)) ? Scalar(1) : Scalar(0);
      }
    }
  }

  // Visits every finite bound as f(s, ds, λ, Δλ, c): its distance s > 0, the change of s
  // along the current direction (dx_, du_), its multiplier, the multiplier's direction and the
  // second-order term of the predictor.
  template <class F>
  void for_each_bound(F&& f) {
    for (Index k = 0; k < horizon_; ++k)
      for (Index i = 0; i < Nu; ++i) {
        const Scalar v = u_(i, k), dv = du_(i, k);
        if (std::isfinite(problem_.u_min(i)))
          f(v - problem_.u_min(i), dv, lulo_(i, k), dlulo_(i, k), culo_(i, k));
        if (std::isfinite(problem_.u_max(i)))
          f(problem_.u_max(i) - v, -dv, luhi_(i, k), dluhi_(i, k), cuhi_(i, k));
      }
    for (Index k = 1; k <= horizon_; ++k)
      for (Index i = 0; i < Nx; ++i) {
        const Scalar v = x_(i, k), dv = dx_(i, k);
        if (std::isfinite(xlo_(i, k)))
          f(v - xlo_(i, k), dv, lxlo_(i, k), dlxlo_(i, k), cxlo_(i, k));
        if (std::isfinite(xhi_(i, k)))
          f(xhi_(i, k) - v, -dv, lxhi_(i, k), dlxhi_(i, k), cxhi_(i, k));
      }
  }

  // Δλ of every bound for the current direction: the linearization of sλ = τ, with τ = 0 for
  // the predictor and σμ − Δs_aff·Δλ_aff for the corrector; after the predictor, also stores
  // Δs_aff·Δλ_aff.
  void multiplier_directions() {
    for_each_bound([&](Scalar s, Scalar ds, Scalar& lambda, Scalar& dl, Scalar& cross) {
      const Scalar tau = corrector_ ? sigma_mu_ - cross : Scalar(0);
      dl = (tau - s * lambda - lambda * ds) / s;
      if (!corrector_) cross = ds * dl;
    });
  }

  // The dynamics residuals e_k = A x_k + B u_k − x_{k+1}.
  void dynamics_residuals() {
    for (Index k = 0; k < horizon_; ++k) {
      e_.col(k).noalias() = problem_.A * x_.col(k);
      e_.col(k).noalias() += problem_.B * u_.col(k);
      e_.col(k) -= x_.col(k + 1);
    }
  }

  // Mean s·λ over the finite bounds (0 when there is none), and the largest λ.
  Scalar mean_complementarity(Scalar& largest_multiplier) {
    Scalar sum = Scalar(0);
    Index count = 0;
    largest_multiplier = Scalar(0);
    for_each_bound([&](Scalar s, Scalar, Scalar& lambda, Scalar&, Scalar&) {
      sum += s * lambda, ++count;
      largest_multiplier = std::max(largest_multiplier, lambda);
    });
    return count > 0 ? sum / Scalar(count) : Scalar(0);
  }

  // The KKT certificate of the stage-wise problem at the iterate: with the costates ν_N =
  // Qf δx_N − λ_lo + λ_hi, ν_k = Q δx_k − λ_lo + λ_hi + Aᵀν_{k+1} (stationarity in x by
  // construction), stationarity in u, R δu_k − λ_lo + λ_hi + Bᵀν_{k+1} = 0, the dynamics and
  // every s·λ within the tolerances of the data's scale.
  bool certified() {
    const Scalar tol = options_.tolerance, tol_c = options_.complementarity_tolerance;
    Scalar scale = Scalar(1), worst_u = Scalar(0), worst_e = Scalar(0), worst_c = Scalar(0);
    for (Index k = horizon_; k >= 1; --k) {
      nu_.col(k).noalias() =
          (k < horizon_ ? problem_.Q : problem_.Qf) * (x_.col(k) - x_ref_.col(k));
      scale = std::max(scale, nu_.col(k).cwiseAbs().maxCoeff());
      nu_.col(k) += lxhi_.col(k) - lxlo_.col(k);
      if (k < horizon_) nu_.col(k).noalias() += problem_.A.transpose() * nu_.col(k + 1);
    }
    for (Index k = 0; k < horizon_; ++k) {
      const InputVector ru = problem_.R * (u_.col(k) - u_ref_.col(k));
      const InputVector btn = problem_.B.transpose() * nu_.col(k + 1);
      scale = std::max({scale, ru.cwiseAbs().maxCoeff(), btn.cwiseAbs().maxCoeff()});
      worst_u = std::max(worst_u, (ru + btn + luhi_.col(k) - lulo_.col(k)).cwiseAbs().maxCoeff());
      worst_e = std::max(worst_e, e_.col(k).cwiseAbs().maxCoeff());
    }
    Scalar size = Scalar(1) + x_.cwiseAbs().maxCoeff();
    for_each_bound([&](Scalar s, Scalar, Scalar& lambda, Scalar&, Scalar&) {
      worst_c = std::max(worst_c, s * lambda);
      scale = std::max(scale, lambda);
    });
    return worst_u <= tol * scale && worst_e <= tol * size && worst_c <= tol_c * scale * size;
  }

  // Barrier curvature λ_lo/s_lo + λ_hi/s_hi of one variable (0 for infinite bounds).
  static Scalar curvature(Scalar v, Scalar lo, Scalar hi, Scalar llo, Scalar lhi) {
    Scalar c = Scalar(0);
    if (std::isfinite(lo)) c += llo / (v - lo);
    if (std::isfinite(hi)) c += lhi / (hi - v);
    return c;
  }

  // The backward Riccati factorization of the Newton system at the iterate (eqs. 3.19–3.20
  // with Q + Σ_x and R + Σ_u): P_k, the gains K_k = −(R + Σ + BᵀPB)⁻¹BᵀPA and the Cholesky
  // factors of R + Σ + BᵀP_{k+1}B. False when a factor is not positive definite.
  bool factor() {
    const auto& A = problem_.A;
    const auto& B = problem_.B;
    Square P = problem_.Qf;
    for (Index i = 0; i < Nx; ++i)
      P(i, i) += curvature(x_(i, horizon_), xlo_(i, horizon_), xhi_(i, horizon_),
                           lxlo_(i, horizon_), lxhi_(i, horizon_));
    P_.template middleCols<Nx>(horizon_ * Nx) = P;
    for (Index k = horizon_ - 1; k >= 0; --k) {
      const Matrix<Scalar, Nu, Nx> BtP = B.transpose() * P;
      InputSquare Rs = problem_.R;  // R + Σ_u
      for (Index i = 0; i < Nu; ++i)
        Rs(i, i) +=
            curvature(u_(i, k), problem_.u_min(i), problem_.u_max(i), lulo_(i, k), luhi_(i, k));
      InputSquare Quu = Rs + BtP * B;
      if (!cholesky_in_place(Quu, PivotFloor::Diagonal)) return false;
      Gain K = -(BtP * A);
      cholesky_solve_in_place(Quu, K);
      L_.template middleCols<Nu>(k * Nu) = Quu;
      K_.template middleCols<Nx>(k * Nx) = K;
      if (k == 0) break;
      // P_k = Q + Σ_x + (A + BK)ᵀP_{k+1}(A + BK) + Kᵀ(R + Σ_u)K: the same matrix as
      // Qxx − QuxᵀQuu⁻¹Qux for the optimal K, as a sum of semidefinite terms, so that the large
      // curvatures of nearly active bounds cannot cancel it into an indefinite one.
      const Square closed = A + B * K;
      Square next = problem_.Q + closed.transpose() * P * closed;
      next.noalias() += K.transpose() * Rs * K;
      for (Index i = 0; i < Nx; ++i)
        next(i, i) += curvature(x_(i, k), xlo_(i, k), xhi_(i, k), lxlo_(i, k), lxhi_(i, k));
      P = Scalar(0.5) * (next + next.transpose());
      P_.template middleCols<Nx>(k * Nx) = P;
    }
    return true;
  }

  // One gradient entry's barrier terms −τ_lo/s_lo + τ_hi/s_hi, with τ = 0 for the predictor
  // and σμ − c (c the bound's Δs_aff·Δλ_aff) for the corrector.
  Scalar barrier_gradient(Scalar v, Scalar lo, Scalar hi, Scalar c_lo, Scalar c_hi) const {
    if (!corrector_) return Scalar(0);
    Scalar g = Scalar(0);
    if (std::isfinite(lo)) g -= (sigma_mu_ - c_lo) / (v - lo);
    if (std::isfinite(hi)) g += (sigma_mu_ - c_hi) / (hi - v);
    return g;
  }

  // The Newton direction (dx_, du_) of the LQ problem with the factored weights, the gradient
  // of the barrier problem for the targets of `target`, and the dynamics residuals e_k:
  // backward p_N = g_N, w = P_{k+1}e_k + p_{k+1}, q = g_u + Bᵀw, k_k = −(Quu)⁻¹q,
  // p_k = g_x + Aᵀw + K_kᵀq; forward Δx_0 = 0, Δu_k = K_kΔx_k + k_k,
  // Δx_{k+1} = AΔx_k + BΔu_k + e_k.
  void direction() {
    for (Index k = 0; k < horizon_; ++k) {
      gu_.col(k).noalias() = problem_.R * (u_.col(k) - u_ref_.col(k));
      for (Index i = 0; i < Nu; ++i)
        gu_(i, k) += barrier_gradient(u_(i, k), problem_.u_min(i), problem_.u_max(i), culo_(i, k),
                                      cuhi_(i, k));
    }
    for (Index k = 1; k <= horizon_; ++k) {
      gx_.col(k).noalias() =
          (k < horizon_ ? problem_.Q : problem_.Qf) * (x_.col(k) - x_ref_.col(k));
      for (Index i = 0; i < Nx; ++i)
        gx_(i, k) += barrier_gradient(x_(i, k), xlo_(i, k), xhi_(i, k), cxlo_(i, k), cxhi_(i, k));
    }
    StateVector p = gx_.col(horizon_);
    for (Index k = horizon_ - 1; k >= 0; --k) {
      const StateVector w = P_.template middleCols<Nx>((k + 1) * Nx) * e_.col(k) + p;
      const InputVector q = gu_.col(k) + problem_.B.transpose() * w;
      InputVector kff = -q;
      cholesky_solve_in_place(L_.template middleCols<Nu>(k * Nu), kff);
      kff_.col(k) = kff;
      if (k == 0) break;
      p = gx_.col(k) + problem_.A.transpose() * w +
          K_.template middleCols<Nx>(k * Nx).transpose() * q;
    }
    dx_.col(0).setZero();
    for (Index k = 0; k < horizon_; ++k) {
      du_.col(k) = K_.template middleCols<Nx>(k * Nx) * dx_.col(k) + kff_.col(k);
      dx_.col(k + 1) = problem_.A * dx_.col(k) + problem_.B * du_.col(k) + e_.col(k);
    }
  }

  // The largest α ≤ 1 that keeps every s + α ds and λ + α Δλ at least (1 − η) of its value.
  Scalar step_length(Scalar eta) {
    Scalar alpha = Scalar(1);
    for_each_bound([&](Scalar s, Scalar ds, Scalar& lambda, Scalar& dl, Scalar&) {
      if (ds < Scalar(0) && eta * s < -alpha * ds) alpha = -eta * s / ds;
      if (dl < Scalar(0) && eta * lambda < -alpha * dl) alpha = -eta * lambda / dl;
    });
    return alpha;
  }

  Outcome solve_state() {
    set_state_bounds();
    start();
    Index it = 0;
    for (;; ++it) {
      dynamics_residuals();
      Scalar largest = Scalar(0);
      const Scalar mu = mean_complementarity(largest);
      if (!std::isfinite(mu) || !all_finite(x_, u_, e_))
        return fall_back(true, Status::NumericalFailure,
                         "the interior-point iterates diverge (as infeasible constraints make "
                         "them)",
                         it);
      // The certificate needs max sλ ≤ tol·scale·size with scale ≥ max(1, λ): a mean above
      // tol·max(1, λ)·(1 + |x|) cannot pass it, and skips its costate pass.
      const Scalar size = Scalar(1) + x_.cwiseAbs().maxCoeff();
      if (mu <= options_.complementarity_tolerance * std::max(Scalar(1), largest) * size &&
          certified())
        break;
      if (it >= options_.max_iterations)
        return fall_back(true, Status::MaxIterations, "interior-point iteration cap reached", it);
      if (!factor())
        return fall_back(true, Status::NumericalFailure,
                         "a Riccati factor is not positive definite (the iterates diverge, as "
                         "infeasible constraints make them)",
                         it);
      // Predictor: the direction towards s·λ = 0, and how far it could go.
      corrector_ = false;
      direction();
      multiplier_directions();
      const Scalar alpha_aff = step_length(Scalar(1));
      Scalar mu_aff = Scalar(0);
      Index count = 0;
      for_each_bound([&](Scalar s, Scalar ds, Scalar& lambda, Scalar& dl, Scalar&) {
        mu_aff += (s + alpha_aff * ds) * (lambda + alpha_aff * dl);
        ++count;
      });
      mu_aff = count > 0 ? mu_aff / Scalar(count) : Scalar(0);
      const Scalar ratio = mu > Scalar(0) ? mu_aff / mu : Scalar(0);
      // Corrector: centring σμ with σ = (μ_aff/μ)³ and the second-order term, same factors.
      sigma_mu_ = ratio * ratio * ratio * mu;
      corrector_ = true;
      direction();
      multiplier_directions();
      const Scalar alpha = step_length(options_.boundary_fraction);
      for_each_bound(
          [&](Scalar, Scalar, Scalar& lambda, Scalar& dl, Scalar&) { lambda += alpha * dl; });
      x_.rightCols(horizon_) += alpha * dx_.rightCols(horizon_);
      u_ += alpha * du_;
    }
    for (Index k = 0; k < horizon_; ++k)
      plan_.inputs.col(k) = u_.col(k);
    predict();
    if (!all_finite(plan_.states, plan_.cost)) {
      has_plan_ = false;
      return fall_back(false, Status::NumericalFailure, "the predicted states or the cost overflow",
                       it);
    }
    plan_.iterations = it;
    plan_.fallback = false;
    has_plan_ = true;
    return {};
  }

  // x_{k+1} = A x_k + B u_k from the measured x_0 under the plan's inputs, and the ½-weighted
  // cost of the file comment.
  void predict() {
    plan_.states.col(0) = x_.col(0);
    Scalar cost = Scalar(0);
    for (Index k = 0; k < horizon_; ++k) {
      const StateVector dx = plan_.states.col(k) - x_ref_.col(k);
      const InputVector du = plan_.inputs.col(k) - u_ref_.col(k);
      cost += dx.dot(problem_.Q * dx) + du.dot(problem_.R * du);
      plan_.states.col(k + 1).noalias() = problem_.A * plan_.states.col(k);
      plan_.states.col(k + 1).noalias() += problem_.B * plan_.inputs.col(k);
    }
    const StateVector dx = plan_.states.col(horizon_) - x_ref_.col(horizon_);
    plan_.cost = Scalar(0.5) * (cost + dx.dot(problem_.Qf * dx));
  }

  // The fall-back plan after a failed step: the previous plan shifted, or the reference inputs
  // clamped to the box, re-predicted from the measured state when `predictable`.
  Outcome fall_back(bool predictable, Status status, const char* message, Index iterations) {
    if (ready_) {
      detail::clamp_stages(hold_, u_ref_, problem_.u_min, problem_.u_max);
      detail::fall_back_inputs(plan_, has_plan_, hold_, iterations);
      if (predictable) predict();
    } else {
      plan_.iterations = iterations;
      plan_.fallback = true;
    }
    return {status, message};
  }

  Problem problem_{};
  RiccatiMpcOptions<Scalar> options_{};
  Index horizon_ = N == Dynamic ? 0 : N;
  // Iterate, directions, bounds, multipliers, gradients and costates, one column per stage.
  typename Plan::StateMatrix x_, dx_, xlo_, xhi_, lxlo_, lxhi_, gx_, nu_;
  typename Plan::InputMatrix u_, du_, lulo_, luhi_, gu_, kff_, hold_;
  // Per bound (lower and upper, of x and of u): the multiplier's direction Δλ and Mehrotra's
  // second-order term Δs_aff·Δλ_aff of the predictor.
  typename Plan::StateMatrix dlxlo_, dlxhi_, cxlo_, cxhi_;
  typename Plan::InputMatrix dlulo_, dluhi_, culo_, cuhi_;
  StorageMatrix<Scalar, Nx, N> e_;
  // The Riccati factors: P_k (Nx × Nx), K_k (Nu × Nx), the Cholesky factor of each Quu.
  StorageMatrix<Scalar, Nx, size_product(Nx, size_sum(N, 1))> P_;
  StorageMatrix<Scalar, Nu, size_product(Nx, N)> K_;
  StorageMatrix<Scalar, Nu, size_product(Nu, N)> L_;
  typename Plan::StateMatrix x_ref_ = Plan::StateMatrix::Zero(Nx, N == Dynamic ? 1 : N + 1);
  typename Plan::InputMatrix u_ref_ = Plan::InputMatrix::Zero(Nu, N == Dynamic ? 0 : N);
  Plan plan_{};
  Scalar sigma_mu_ = Scalar(0);
  bool corrector_ = false;
  bool ready_ = false;
  bool has_plan_ = false;
};

}  // namespace ctrl
