#pragma once
/// \file
/// Costs of the nonlinear optimal control problem J = h(x_N) + Σ_{t<N} g_t(x_t, u_t) of
/// eq. 3.45, together with their second-order expansions about a nominal point (the quadratic
/// model of eq. 3.46 that iLQR hands to the Riccati recursion).
///
/// A cost type used by `Ilqr` provides
///
///     Scalar stage(Index t, const X& x, const U& u) const;           // g_t(x, u)
///     Scalar terminal(const X& x) const;                              // h(x)
///     void stage_expansion(Index t, const X& x, const U& u, StageCostExpansion& e) const;
///     void terminal_expansion(const X& x, TerminalCostExpansion& e) const;
///
/// Two are given here: `QuadraticCost` (toward a goal or along a reference, exact derivatives)
/// and `AutoDiffCost` (any cost functor templated on the scalar, differentiated by AutoDiff).

#include <Eigen/StdVector>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/model/linearize.hpp"

namespace ctrl {

/// Second-order expansion of a stage cost about (x̄, ū) (eq. 3.46):
/// g(x̄+δx, ū+δu) ≈ value + qᵀδx + rᵀδu + ½δxᵀQδx + ½δuᵀRδu + δxᵀSδu.
template <typename Scalar, int Nx, int Nu>
struct StageCostExpansion {
  Scalar value = 0;          ///< g(x̄, ū), the α_t of eq. 3.46
  Vector<Scalar, Nx> q;      ///< ∇ₓg
  Vector<Scalar, Nu> r;      ///< ∇ᵤg
  Matrix<Scalar, Nx, Nx> Q;  ///< ∇²ₓₓg
  Matrix<Scalar, Nu, Nu> R;  ///< ∇²ᵤᵤg
  Matrix<Scalar, Nx, Nu> S;  ///< ∇²ₓᵤg
};

/// Second-order expansion of the terminal cost about x̄_N (eq. 3.46):
/// h(x̄+δx) ≈ value + qᵀδx + ½δxᵀQδx.
template <typename Scalar, int Nx>
struct TerminalCostExpansion {
  Scalar value = 0;          ///< h(x̄_N), the α_f of eq. 3.46
  Vector<Scalar, Nx> q;      ///< ∇h, the q_f of eq. 3.46
  Matrix<Scalar, Nx, Nx> Q;  ///< ∇²h, the Q_f of eq. 3.46
};

/// Quadratic cost toward a goal or along a reference trajectory (eq. 3.64 of exercise 3 when
/// the reference is constant):
///
///     g_t(x, u) = ½ (x − x_ref,t)ᵀ Q (x − x_ref,t) + ½ (u − u_ref,t)ᵀ R (u − u_ref,t),
///     h(x)      = ½ (x − x_ref,N)ᵀ Qf (x − x_ref,N).
///
/// Its expansions are exact. Preconditions (checked by `validate`): Q, R, Qf finite and
/// symmetric, references finite and, for a reference trajectory, N+1 states and N inputs.
template <typename Scalar, int Nx, int Nu>
class QuadraticCost {
 public:
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;
  using States = std::vector<StateVector, Eigen::aligned_allocator<StateVector>>;
  using Inputs = std::vector<InputVector, Eigen::aligned_allocator<InputVector>>;

  /// Regulation to a fixed goal state with zero reference input.
  QuadraticCost(const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
                const Matrix<Scalar, Nx, Nx>& Qf, const StateVector& goal)
      : Q_(Q), R_(R), Qf_(Qf), goal_(goal), u_goal_(InputVector::Zero(R.rows())) {}

  /// Tracking of a reference: x_ref has N+1 states, u_ref has N inputs.
  QuadraticCost(const Matrix<Scalar, Nx, Nx>& Q, const Matrix<Scalar, Nu, Nu>& R,
                const Matrix<Scalar, Nx, Nx>& Qf, States x_ref, Inputs u_ref)
      : Q_(Q), R_(R), Qf_(Qf), x_ref_(std::move(x_ref)), u_ref_(std::move(u_ref)) {}

