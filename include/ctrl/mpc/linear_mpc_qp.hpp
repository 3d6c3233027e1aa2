#pragma once
/// \file
/// The condensed QP of `LinearMpc` (eqs. 3.55–3.57) built from the problem data on run-time
/// sized views, so that the checks and the condensing are compiled once per scalar type,
/// whatever the state, input and horizon sizes of the controllers in a program.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/checks.hpp"
#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/products.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/linalg/view_norms.hpp"
#include "ctrl/mpc/condensing.hpp"
#include "ctrl/mpc/mpc_plan.hpp"
#include "ctrl/qp/arguments.hpp"

namespace ctrl::detail {

/// Sizes of a linear MPC QP: nx states, nu inputs, a horizon of N stages, np polyhedral rows
/// per stage, and one slack per state component when the state box is soft.
struct LinearMpcShape {
  Index nx;       ///< states
  Index nu;       ///< inputs
  Index horizon;  ///< stages N
  Index np;       ///< polyhedral rows per stage
  bool soft;      ///< soft state box (one slack per state component)
  Index slacks() const { return soft ? nx : 0; }
  /// QP variables: the stacked inputs, then the slacks.
  Index variables() const { return horizon * nu + slacks(); }
  /// QP rows of the state box per stage (two one-sided rows per component when soft).
  Index state_rows() const { return soft ? 2 * nx : nx; }
  /// QP rows: state boxes for k = 1 … N, polyhedral rows for k = 0 … N−1, the terminal box.
  Index rows() const { return horizon * state_rows() + horizon * np + nx; }
};

/// The data of `LinearMpc::Problem` as views.
template <typename Scalar>
struct LinearMpcData {
  ConstMatrixMap<Scalar> A, B, Q, R, Qf, F, G;
  ConstVectorMap<Scalar> u_min, u_max, x_min, x_max, h;
  Scalar terminal_radius, soft_linear_weight, soft_quadratic_weight;
};

/// The QP of one step is min ½UᵀHU + (g_x x + g_0)ᵀU s.t. l_0 − O x ≤ CU ≤ u_0 − O x,
/// zl ≤ U ≤ zu; views of the controller's storage for all but H and C, which the QP solver
/// copies at its setup.
template <typename Scalar>
struct LinearMpcQp {
  MatrixMap<Scalar> gx, offset;
  VectorMap<Scalar> g0, l0, u0, zl, zu;
};

/// The views of a `LinearMpcProblem` (any sizes), as `check_linear_mpc` and the condensing
/// take them.
template <class Problem>
LinearMpcData<typename Problem::Scalar> linear_mpc_data(const Problem& p) {
  return {const_view(p.A),
          const_view(p.B),
          const_view(p.Q),
          const_view(p.R),
          const_view(p.Qf),
          const_view(p.F),
          const_view(p.G),
          const_vector_view(p.u_min),
          const_vector_view(p.u_max),
          const_vector_view(p.x_min),
          const_vector_view(p.x_max),
          const_vector_view(p.h),
          p.terminal_radius,
          p.soft_linear_weight,
          p.soft_quadratic_weight};
}

/// The sizes of `LinearMpc::setup`'s data against the shape (nx, nu, np from A, B, h); the
/// message names the first argument of the wrong size.
template <typename Scalar>
Outcome check_linear_mpc_sizes(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p) {
  const Index nx = shape.nx, nu = shape.nu, np = shape.np;
  if (nx < 1 || nu < 1)
    return {Status::InvalidInput, "A and B must have at least one state and input"};
  if (shape.horizon < 1) return {Status::InvalidInput, "the horizon must be at least 1"};
  if (p.A.rows() != nx || p.A.cols() != nx) return {Status::InvalidInput, "A must be nx by nx"};
  if (p.B.rows() != nx) return {Status::InvalidInput, "B must have nx rows"};
  if (p.Q.rows() != nx || p.Q.cols() != nx) return {Status::InvalidInput, "Q must be nx by nx"};
  if (p.R.rows() != nu || p.R.cols() != nu) return {Status::InvalidInput, "R must be nu by nu"};
  if (p.Qf.rows() != nx || p.Qf.cols() != nx) return {Status::InvalidInput, "Qf must be nx by nx"};
  if (p.F.rows() != np || p.F.cols() != nx) return {Status::InvalidInput, "F must be np by nx"};
  if (p.G.rows() != np || p.G.cols() != nu) return {Status::InvalidInput, "G must be np by nu"};
  if (p.u_min.size() != nu || p.u_max.size() != nu)
    return {Status::InvalidInput, "u_min and u_max must have nu entries"};
  if (p.x_min.size() != nx || p.x_max.size() != nx)
    return {Status::InvalidInput, "x_min and x_max must have nx entries"};
  return {};
}

/// The checks of `LinearMpc::setup`; see there for the statuses.
template <typename Scalar>
Outcome check_linear_mpc(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  if (const Outcome sizes = check_linear_mpc_sizes(shape, p); !sizes.ok()) return sizes;
  if (!all_finite(p.A, p.B, p.Q, p.R, p.Qf, p.F, p.G))
    return {Status::InvalidInput, "A, B, Q, R, Qf, F or G is not finite"};
  if (!is_symmetric(p.Q)) return {Status::InvalidInput, "Q is not symmetric"};
  if (!is_symmetric(p.R)) return {Status::InvalidInput, "R is not symmetric"};
  if (!is_symmetric(p.Qf)) return {Status::InvalidInput, "Qf is not symmetric"};
  if (const Outcome u = check_bounds(p.u_min, p.u_max, "u_min, u_max: a bound is NaN or crossed");
      !u.ok())
    return u;
  if (const Outcome x = check_bounds(p.x_min, p.x_max, "x_min, x_max: a bound is NaN or crossed");
      !x.ok())
    return x;
  for (Index i = 0; i < shape.np; ++i)
    if (!valid_bound_pair(-inf, p.h(i))) return {Status::InvalidInput, "h is NaN or −∞"};
  if (!(p.terminal_radius >= Scalar(0))) return {Status::InvalidInput, "r_N is negative or NaN"};
  if (shape.soft &&
      !(p.soft_linear_weight > 0 && p.soft_quadratic_weight > 0 &&
        std::isfinite(p.soft_linear_weight) && std::isfinite(p.soft_quadratic_weight)))
    return {Status::InvalidInput, "soft-constraint prices must be positive and finite"};
  return {};
}

/// The cost terms: H = 2(ΓᵀQ̄Γ + R̄) with Q̄ = diag(Q, …, Q, Qf), g_x = 2(Q̄Γ)ᵀΦ, and the slack
/// prices σ (quadratic, in H) and ρ (linear, in g_0) when soft.
template <typename Scalar>
void condense_linear_mpc_cost(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p,
                              const Prediction<Scalar>& pred, Matrix<Scalar, Dynamic, Dynamic>& H,
                              LinearMpcQp<Scalar>& qp) {
  using MatrixX = Matrix<Scalar, Dynamic, Dynamic>;
  const Index nx = shape.nx, nu = shape.nu, N = shape.horizon, nz = shape.variables();
  MatrixX weighted(N * nx, N * nu);  // Q̄Γ block row by block row
  for (Index k = 0; k < N; ++k)
    view_product<Scalar>(strided_view(k == N - 1 ? p.Qf : p.Q), false,
                         strided_view(pred.gamma.middleRows(k * nx, nx)), false,
                         writable_strided_view(weighted.middleRows(k * nx, nx)));
  H.setZero(nz, nz);
  view_product<Scalar>(strided_view(pred.gamma), true, strided_view(weighted), false,
                       writable_strided_view(H.topLeftCorner(N * nu, N * nu)), Scalar(2));
  for (Index k = 0; k < N; ++k)
    H.block(k * nu, k * nu, nu, nu) += Scalar(2) * p.R;
  qp.gx.setZero();
  view_product<Scalar>(strided_view(weighted), true, strided_view(pred.phi), false,
                       writable_strided_view(qp.gx.topRows(N * nu)), Scalar(2));
  qp.g0.setZero();
  if (shape.soft) {
    H.bottomRightCorner(nx, nx).diagonal().setConstant(p.soft_quadratic_weight);
    qp.g0.tail(nx).setConstant(p.soft_linear_weight);
  }
}

/// The constraint rows: the state box of x_{k+1} (two one-sided rows with the slack when soft),
/// the polyhedral rows F x_k + G u_k ≤ h, the terminal box ‖x_N‖∞ ≤ r_N; and the input box and
/// slack bounds on U.
template <typename Scalar>
void condense_linear_mpc_rows(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p,
                              const Prediction<Scalar>& pred, Matrix<Scalar, Dynamic, Dynamic>& C,
                              LinearMpcQp<Scalar>& qp) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const Index nx = shape.nx, nu = shape.nu, N = shape.horizon, np = shape.np;
  const Index rows = shape.state_rows(), inputs = N * nu;
  C.setZero(shape.rows(), shape.variables());
  qp.offset.setZero();
  for (Index k = 0; k < N; ++k)  // state x_{k+1}
    for (Index i = 0; i < nx; ++i) {
      const Index src = k * nx + i;
      const Index first = k * rows + (shape.soft ? 2 * i : i);
      for (Index r = first; r < first + (shape.soft ? 2 : 1); ++r) {
        C.row(r).head(inputs) = pred.gamma.row(src);
        qp.offset.row(r) = pred.phi.row(src);
      }
      if (shape.soft) {  // x − s ≤ x_max and x + s ≥ x_min
        C(first, inputs + i) = Scalar(-1);
        C(first + 1, inputs + i) = Scalar(1);
        qp.l0(first) = -inf, qp.u0(first) = p.x_max(i);
        qp.l0(first + 1) = p.x_min(i), qp.u0(first + 1) = inf;
      } else {
        qp.l0(first) = p.x_min(i), qp.u0(first) = p.x_max(i);
      }
    }
  for (Index k = 0; k < N; ++k)  // F x_k + G u_k ≤ h
    for (Index r = 0; r < np; ++r) {
      const Index row = N * rows + k * np + r;
      if (k == 0) {
        qp.offset.row(row) = p.F.row(r);
      } else {
        view_product<Scalar>(strided_view(p.F.row(r)), false,
                             strided_view(pred.gamma.middleRows((k - 1) * nx, nx)), false,
                             writable_strided_view(C.row(row).head(inputs)));
        view_product<Scalar>(strided_view(p.F.row(r)), false,
                             strided_view(pred.phi.middleRows((k - 1) * nx, nx)), false,
                             writable_strided_view(qp.offset.row(row)));
      }
      C.row(row).segment(k * nu, nu) += p.G.row(r);
      qp.l0(row) = -inf, qp.u0(row) = p.h(r);
    }
  for (Index i = 0; i < nx; ++i) {  // terminal box
    const Index row = N * rows + N * np + i;
    C.row(row).head(inputs) = pred.gamma.row((N - 1) * nx + i);
    qp.offset.row(row) = pred.phi.row((N - 1) * nx + i);
    qp.l0(row) = -p.terminal_radius, qp.u0(row) = p.terminal_radius;
  }
  for (Index k = 0; k < N; ++k) {
    qp.zl.segment(k * nu, nu) = p.u_min;
    qp.zu.segment(k * nu, nu) = p.u_max;
  }
  if (shape.soft) {
    qp.zl.tail(nx).setZero();
    qp.zu.tail(nx).setConstant(inf);
  }
}

