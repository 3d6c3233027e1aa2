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
/// The goal constructors hold x_ref,t = x_goal and u_ref,t = u_ref at every stage. u_ref is the
/// input that holds the goal, f(x_goal, u_ref) = x_goal: zero for a goal that needs no effort (a
/// hanging pendulum, a resting cart), the hover thrust or the holding torque for a
/// gravity-loaded goal. With the wrong u_ref the weight R pulls the optimum away from the goal.
///
/// Its expansions are exact; the cross weight S is zero. Sizes may be fixed or `Dynamic`.
/// Preconditions (checked by `validate`, which `Ilqr::solve` calls): Q, R, Qf finite and
/// symmetric of matching sizes, references finite of those sizes and, for a reference
/// trajectory, N+1 states and N inputs.
template <typename Scalar, int Nx, int Nu>
class QuadraticCost {
 public:
  using StateVector = Vector<Scalar, Nx>;      ///< a state x
  using InputVector = Vector<Scalar, Nu>;      ///< an input u
  using StateMatrix = Matrix<Scalar, Nx, Nx>;  ///< Q, Qf
  using InputMatrix = Matrix<Scalar, Nu, Nu>;  ///< R
  /// A state reference x_ref,0..x_ref,N.
  using States = std::vector<StateVector, Eigen::aligned_allocator<StateVector>>;
  /// An input reference u_ref,0..u_ref,N−1.
  using Inputs = std::vector<InputVector, Eigen::aligned_allocator<InputVector>>;

  /// Regulation to the goal state x_goal with reference input u_ref, the input that holds
  /// x_goal (see the class comment).
  QuadraticCost(const StateMatrix& Q, const InputMatrix& R, const StateMatrix& Qf,
                const StateVector& x_goal, const InputVector& u_ref)
      : Q_(Q), R_(R), Qf_(Qf), goal_(x_goal), u_goal_(u_ref) {}

  /// Regulation to the goal state x_goal with reference input u_ref = 0: right when zero input
  /// holds x_goal; for a gravity-loaded goal use the constructor with u_ref.
  QuadraticCost(const StateMatrix& Q, const InputMatrix& R, const StateMatrix& Qf,
                const StateVector& x_goal)
      : QuadraticCost(Q, R, Qf, x_goal, InputVector::Zero(R.rows())) {}

  /// Tracking of a reference: x_ref has N+1 states, u_ref has N inputs.
  QuadraticCost(const StateMatrix& Q, const InputMatrix& R, const StateMatrix& Qf, States x_ref,
                Inputs u_ref)
      : Q_(Q), R_(R), Qf_(Qf), x_ref_(std::move(x_ref)), u_ref_(std::move(u_ref)) {}

  /// Checks the preconditions for a horizon of N stages. `InvalidInput`, with a message that
  /// names the argument, when a weight is not square, not finite or not symmetric, Qf or a
  /// reference does not match the size of Q or R, a reference is not finite, or a reference
  /// trajectory does not hold N+1 states and N inputs.
  Outcome validate(Index horizon) const {
    const Index nx = Q_.rows(), nu = R_.rows();
    if (Q_.cols() != nx) return {Status::InvalidInput, "Q must be square"};
    if (R_.cols() != nu) return {Status::InvalidInput, "R must be square"};
    if (Qf_.rows() != nx || Qf_.cols() != nx)
      return {Status::InvalidInput, "Qf must have the size of Q"};
    if (!is_symmetric(Q_)) return {Status::InvalidInput, "Q must be finite and symmetric"};
    if (!is_symmetric(R_)) return {Status::InvalidInput, "R must be finite and symmetric"};
    if (!is_symmetric(Qf_)) return {Status::InvalidInput, "Qf must be finite and symmetric"};
    if (!tracks_reference()) {
      if (goal_.size() != nx) return {Status::InvalidInput, "x_goal must have one entry per state"};
      if (!goal_.allFinite()) return {Status::InvalidInput, "x_goal is not finite"};
      if (u_goal_.size() != nu)
        return {Status::InvalidInput, "u_ref must have one entry per input"};
      if (!u_goal_.allFinite()) return {Status::InvalidInput, "u_ref is not finite"};
      return {};
    }
    if (static_cast<Index>(x_ref_.size()) != horizon + 1)
      return {Status::InvalidInput, "x_ref must hold N+1 states"};
    if (static_cast<Index>(u_ref_.size()) != horizon)
      return {Status::InvalidInput, "u_ref must hold N inputs"};
    for (const auto& x : x_ref_) {
      if (x.size() != nx) return {Status::InvalidInput, "an x_ref state has the wrong size"};
      if (!x.allFinite()) return {Status::InvalidInput, "an x_ref state is not finite"};
    }
    for (const auto& u : u_ref_) {
      if (u.size() != nu) return {Status::InvalidInput, "a u_ref input has the wrong size"};
      if (!u.allFinite()) return {Status::InvalidInput, "a u_ref input is not finite"};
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

  StateMatrix Q_;
  InputMatrix R_;
  StateMatrix Qf_;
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
  using StateVector = Vector<Scalar, Nx>;      ///< a state x
  using InputVector = Vector<Scalar, Nu>;      ///< an input u
  static constexpr int Nz = size_sum(Nx, Nu);  ///< size of the stacked z = (x, u)

  /// The cost with stage functor `stage_fn` and terminal functor `terminal_fn`, differentiated
  /// by `method`.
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
