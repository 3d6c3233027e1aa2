#pragma once
/// \file
/// The data of a linear MPC problem (eqs. 3.55–3.57 with boxes, polyhedral rows, a terminal set
/// and soft-constraint prices), shared by `LinearMpc` (dense QP) and `RiccatiMpc` (interior
/// point on the Riccati recursion).

#include <limits>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Data of a linear MPC problem with Nx states, Nu inputs, horizon N and Np polyhedral rows per
/// stage (each fixed or `Dynamic`). Bounds may be ±infinity (the default: unconstrained); each
/// pair must pass `detail::valid_bound_pair`. With fixed sizes the default constructor gives
/// the defaults below; with a `Dynamic` size, construct it with the sizes.
template <typename ScalarType, int Nx, int Nu, int N, int Np = 0>
struct LinearMpcProblem {
  /// The scalar type of the data.
  using Scalar = ScalarType;
  /// The defaults at the template's sizes (a `Dynamic` size starts empty, horizon 0).
  LinearMpcProblem() : LinearMpcProblem(fixed(Nx), fixed(Nu), fixed(N), fixed(Np)) {}
  /// The defaults for nx states, nu inputs, a horizon of `stages` stages and np polyhedral
  /// rows per stage (sizes the template fixes are taken from it).
  LinearMpcProblem(Index nx, Index nu, Index stages, Index np = fixed(Np))
      : A(sized<SquareMatrix<Scalar, Nx>>(nx, nx).setIdentity()),
        B(sized<Matrix<Scalar, Nx, Nu>>(nx, nu).setZero()),
        Q(sized<SquareMatrix<Scalar, Nx>>(nx, nx).setIdentity()),
        R(sized<SquareMatrix<Scalar, Nu>>(nu, nu).setIdentity()),
        Qf(sized<SquareMatrix<Scalar, Nx>>(nx, nx).setIdentity()),
        u_min(sized<Vector<Scalar, Nu>>(nu, 1).setConstant(-infinity())),
        u_max(sized<Vector<Scalar, Nu>>(nu, 1).setConstant(infinity())),
        x_min(sized<Vector<Scalar, Nx>>(nx, 1).setConstant(-infinity())),
        x_max(sized<Vector<Scalar, Nx>>(nx, 1).setConstant(infinity())),
        F(sized<Matrix<Scalar, Np, Nx>>(np, nx).setZero()),
        G(sized<Matrix<Scalar, Np, Nu>>(np, nu).setZero()),
        h(sized<Vector<Scalar, Np>>(np, 1).setConstant(infinity())),
        horizon(N == Dynamic ? stages : N) {}

  /// State matrix of x_{t+1} = A x_t + B u_t.
  SquareMatrix<Scalar, Nx> A;
  /// Input matrix.
  Matrix<Scalar, Nx, Nu> B;
  /// State weight of eq. 3.56, Q ⪰ 0, symmetric.
  SquareMatrix<Scalar, Nx> Q;
  /// Input weight of eq. 3.56, R ≻ 0, symmetric.
  SquareMatrix<Scalar, Nu> R;
  /// Terminal weight Qf ⪰ 0: Q, or the DARE solution P of eq. 3.22 (then the unconstrained
  /// MPC is the LQR).
  SquareMatrix<Scalar, Nx> Qf;
  /// Lower input bound, u_min ≤ u_k (k = 0 … N−1).
  Vector<Scalar, Nu> u_min;
  /// Upper input bound, u_k ≤ u_max.
  Vector<Scalar, Nu> u_max;
  /// Lower state bound, x_min ≤ x_k (k = 1 … N).
  Vector<Scalar, Nx> x_min;
  /// Upper state bound, x_k ≤ x_max.
  Vector<Scalar, Nx> x_max;
  /// State part of the polyhedral rows F x_k + G u_k ≤ h, k = 0 … N−1.
  Matrix<Scalar, Np, Nx> F;
  /// Input part of the polyhedral rows.
  Matrix<Scalar, Np, Nu> G;
  /// Right-hand side of the polyhedral rows (+∞: no row; never NaN or −∞).
  Vector<Scalar, Np> h;
  /// The horizon N (with a fixed N, N itself).
  Index horizon;
  /// Terminal set ‖x_N − x_ref,N‖∞ ≤ r_N (0: x_N = x_ref,N; ∞: none).
  Scalar terminal_radius = infinity();
  /// Soft-constraint price ρ of the ℓ1 term (> 0, finite); used by `LinearMpc` with Soft.
  Scalar soft_linear_weight = Scalar(1e4);
  /// Soft-constraint price σ of the quadratic term (> 0, finite); used by `LinearMpc` with
  /// Soft.
  Scalar soft_quadratic_weight = Scalar(1);

 private:
  static constexpr Index fixed(int size) { return size == Dynamic ? 0 : size; }
  static Scalar infinity() { return std::numeric_limits<Scalar>::infinity(); }
  // A matrix of type M with the run-time sizes given where M has none.
  template <class M>
  static M sized(Index rows, Index cols) {
    return M(M::RowsAtCompileTime == Dynamic ? rows : Index(M::RowsAtCompileTime),
             M::ColsAtCompileTime == Dynamic ? cols : Index(M::ColsAtCompileTime));
  }
};

}  // namespace ctrl