/// The references' part of the QP of one step: the gradient g_ref = −2(Bᵀλ_{k+1} + R u_ref,k)
/// of stage k with λ_N = Qf x_ref,N, λ_k = Q x_ref,k + Aᵀλ_{k+1} (the adjoint of the prediction:
/// −2ΓᵀQ̄X_ref − 2R̄U_ref without forming Γ; zero on the slacks), the terminal box
/// x_ref,N ± r_N in the last nx entries of l0 and u0, and the fall-back inputs, u_ref,k clamped
/// to the input box. `work` is nx × 2. O(N (nx² + nx nu + nu²)), no allocation.
template <typename Scalar>
void linear_mpc_reference_terms(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p,
                                ConstMatrixMap<Scalar> x_ref, ConstMatrixMap<Scalar> u_ref,
                                VectorMap<Scalar> g_ref, VectorMap<Scalar> l0, VectorMap<Scalar> u0,
                                MatrixMap<Scalar> hold, MatrixMap<Scalar> work) {
  const Index nx = shape.nx, nu = shape.nu, N = shape.horizon;
  auto lambda = work.col(0);
  auto next = work.col(1);
  view_product<Scalar>(strided_view(p.Qf), false, strided_view(x_ref.col(N)), false,
                       writable_strided_view(lambda));
  for (Index k = N - 1; k >= 0; --k) {
    auto stage = g_ref.segment(k * nu, nu);
    view_product<Scalar>(strided_view(p.B), true, strided_view(lambda), false,
                         writable_strided_view(stage), Scalar(-2));
    view_product<Scalar>(strided_view(p.R), false, strided_view(u_ref.col(k)), false,
                         writable_strided_view(stage), Scalar(-2), Scalar(1));
    view_product<Scalar>(strided_view(p.A), true, strided_view(lambda), false,
                         writable_strided_view(next));
    view_product<Scalar>(strided_view(p.Q), false, strided_view(x_ref.col(k)), false,
                         writable_strided_view(lambda));
    lambda += next;
  }
  g_ref.tail(g_ref.size() - N * nu).setZero();
  const Index box = shape.rows() - nx;
  for (Index i = 0; i < nx; ++i) {  // ‖x_N − x_ref,N‖∞ ≤ r_N
    l0(box + i) = x_ref(i, N) - p.terminal_radius;
    u0(box + i) = x_ref(i, N) + p.terminal_radius;
  }
  clamp_stages(hold, u_ref, p.u_min, p.u_max);
}

