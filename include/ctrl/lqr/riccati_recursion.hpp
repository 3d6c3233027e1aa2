#pragma once
/// \file
/// The one affine-quadratic backward Riccati recursion of ctrl (eqs. 3.27–3.31). Finite-horizon
/// LQR (3.19–3.20), time-varying LQR with cross terms (3.24–3.26), LQR tracking and the iLQR and
/// DDP backward passes (3.49) all run it; they differ only in the stage data they hand in, in a
/// hook that may add terms to the local quadratic model, and in the gain step.

#include <Eigen/StdVector>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/affine_policy.hpp"

namespace ctrl {

/// Stage data of eqs. 3.27–3.28 at stage t: dynamics x_{t+1} = A x + B u + c and stage cost
/// g(x, u) = ½xᵀQx + ½uᵀRu + xᵀSu + qᵀx + rᵀu + alpha. Only the symmetric parts of Q and R
/// enter the recursion.
template <typename Scalar, int Nx, int Nu>
struct AffineQuadraticStage {
  Matrix<Scalar, Nx, Nx> A;  ///< state matrix
  Matrix<Scalar, Nx, Nu> B;  ///< input matrix
  Vector<Scalar, Nx> c;      ///< affine term of the dynamics
  Matrix<Scalar, Nx, Nx> Q;  ///< state weight
  Matrix<Scalar, Nu, Nu> R;  ///< input weight
  Matrix<Scalar, Nx, Nu> S;  ///< cross weight
  Vector<Scalar, Nx> q;      ///< linear state cost
  Vector<Scalar, Nu> r;      ///< linear input cost
  Scalar alpha = 0;          ///< constant cost

  /// A stage with every entry zero (sized nx, nu when the sizes are dynamic).
  static AffineQuadraticStage zero(Index nx = Nx, Index nu = Nu) {
    AffineQuadraticStage s;
    s.A.setZero(nx, nx);
    s.B.setZero(nx, nu);
    s.c.setZero(nx);
    s.Q.setZero(nx, nx);
    s.R.setZero(nu, nu);
    s.S.setZero(nx, nu);
    s.q.setZero(nx);
    s.r.setZero(nu);
    s.alpha = Scalar(0);
    return s;
  }
};

/// The local quadratic model of eq. 3.29 at stage t, the stage cost plus the cost-to-go at the
/// next state as a function of (x, u):
/// ½xᵀHxx x + ½uᵀHuu u + xᵀHxu u + hxᵀx + huᵀu + eta, with
/// Hxx = Q + AᵀP A, Hxu = S + AᵀP B, Huu = R + BᵀP B, hx = q + Aᵀ(p + P c),
/// hu = r + Bᵀ(p + P c), eta = alpha + beta + pᵀc + ½cᵀP c (P, p, beta those of stage t+1).
template <typename Scalar, int Nx, int Nu>
struct StageHamiltonian {
  Matrix<Scalar, Nx, Nx> Hxx;  ///< Q + AᵀP A
  Matrix<Scalar, Nx, Nu> Hxu;  ///< S + AᵀP B
  Matrix<Scalar, Nu, Nu> Huu;  ///< R + BᵀP B
  Vector<Scalar, Nx> hx;       ///< q + Aᵀ(p + P c)
  Vector<Scalar, Nu> hu;       ///< r + Bᵀ(p + P c)
  Scalar eta = 0;              ///< alpha + beta + pᵀc + ½cᵀP c
};

/// The modification hook that changes nothing (plain LQR and iLQR).
struct NoModification {
  /// Leaves H as it is.
  template <class H, class P, class V>
  void operator()(Index, H&, const P&, const V&) const {}
};

/// The default gain step of eq. 3.31: K = Huu⁻¹ Hxuᵀ and k = Huu⁻¹ hu by a Cholesky
/// factorization of Huu. Fails with `NotConvex` when Huu is not numerically positive definite
/// (the policy of `cholesky_in_place`: a squared pivot at most n·ε·max|Huu| counts as zero, so
/// that a numerically singular Huu is not taken for a definite one).
struct CholeskyGainStep {
  /// K = Huu⁻¹ Hxuᵀ and k = Huu⁻¹ hu at stage t; `NotConvex` when Huu is not positive definite.
  template <typename Scalar, int Nx, int Nu>
  Outcome operator()(Index, const StageHamiltonian<Scalar, Nx, Nu>& H, Matrix<Scalar, Nu, Nx>& K,
                     Vector<Scalar, Nu>& k) const {
    Matrix<Scalar, Nu, Nu> factor = H.Huu;
    if (!cholesky_in_place(factor)) return {Status::NotConvex, "Huu is not positive definite"};
    K = H.Hxu.transpose();
    cholesky_solve_in_place(factor, K);
    k = H.hu;
    cholesky_solve_in_place(factor, k);
    return {};
  }
};

/// Storage and the backward pass of the affine-quadratic recursion of eqs. 3.29–3.31 over a
/// horizon of N stages. All storage (gains, cost-to-go and a workspace) is allocated at
/// construction, so with fixed sizes `solve` allocates nothing and the object can be reused for
/// any number of solves.
///
/// After a successful solve the optimal policy is u_t = −K_t x_t − k_t (eq. 3.30; `policy(dt)`
/// returns it as an `AffinePolicy`) and the optimal cost-to-go from state x at stage t is
/// ½xᵀP_t x + p_tᵀx + beta_t, so the optimal cost of the whole problem from x0 is
/// ½x0ᵀP_0 x0 + p_0ᵀx0 + beta_0 (`cost_to_go(0, x0)`).
template <typename Scalar, int Nx, int Nu>
class RiccatiRecursion {
 public:
  using StateMatrix = Matrix<Scalar, Nx, Nx>;            ///< P_t
  using GainMatrix = Matrix<Scalar, Nu, Nx>;             ///< K_t
  using StateVector = Vector<Scalar, Nx>;                ///< x, p_t
  using InputVector = Vector<Scalar, Nu>;                ///< u, k_t
  using Stage = AffineQuadraticStage<Scalar, Nx, Nu>;    ///< stage data
  using Hamiltonian = StageHamiltonian<Scalar, Nx, Nu>;  ///< local quadratic model
  using Policy = AffinePolicy<Scalar, Nx, Nu>;           ///< the policy of `policy`