  /// Checks the preconditions for a horizon of N stages: `InvalidInput` with a message when a
  /// weight is not finite or not symmetric, a size is wrong, or a reference is not finite.
  Outcome validate(Index horizon) const {
    if (Q_.rows() != Q_.cols() || Qf_.rows() != Q_.rows() || Qf_.cols() != Q_.rows() ||
        R_.rows() != R_.cols())
      return {Status::InvalidInput, "Q and Qf must be nx-square and R nu-square"};
    if (!is_symmetric(Q_) || !is_symmetric(R_) || !is_symmetric(Qf_))
      return {Status::InvalidInput, "Q, R and Qf must be finite and symmetric"};
    if (tracks_reference()) {
      if (static_cast<Index>(x_ref_.size()) != horizon + 1 ||
          static_cast<Index>(u_ref_.size()) != horizon)
        return {Status::InvalidInput, "the reference needs N+1 states and N inputs"};
      for (const auto& x : x_ref_)
        if (x.size() != Q_.rows() || !x.allFinite())
          return {Status::InvalidInput, "the state reference is not finite or has a wrong size"};
      for (const auto& u : u_ref_)
        if (u.size() != R_.rows() || !u.allFinite())
          return {Status::InvalidInput, "the input reference is not finite or has a wrong size"};
    } else if (goal_.size() != Q_.rows() || !goal_.allFinite()) {
      return {Status::InvalidInput, "the goal is not finite or has a wrong size"};
    }
    return {};
  }

  /// g_t(x, u).
  Scalar stage(Index t, const StateVector& x, const InputVector& u) const {
    const StateVector dx = x - x_reference(t);
    const InputVector du = u - u_reference(t);
    return Scalar(0.5) * (dx.dot(Q_ * dx) + du.dot(R_ * du));
  }

  /// h(x) = ½ (x − x_ref,N)ᵀ Qf (x − x_ref,N); the goal when there is no reference.
  Scalar terminal(const StateVector& x) const {
    const StateVector dx = x - x_reference(static_cast<Index>(x_ref_.size()) - 1);
    return Scalar(0.5) * dx.dot(Qf_ * dx);
  }

  /// Exact expansion of g_t about (x, u): q = Q(x − x_ref), r = R(u − u_ref), S = 0.
  void stage_expansion(Index t, const StateVector& x, const InputVector& u,
                       StageCostExpansion<Scalar, Nx, Nu>& e) const {
    const StateVector dx = x - x_reference(t);
    const InputVector du = u - u_reference(t);
    e.q.noalias() = Q_ * dx;
    e.r.noalias() = R_ * du;
    e.value = Scalar(0.5) * (dx.dot(e.q) + du.dot(e.r));
    e.Q = Q_;
    e.R = R_;
    e.S.setZero(Q_.rows(), R_.rows());
  }

  /// Exact expansion of h about x: q = Qf(x − x_ref,N), Q = Qf.
  void terminal_expansion(const StateVector& x, TerminalCostExpansion<Scalar, Nx>& e) const {
    const StateVector dx = x - x_reference(static_cast<Index>(x_ref_.size()) - 1);
    e.q.noalias() = Qf_ * dx;
    e.value = Scalar(0.5) * dx.dot(e.q);
    e.Q = Qf_;
  }

  /// True when the cost follows a reference trajectory rather than a fixed goal.
  bool tracks_reference() const { return !x_ref_.empty(); }

 private:
  const StateVector& x_reference(Index t) const {
    return tracks_reference() ? x_ref_[static_cast<std::size_t>(t)] : goal_;
  }
  const InputVector& u_reference(Index t) const {
    return tracks_reference() ? u_ref_[static_cast<std::size_t>(t)] : u_goal_;
  }

