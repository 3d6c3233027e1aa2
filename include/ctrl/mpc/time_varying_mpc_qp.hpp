#pragma once
/// \file
/// The condensed QP of `TimeVaryingMpc`, rebuilt at every step from the stages on run-time
/// sized views (compiled once per scalar type, allocation-free): with
/// x_{k+1} = A_k x_k + B_k u_k + c_k the stacked states are X = F + ΓU, where F is the free
/// response (U = 0) from the measured x_0 and block (k, j) of Γ is A_k ⋯ A_{j+1} B_j (eq. 3.55
/// with time-varying matrices and an affine term).

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/view_norms.hpp"

namespace ctrl::detail {

/// The stages of a time-varying MPC as views: stage k's A_k, B_k, Q_k, R_k are the k-th column
/// blocks of A (nx × N·nx), B (nx × N·nu), Q (nx × N·nx), R (nu × N·nu); c_k, x_ref,k and
/// u_ref,k are columns of c (nx × N), x_ref (nx × (N+1)) and u_ref (nu × N).
template <typename Scalar>
struct TimeVaryingStages {
  ConstMatrixMap<Scalar> A, B, c, Q, R, Qf, x_ref, u_ref;
};

/// The bounds of a time-varying MPC: input box, state box on x_1 … x_N, terminal radius
/// ‖x_N − x_ref,N‖∞ ≤ r_N.
template <typename Scalar>
struct TimeVaryingBounds {
  ConstVectorMap<Scalar> u_min, u_max, x_min, x_max;
  Scalar terminal_radius;
};

/// The QP of one step, min ½UᵀHU + gᵀU s.t. l ≤ CU ≤ u, zl ≤ U ≤ zu, as views of the
/// controller's storage, and its workspace: Γ and Q̄Γ (N·nx × N·nu), the free response F
/// (nx × (N+1), column k the state x_k under U = 0) and nx × 2 scalars.
template <typename Scalar>
struct TimeVaryingQp {
  MatrixMap<Scalar> H, C;
  VectorMap<Scalar> g, l, u, zl, zu;
  MatrixMap<Scalar> gamma, weighted, free, work;
};

/// Condenses the stages at the measured state x0 into `qp`: H = 2(ΓᵀQ̄Γ + R̄) with
/// Q̄ = diag(Q_1, …, Q_{N−1}, Qf), the gradient g_k = 2(B_kᵀλ_{k+1} − R_k u_ref,k) by the adjoint
/// λ_N = Qf(F_N − x_ref,N), λ_j = Q_j(F_j − x_ref,j) + A_jᵀλ_{j+1}, and the rows: the state box
/// of x_1 … x_N (C = Γ, bounds moved by F), then the terminal box (the last block row of Γ
/// again). Costs O(N²(nx² nu + nx nu²)) and allocates nothing.
template <typename Scalar>
void condense_time_varying_mpc(const TimeVaryingStages<Scalar>& s,
                               const TimeVaryingBounds<Scalar>& b, ConstVectorMap<Scalar> x0,
                               TimeVaryingQp<Scalar>& qp) {
  const Index nx = s.A.rows(), nu = s.R.rows(), N = s.c.cols();
  const auto A = [&](Index k) { return s.A.middleCols(k * nx, nx); };
  const auto B = [&](Index k) { return s.B.middleCols(k * nu, nu); };
  const auto Q = [&](Index k) {  // the weight of x_k: stage k's Q, Qf at k = N
    return k < N ? strided_view(s.Q.middleCols(k * nx, nx)) : strided_view(s.Qf);
  };
  // Free response and Γ, block row by block row: row k is the state x_{k+1}.
  qp.free.col(0) = x0;
  qp.gamma.setZero();
  for (Index k = 0; k < N; ++k) {
    view_product<Scalar>(strided_view(A(k)), false, strided_view(qp.free.col(k)), false,
                         writable_strided_view(qp.free.col(k + 1)));
    qp.free.col(k + 1) += s.c.col(k);
    auto row = qp.gamma.middleRows(k * nx, nx);
    if (k > 0)
      view_product<Scalar>(strided_view(A(k)), false,
                           strided_view(qp.gamma.block((k - 1) * nx, 0, nx, k * nu)), false,
                           writable_strided_view(row.leftCols(k * nu)));
    row.middleCols(k * nu, nu) = B(k);
  }
  // H = 2(ΓᵀQ̄Γ + R̄).
  for (Index k = 0; k < N; ++k)
    view_product<Scalar>(Q(k + 1), false, strided_view(qp.gamma.middleRows(k * nx, nx)), false,
                         writable_strided_view(qp.weighted.middleRows(k * nx, nx)));
  view_product<Scalar>(strided_view(qp.gamma), true, strided_view(qp.weighted), false,
                       writable_strided_view(qp.H), Scalar(2));
  for (Index k = 0; k < N; ++k)
    qp.H.block(k * nu, k * nu, nu, nu) += Scalar(2) * s.R.middleCols(k * nu, nu);
  // g by the adjoint of the prediction.
  auto lambda = qp.work.col(0);
  auto error = qp.work.col(1);
  error = qp.free.col(N) - s.x_ref.col(N);
  view_product<Scalar>(strided_view(s.Qf), false, strided_view(error), false,
                       writable_strided_view(lambda));
  for (Index k = N - 1; k >= 0; --k) {
    auto stage = qp.g.segment(k * nu, nu);
    view_product<Scalar>(strided_view(B(k)), true, strided_view(lambda), false,
                         writable_strided_view(stage), Scalar(2));
    view_product<Scalar>(strided_view(s.R.middleCols(k * nu, nu)), false,
                         strided_view(s.u_ref.col(k)), false, writable_strided_view(stage),
                         Scalar(-2), Scalar(1));
    if (k == 0) break;
    // λ_k = Q_k(F_k − x_ref,k) + A_kᵀλ_{k+1}, with `error` reused for A_kᵀλ_{k+1}.
    view_product<Scalar>(strided_view(A(k)), true, strided_view(lambda), false,
                         writable_strided_view(error));
    lambda = error;
    error = qp.free.col(k) - s.x_ref.col(k);
    view_product<Scalar>(Q(k), false, strided_view(error), false, writable_strided_view(lambda),
                         Scalar(1), Scalar(1));
  }
  // Rows: the state box of x_1 … x_N, then the terminal box.
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  qp.C.topRows(N * nx) = qp.gamma;
  qp.C.bottomRows(nx) = qp.gamma.bottomRows(nx);
  for (Index k = 0; k < N; ++k)
    for (Index i = 0; i < nx; ++i) {
      const Scalar f = qp.free(i, k + 1);
      qp.l(k * nx + i) = b.x_min(i) == -inf ? -inf : b.x_min(i) - f;
      qp.u(k * nx + i) = b.x_max(i) == inf ? inf : b.x_max(i) - f;
    }
  for (Index i = 0; i < nx; ++i) {
    const Scalar centre = s.x_ref(i, N) - qp.free(i, N);
    qp.l(N * nx + i) = centre - b.terminal_radius;
    qp.u(N * nx + i) = centre + b.terminal_radius;
  }
  for (Index k = 0; k < N; ++k) {
    qp.zl.segment(k * nu, nu) = b.u_min;
    qp.zu.segment(k * nu, nu) = b.u_max;
  }
}

/// Whether a plan's predicted states meet the state box of x_1 … x_N and the terminal box
/// ‖x_N − x_ref,N‖∞ ≤ r_N, each to √ε of 1 + |bound| + the largest state. The QP meets its
/// condensed rows only to the rounding of their terms: with A₂₂ = 2.4e77 in the last stage the
/// rows of x_N need x_{N−1,2} to 78 digits, and a plan with x_{N,2} = 1.3e61 against |x₂| ≤ 1 met
/// them. O(N nx), no allocation.
template <typename Scalar>
bool time_varying_plan_meets_state_constraints(const TimeVaryingBounds<Scalar>& b,
                                               ConstMatrixMap<Scalar> states,
                                               ConstMatrixMap<Scalar> x_ref) {
  using std::abs;
  const Scalar tol = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  const Scalar scale = Scalar(1) + max_abs(states);
  const auto above = [&](Scalar value, Scalar bound) {
    return value - bound > tol * (scale + (std::isfinite(bound) ? abs(bound) : Scalar(0)));
  };
  const Index nx = states.rows(), N = states.cols() - 1;
  for (Index k = 1; k <= N; ++k)
    for (Index i = 0; i < nx; ++i)
      if (above(states(i, k), b.x_max(i)) || above(-states(i, k), -b.x_min(i))) return false;
  for (Index i = 0; i < nx; ++i)
    if (above(abs(states(i, N) - x_ref(i, N)), b.terminal_radius)) return false;
  return true;
}

}  // namespace ctrl::detail