  /// An empty recursion (horizon 0, the fixed sizes or 0), what a failed design hands back.
  RiccatiRecursion() : RiccatiRecursion(0) {}

  /// Storage for `horizon` stages with state size nx and input size nu (the defaults are the
  /// fixed sizes). A negative horizon or size, or a size that contradicts a fixed one, makes
  /// every `solve` fail with `InvalidInput`.
  explicit RiccatiRecursion(Index horizon, Index nx = Nx, Index nu = Nu)
      : valid_(horizon >= 0 && nx >= 0 && nu >= 0 && (Nx == Dynamic || nx == Nx) &&
               (Nu == Dynamic || nu == Nu)),
        horizon_(valid_ ? horizon : 0),
        nx_(valid_ ? nx : (Nx == Dynamic ? 0 : Nx)),
        nu_(valid_ ? nu : (Nu == Dynamic ? 0 : Nu)),
        K_(static_cast<std::size_t>(horizon_), GainMatrix::Zero(nu_, nx_)),
        k_(static_cast<std::size_t>(horizon_), InputVector::Zero(nu_)),
        P_(static_cast<std::size_t>(horizon_ + 1), StateMatrix::Zero(nx_, nx_)),
        p_(static_cast<std::size_t>(horizon_ + 1), StateVector::Zero(nx_)),
        beta_(static_cast<std::size_t>(horizon_ + 1), Scalar(0)) {
    H_.Hxx.setZero(nx_, nx_);
    H_.Hxu.setZero(nx_, nu_);
    H_.Huu.setZero(nu_, nu_);
    H_.hx.setZero(nx_);
    H_.hu.setZero(nu_);
    AtP_.setZero(nx_, nx_);
    BtP_.setZero(nu_, nx_);
    W_.setZero(nx_, nx_);
    HuuK_.setZero(nu_, nx_);
    U_.setZero(nu_, nu_);
    pc_.setZero(nx_);
    Huuk_.setZero(nu_);
  }