  Matrix<Scalar, Nx, Nx> Q_;
  Matrix<Scalar, Nu, Nu> R_;
  Matrix<Scalar, Nx, Nx> Qf_;
  StateVector goal_;
  InputVector u_goal_;
  States x_ref_;
  Inputs u_ref_;
};

/// A cost given by two functors templated on the scalar, differentiated automatically:
///
///     template <class T> T stage(Index t, const Vector<T, Nx>& x, const Vector<T, Nu>& u) const;
///     template <class T> T terminal(const Vector<T, Nx>& x) const;
///
/// (generic lambdas `[](Index t, const auto& x, const auto& u) { ... }` qualify; such a lambda
/// must return a T, not an Eigen expression: store the result in a T first, since with AutoDiff
/// scalars an expression refers to temporaries that die when the lambda returns). Gradients and
/// Hessians come from `ctrl::gradient` and `ctrl::hessian` (nested forward-mode AutoDiff by
/// default, central differences when `method` says so); with fixed sizes and AutoDiff no
/// expansion allocates. A non-finite cost value gives non-finite derivatives, which the
/// solver rejects.
template <typename Scalar, int Nx, int Nu, class StageFn, class TerminalFn>
class AutoDiffCost {
 public:
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;
  static constexpr int Nz = detail::stacked_size(Nx, Nu);

  AutoDiffCost(StageFn stage_fn, TerminalFn terminal_fn,
               Differentiation method = Differentiation::AutoDiff)
      : stage_fn_(std::move(stage_fn)), terminal_fn_(std::move(terminal_fn)), method_(method) {}

  /// Always valid: the functors carry their own data.
  Outcome validate(Index) const { return {}; }

  /// g_t(x, u).
  Scalar stage(Index t, const StateVector& x, const InputVector& u) const {
    return stage_fn_(t, x, u);
  }

  /// h(x).
  Scalar terminal(const StateVector& x) const { return terminal_fn_(x); }

  /// Gradient and Hessian of g_t over the stacked z = (x, u), split into q, r, Q, R, S.
  void stage_expansion(Index t, const StateVector& x, const InputVector& u,
                       StageCostExpansion<Scalar, Nx, Nu>& e) const {
    const Index n = x.size();
    const Index m = u.size();
    Vector<Scalar, Nz> z(n + m);
    z << x, u;
    const auto g = [&](const auto& zs) {
      using T = typename std::decay_t<decltype(zs)>::Scalar;
      const Vector<T, Nx> xs = zs.head(n);
      const Vector<T, Nu> us = zs.tail(m);
      return stage_fn_(t, xs, us);
    };
    const Vector<Scalar, Nz> grad = gradient(g, z, method_);
    const Matrix<Scalar, Nz, Nz> H = hessian(g, z, method_);
    e.value = stage_fn_(t, x, u);
    e.q = grad.head(n);
    e.r = grad.tail(m);
    e.Q = H.topLeftCorner(n, n);
    e.R = H.bottomRightCorner(m, m);
    e.S = H.topRightCorner(n, m);
  }

  /// Gradient and Hessian of h.
  void terminal_expansion(const StateVector& x, TerminalCostExpansion<Scalar, Nx>& e) const {
    const auto h = [&](const auto& xs) { return terminal_fn_(xs); };
    e.value = terminal_fn_(x);
    e.q = gradient(h, x, method_);
    e.Q = hessian(h, x, method_);
  }

 private:
  StageFn stage_fn_;
  TerminalFn terminal_fn_;
  Differentiation method_;
};

/// Builds an `AutoDiffCost` for state size Nx and input size Nu from two functors.
template <typename Scalar, int Nx, int Nu, class StageFn, class TerminalFn>
AutoDiffCost<Scalar, Nx, Nu, StageFn, TerminalFn> make_autodiff_cost(
    StageFn stage_fn, TerminalFn terminal_fn, Differentiation method = Differentiation::AutoDiff) {
  return AutoDiffCost<Scalar, Nx, Nu, StageFn, TerminalFn>(std::move(stage_fn),
                                                           std::move(terminal_fn), method);
}

}  // namespace ctrl