/// Whether a plan's predicted states x_k = A x_{k−1} + B u_{k−1} meet the hard state
/// constraints: the box of x_1 … x_N (unless soft), F x_k + G u_k ≤ h and the terminal box
/// ‖x_N − x_ref,N‖∞ ≤ r_N, each to √ε of 1 + |bound| + its terms (the largest state for the
/// boxes). The QP meets its condensed rows to the rounding of their terms, which an unstable A
/// and huge inputs can make far larger than the states (terms of 2e20 met to 4e4 put x_N at
/// −16776 against r_N = 0); the prediction shows it. O(N nx + N np (nx + nu)), no allocation.
template <typename Scalar>
bool plan_meets_state_constraints(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p,
                                  ConstMatrixMap<Scalar> states, ConstMatrixMap<Scalar> inputs,
                                  ConstMatrixMap<Scalar> x_ref) {
  using std::abs;
  const Index nx = shape.nx, nu = shape.nu, N = shape.horizon;
  const Scalar tol = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  const Scalar scale = Scalar(1) + max_abs(states);
  const auto above = [&](Scalar value, Scalar bound, Scalar terms) {
    return value - bound > tol * (terms + (std::isfinite(bound) ? abs(bound) : Scalar(0)));
  };
  for (Index k = 0; k < N; ++k) {
    const auto x = states.col(k + 1);
    if (!shape.soft)
      for (Index i = 0; i < nx; ++i)
        if (above(x(i), p.x_max(i), scale) || above(-x(i), -p.x_min(i), scale)) return false;
    for (Index r = 0; r < shape.np; ++r) {
      if (!std::isfinite(p.h(r))) continue;
      Scalar value = Scalar(0), terms = Scalar(1);
      for (Index i = 0; i < nx; ++i)
        value += p.F(r, i) * states(i, k), terms += abs(p.F(r, i) * states(i, k));
      for (Index j = 0; j < nu; ++j)
        value += p.G(r, j) * inputs(j, k), terms += abs(p.G(r, j) * inputs(j, k));
      if (above(value, p.h(r), terms)) return false;
    }
  }
  for (Index i = 0; i < nx; ++i)
    if (above(abs(states(i, N) - x_ref(i, N)), p.terminal_radius, scale)) return false;
  return true;
}

/// Condenses the problem (eq. 3.55) into H, C and the views of `qp`. Allocates (it runs once,
/// at setup).
template <typename Scalar>
void condense_linear_mpc(const LinearMpcShape& shape, const LinearMpcData<Scalar>& p,
                         Matrix<Scalar, Dynamic, Dynamic>& H, Matrix<Scalar, Dynamic, Dynamic>& C,
                         LinearMpcQp<Scalar> qp) {
  const Prediction<Scalar> pred = predict_matrices<Scalar>(p.A, p.B, shape.horizon);
  condense_linear_mpc_cost(shape, p, pred, H, qp);
  condense_linear_mpc_rows(shape, p, pred, C, qp);
}

}  // namespace ctrl::detail