  /// Runs eqs. 3.29–3.31 backward from P_N = Qf, p_N = qf, beta_N = alpha_f.
  ///
  /// `stage(t)` returns (a const reference to) the `AffineQuadraticStage` of stage t, so a
  /// time-invariant problem returns one stage for every t. `modify(t, H, P_next, p_next)` is
  /// called after H is formed and before the gain step (DDP adds its second-order dynamics
  /// terms Σ_i p_{t+1,i} ∇²f_i there, eq. 3.49); it returns void, and it may be handed
  /// non-finite values, which the finiteness check of H right after it then reports.
  /// `gain_step(t, H, K, k)` fills the gains from a finite H and returns an `Outcome`; the
  /// default `CholeskyGainStep` is eq. 3.31.
  ///
  /// After the gain step the cost-to-go follows from applying u = −Kx − k to the quadratic
  /// model H, a formula valid for any gains:
  ///   P = Hxx − Hxu K − KᵀHxuᵀ + KᵀHuu K,  p = hx − Hxu k + KᵀHuu k − Kᵀhu,
  ///   beta = eta + ½kᵀHuu k − huᵀk,
  /// which reduces to the book's P = Hxx − Hxu K, p = hx − Hxu k, beta = eta − ½huᵀk for the
  /// default gains. P is kept exactly symmetric.
  ///
  /// Fails with `InvalidInput` for a badly constructed recursion, a stage or terminal term of
  /// the wrong size (dynamic sizes) or with a non-finite entry; with `NotConvex` when the
  /// default gain step finds Huu not positive definite (or whatever the custom gain step
  /// reports); with `NumericalFailure` when H, the gains or the cost-to-go become non-finite.
  /// On failure `failed_stage()` is the stage at fault (N for the terminal data).
  template <class StageFn, class Modify = NoModification, class GainStep = CholeskyGainStep>
  Outcome solve(StageFn&& stage, const StateMatrix& Qf, const StateVector& qf, Scalar alpha_f,
                Modify&& modify = {}, GainStep&& gain_step = {}) {
    expected_linear_ = Scalar(0);
    expected_quadratic_ = Scalar(0);
    failed_stage_ = horizon_;
    solved_ = false;
    if (!valid_) return {Status::InvalidInput, "the recursion was built with invalid sizes"};
    if (Qf.rows() != nx_ || Qf.cols() != nx_ || qf.size() != nx_)
      return {Status::InvalidInput, "Qf or qf has the wrong size"};
    if (!all_finite(Qf, qf, alpha_f))
      return {Status::InvalidInput, "the terminal cost has a non-finite entry"};
    symmetric_part(Qf, P_.back());
    p_.back() = qf;
    beta_.back() = alpha_f;

    for (Index t = horizon_ - 1; t >= 0; --t) {
      failed_stage_ = t;
      const auto& s = stage(t);
      if (!sizes_match(s)) return {Status::InvalidInput, "stage data has the wrong size"};
      const auto i = static_cast<std::size_t>(t);
      const StateMatrix& Pn = P_[i + 1];
      const StateVector& pn = p_[i + 1];
      form_hamiltonian(s, Pn, pn, beta_[i + 1]);
      modify(t, H_, Pn, pn);
      if (!all_finite(H_.Hxx, H_.Hxu, H_.Huu, H_.hx, H_.hu, H_.eta)) return non_finite(t, s);
      const Hamiltonian& H = H_;
      const Outcome gains = gain_step(t, H, K_[i], k_[i]);
      if (!gains.ok()) return gains;
      update_cost_to_go(i);
    }
    if (horizon_ > 0) {
      const Outcome first = non_finite_cost_to_go(0);
      if (!first.ok()) return first;
    }
    failed_stage_ = -1;
    solved_ = true;
    return {};
  }

  /// Number of stages N.
  Index horizon() const { return horizon_; }
  /// State size.
  Index nx() const { return nx_; }
  /// Input size.
  Index nu() const { return nu_; }
  /// Feedback gain K_t, t = 0..N−1, of the policy u_t = −K_t x_t − k_t (eq. 3.30).
  const GainMatrix& K(Index t) const { return K_[static_cast<std::size_t>(t)]; }
  /// Feedforward term k_t, t = 0..N−1.
  const InputVector& k(Index t) const { return k_[static_cast<std::size_t>(t)]; }
  /// Quadratic cost-to-go matrix P_t, t = 0..N (symmetric).
  const StateMatrix& P(Index t) const { return P_[static_cast<std::size_t>(t)]; }
  /// Linear cost-to-go term p_t, t = 0..N.
  const StateVector& p(Index t) const { return p_[static_cast<std::size_t>(t)]; }
  /// Constant cost-to-go term beta_t, t = 0..N.
  Scalar beta(Index t) const { return beta_[static_cast<std::size_t>(t)]; }
  /// Σ_t huᵀk over the last solve (for iLQR's expected reduction
  /// ΔJ(α) = −α Σ huᵀk + ½α² Σ kᵀHuu k).
  Scalar expected_linear() const { return expected_linear_; }
  /// Σ_t kᵀHuu k over the last solve.
  Scalar expected_quadratic() const { return expected_quadratic_; }
  /// The stage at which the last solve failed (N for the terminal data), −1 after a success.
  Index failed_stage() const { return failed_stage_; }

  /// The policy of eq. 3.30 of the last solve, u = −K_t x − k_t at stage t =
  /// `stage_index(time, dt, N)`, as an `AffinePolicy` with x̄_t = 0, ū_t = −k_t and the gains
  /// K_t. Allocates the policy's storage; evaluating it allocates nothing with fixed sizes.
  ///
  /// Fails with `InvalidInput` when there was no successful solve, the horizon is 0, or dt is not
  /// positive and finite.
  Result<Policy> policy(Scalar dt) const {
    if (!solved_ || horizon_ < 1)
      return Result<Policy>(Status::InvalidInput,
                            "the recursion has no successful solve of at least one stage");
    const auto n = static_cast<std::size_t>(horizon_);
    typename Policy::States x_bar(n, StateVector::Zero(nx_));
    typename Policy::Inputs u_bar(n);
    for (std::size_t i = 0; i < n; ++i)
      u_bar[i] = -k_[i];
    typename Policy::Gains K(K_.begin(), K_.end());
    return Policy::create(std::move(x_bar), std::move(u_bar), std::move(K), dt);
  }

  /// The cost-to-go ½xᵀP_t x + p_tᵀx + beta_t from state x at stage t (0 ≤ t ≤ N); at t = 0
  /// after a successful solve it is the optimal cost of the whole problem.
  Scalar cost_to_go(Index t, const StateVector& x) const {
    const auto i = static_cast<std::size_t>(t);
    return Scalar(0.5) * x.dot(P_[i] * x) + p_[i].dot(x) + beta_[i];
  }

 private:
  template <class S>
  bool sizes_match(const S& s) const {
    return s.A.rows() == nx_ && s.A.cols() == nx_ && s.B.rows() == nx_ && s.B.cols() == nu_ &&
           s.c.size() == nx_ && s.Q.rows() == nx_ && s.Q.cols() == nx_ && s.R.rows() == nu_ &&
           s.R.cols() == nu_ && s.S.rows() == nx_ && s.S.cols() == nu_ && s.q.size() == nx_ &&
           s.r.size() == nu_;
  }

  // The failure when H of stage t is not finite. One check per stage finds every non-finite
  // value: each entry of the stage data reaches H (0·∞ and 0·NaN are NaN), and each entry of
  // the gains and the cost-to-go of stage t + 1 reaches P, p or beta of that stage and from
  // there H of stage t. The culprit is named here.
  template <class S>
  Outcome non_finite(Index t, const S& s) {
    if (!finite(s)) return {Status::InvalidInput, "stage data has a non-finite entry"};
    if (t + 1 < horizon_) {
      const Outcome next = non_finite_cost_to_go(t + 1);
      if (!next.ok()) return next;
    }
    return {Status::NumericalFailure, "the local quadratic model H is not finite"};
  }

  // The failure when P, p or beta of stage t is not finite (Ok when they are).
  Outcome non_finite_cost_to_go(Index t) {
    const auto i = static_cast<std::size_t>(t);
    if (all_finite(P_[i], p_[i], beta_[i])) return {};
    failed_stage_ = t;
    if (!all_finite(K_[i], k_[i]))
      return {Status::NumericalFailure, "the gain step returned non-finite gains"};
    return {Status::NumericalFailure, "the cost-to-go became non-finite"};
  }

  template <class S>
  static bool finite(const S& s) {
    return all_finite(s.A, s.B, s.c, s.Q, s.R, s.S, s.q, s.r, s.alpha);
  }

  // Eq. 3.29 with P, p, beta of the next stage; products go into preallocated workspace.
  template <class S>
  void form_hamiltonian(const S& s, const StateMatrix& Pn, const StateVector& pn, Scalar bn) {
    AtP_.noalias() = s.A.transpose() * Pn;
    BtP_.noalias() = s.B.transpose() * Pn;
    W_ = s.Q;
    W_.noalias() += AtP_ * s.A;
    symmetric_part(W_, H_.Hxx);
    H_.Hxu = s.S;
    H_.Hxu.noalias() += AtP_ * s.B;
    U_ = s.R;
    U_.noalias() += BtP_ * s.B;
    symmetric_part(U_, H_.Huu);
    pc_.noalias() = Pn * s.c;
    const Scalar cPc = s.c.dot(pc_);
    pc_ += pn;
    H_.hx = s.q;
    H_.hx.noalias() += s.A.transpose() * pc_;
    H_.hu = s.r;
    H_.hu.noalias() += s.B.transpose() * pc_;
    H_.eta = s.alpha + bn + pn.dot(s.c) + Scalar(0.5) * cPc;
  }

  // P, p, beta of stage i from H and the gains (valid for any gains, see solve()).
  void update_cost_to_go(std::size_t i) {
    const GainMatrix& K = K_[i];
    const InputVector& k = k_[i];
    StateMatrix& P = P_[i];
    // P is the symmetric part of Hxx − 2 Hxu K + KᵀHuu K.
    HuuK_.noalias() = H_.Huu * K;
    W_ = H_.Hxx;
    W_.noalias() -= Scalar(2) * H_.Hxu * K;
    W_.noalias() += K.transpose() * HuuK_;
    symmetric_part(W_, P);
    Huuk_.noalias() = H_.Huu * k;
    StateVector& p = p_[i];
    p = H_.hx;
    p.noalias() -= H_.Hxu * k;
    p.noalias() += K.transpose() * Huuk_;
    p.noalias() -= K.transpose() * H_.hu;
    const Scalar lin = H_.hu.dot(k);
    const Scalar quad = k.dot(Huuk_);
    beta_[i] = H_.eta + Scalar(0.5) * quad - lin;
    expected_linear_ += lin;
    expected_quadratic_ += quad;
  }

  template <class T>
  using AlignedVector = std::vector<T, Eigen::aligned_allocator<T>>;

  bool valid_;
  Index horizon_;
  Index nx_;
  Index nu_;
  AlignedVector<GainMatrix> K_;
  AlignedVector<InputVector> k_;
  AlignedVector<StateMatrix> P_;
  AlignedVector<StateVector> p_;
  std::vector<Scalar> beta_;
  Scalar expected_linear_ = 0;
  Scalar expected_quadratic_ = 0;
  Index failed_stage_ = -1;
  bool solved_ = false;
  Hamiltonian H_;
  StateMatrix AtP_;
  Matrix<Scalar, Nu, Nx> BtP_;
  StateMatrix W_;
  GainMatrix HuuK_;
  Matrix<Scalar, Nu, Nu> U_;
  StateVector pc_;
  InputVector Huuk_;
};

}  // namespace ctrl
