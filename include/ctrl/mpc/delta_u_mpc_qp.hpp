#pragma once
/// \file
/// The condensed QP of `DeltaUMpc` (eqs. 3.58–3.61) built from the problem data on run-time
/// sized views, so that the checks and the condensing are compiled once per scalar type.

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
#include "ctrl/qp/arguments.hpp"

namespace ctrl::detail {

/// Sizes of a δu MPC QP: nx states, nu inputs, ny outputs, a horizon of N stages.
struct DeltaUMpcShape {
  Index nx;       ///< states
  Index nu;       ///< inputs
  Index ny;       ///< outputs
  Index horizon;  ///< stages N
  /// QP variables: the stacked increments δU.
  Index variables() const { return horizon * nu; }
  /// QP rows: the input box on u_k, then the state box on x_{k+1}, stage by stage.
  Index rows() const { return horizon * nu + horizon * nx; }
};

/// The data of `DeltaUMpc::Problem` as views.
template <typename Scalar>
struct DeltaUMpcData {
  ConstMatrixMap<Scalar> A, B, C, Qy, R;
  ConstVectorMap<Scalar> u_min, u_max, du_min, du_max, x_min, x_max;
};

/// The QP of one step is min ½δUᵀHδU + (g_x x + g_u u₋₁ − g_ref r)ᵀδU subject to
/// l₀ − O_x x − O_u u₋₁ ≤ CδU ≤ u₀ − O_x x − O_u u₋₁ and zl ≤ δU ≤ zu; views of the controller's
/// storage for all but H and C, which the QP solver copies at its setup.
template <typename Scalar>
struct DeltaUMpcQp {
  MatrixMap<Scalar> g_ref, g_x, g_u, off_x, off_u;
  VectorMap<Scalar> l0, u0, zl, zu;
};

/// The sizes of `DeltaUMpc::setup`'s data against the shape (nx, nu, ny from A, B, C); the
/// message names the first argument of the wrong size.
template <typename Scalar>
Outcome check_delta_u_mpc_sizes(const DeltaUMpcShape& shape, const DeltaUMpcData<Scalar>& p) {
  const Index nx = shape.nx, nu = shape.nu, ny = shape.ny;
  if (nx < 1 || nu < 1 || ny < 1)
    return {Status::InvalidInput, "A, B and C must have at least one state, input and output"};
  if (shape.horizon < 1) return {Status::InvalidInput, "the horizon must be at least 1"};
  if (p.A.rows() != nx || p.A.cols() != nx) return {Status::InvalidInput, "A must be nx by nx"};
  if (p.B.rows() != nx) return {Status::InvalidInput, "B must have nx rows"};
  if (p.C.cols() != nx) return {Status::InvalidInput, "C must have nx columns"};
  if (p.Qy.rows() != ny || p.Qy.cols() != ny) return {Status::InvalidInput, "Qy must be ny by ny"};
  if (p.R.rows() != nu || p.R.cols() != nu) return {Status::InvalidInput, "R must be nu by nu"};
  if (p.u_min.size() != nu || p.u_max.size() != nu)
    return {Status::InvalidInput, "u_min and u_max must have nu entries"};
  if (p.du_min.size() != nu || p.du_max.size() != nu)
    return {Status::InvalidInput, "du_min and du_max must have nu entries"};
  if (p.x_min.size() != nx || p.x_max.size() != nx)
    return {Status::InvalidInput, "x_min and x_max must have nx entries"};
  return {};
}

/// The checks of `DeltaUMpc::setup`; see there for the statuses.
template <typename Scalar>
Outcome check_delta_u_mpc(const DeltaUMpcShape& shape, const DeltaUMpcData<Scalar>& p) {
  if (const Outcome sizes = check_delta_u_mpc_sizes(shape, p); !sizes.ok()) return sizes;
  if (!all_finite(p.A, p.B, p.C, p.Qy, p.R))
    return {Status::InvalidInput, "A, B, C, Qy or R is not finite"};
  if (!is_symmetric(p.Qy)) return {Status::InvalidInput, "Qy is not symmetric"};
  if (!is_symmetric(p.R)) return {Status::InvalidInput, "R is not symmetric"};
  if (const Outcome u = check_bounds(p.u_min, p.u_max, "u_min, u_max: a bound is NaN or crossed");
      !u.ok())
    return u;
  if (const Outcome du =
          check_bounds(p.du_min, p.du_max, "du_min, du_max: a bound is NaN or crossed");
      !du.ok())
    return du;
  return check_bounds(p.x_min, p.x_max, "x_min, x_max: a bound is NaN or crossed");
}

/// The cost terms: with U = E u₋₁ + T δU (eq. 3.60 stacked, T block lower triangular with
/// identity blocks), the outputs Y = C̄X and the weighted output map Q̄_y C̄ Γ_δ,
/// H = 2(Γ_δᵀC̄ᵀQ̄_yC̄Γ_δ + R̄), and the linear terms in x, u₋₁ and the references.
template <typename Scalar>
void condense_delta_u_cost(const DeltaUMpcShape& shape, const DeltaUMpcData<Scalar>& p,
                           const Prediction<Scalar>& pred,
                           const Matrix<Scalar, Dynamic, Dynamic>& gamma_d,
                           const Matrix<Scalar, Dynamic, Dynamic>& psi,
                           Matrix<Scalar, Dynamic, Dynamic>& H, DeltaUMpcQp<Scalar>& qp) {
  using MatrixX = Matrix<Scalar, Dynamic, Dynamic>;
  const Index nx = shape.nx, nu = shape.nu, ny = shape.ny, N = shape.horizon;
  const Index nz = shape.variables();
  MatrixX out_d(N * ny, nz), out_x(N * ny, nx), out_u(N * ny, nu), weighted(N * ny, nz);
  const auto C_times = [&](const MatrixX& m, Index k, MatrixX& out) {  // block row k of C̄ m
    view_product<Scalar>(strided_view(p.C), false, strided_view(m.middleRows(k * nx, nx)), false,
                         writable_strided_view(out.middleRows(k * ny, ny)));
  };
  for (Index k = 0; k < N; ++k) {
    C_times(gamma_d, k, out_d);
    C_times(pred.phi, k, out_x);
    C_times(psi, k, out_u);
    view_product<Scalar>(strided_view(p.Qy), false, strided_view(out_d.middleRows(k * ny, ny)),
                         false, writable_strided_view(weighted.middleRows(k * ny, ny)));
  }
  H.resize(nz, nz);
  view_product<Scalar>(strided_view(out_d), true, strided_view(weighted), false,
                       writable_strided_view(H), Scalar(2));
  for (Index k = 0; k < N; ++k)
    H.block(k * nu, k * nu, nu, nu) += Scalar(2) * p.R;
  qp.g_ref = Scalar(2) * weighted.transpose();
  view_product<Scalar>(strided_view(qp.g_ref), false, strided_view(out_x), false,
                       writable_strided_view(qp.g_x));
  view_product<Scalar>(strided_view(qp.g_ref), false, strided_view(out_u), false,
                       writable_strided_view(qp.g_u));
}

/// Whether a plan meets its boxes where the user sees them: the inputs u_0 … u_{N−1} within
/// [u_min, u_max] to √ε of 1 + |bound| + the largest input, and the predicted states
/// x_1 … x_N within [x_min, x_max] to √ε of 1 + |bound| + the largest state. The QP meets its
/// condensed rows only to the rounding of their offsets: with B₁ = 3.7e78 and u₋₁ = −4 the
/// offset of x₁'s rows is 1.5e79, and a plan with x₁ = −5 against x₁ ≥ 0 met them; with
/// u₋₁ = 3.8e19 and |u| ≤ 2, one with u₁ = −1170. O(N (nx + nu)), no allocation.
template <typename Scalar>
bool delta_u_plan_meets_boxes(const DeltaUMpcData<Scalar>& p, ConstMatrixMap<Scalar> states,
                              ConstMatrixMap<Scalar> inputs) {
  using std::abs;
  const Scalar tol = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  const auto outside = [&](Scalar value, Scalar lo, Scalar hi, Scalar scale) {
    const auto beyond = [&](Scalar miss, Scalar bound) {
      return miss > tol * (scale + (std::isfinite(bound) ? abs(bound) : Scalar(0)));
    };
    return beyond(value - hi, hi) || beyond(lo - value, lo);
  };
  const Scalar state_scale = Scalar(1) + max_abs(states);
  const Scalar input_scale = Scalar(1) + max_abs(inputs);
  for (Index k = 0; k < inputs.cols(); ++k) {
    for (Index i = 0; i < inputs.rows(); ++i)
      if (outside(inputs(i, k), p.u_min(i), p.u_max(i), input_scale)) return false;
    for (Index i = 0; i < states.rows(); ++i)
      if (outside(states(i, k + 1), p.x_min(i), p.x_max(i), state_scale)) return false;
  }
  return true;
}

/// Condenses the problem into H, C and the views of `qp`. Allocates (it runs once, at setup).
template <typename Scalar>
void condense_delta_u_mpc(const DeltaUMpcShape& shape, const DeltaUMpcData<Scalar>& p,
                          Matrix<Scalar, Dynamic, Dynamic>& H, Matrix<Scalar, Dynamic, Dynamic>& C,
                          DeltaUMpcQp<Scalar> qp) {
  using MatrixX = Matrix<Scalar, Dynamic, Dynamic>;
  const Index nx = shape.nx, nu = shape.nu, N = shape.horizon, nz = shape.variables();
  const Prediction<Scalar> pred = predict_matrices<Scalar>(p.A, p.B, N);
  MatrixX gamma_d(N * nx, nz);              // Γ T: column block j is Σ_{i≥j} Γ_{·,i}
  MatrixX psi = MatrixX::Zero(N * nx, nu);  // Γ E
  for (Index j = N - 1; j >= 0; --j) {
    gamma_d.middleCols(j * nu, nu) = pred.gamma.middleCols(j * nu, nu);
    if (j + 1 < N) gamma_d.middleCols(j * nu, nu) += gamma_d.middleCols((j + 1) * nu, nu);
    psi += pred.gamma.middleCols(j * nu, nu);
  }
  condense_delta_u_cost(shape, p, pred, gamma_d, psi, H, qp);
  C.setZero(shape.rows(), nz);
  qp.off_x.setZero();
  qp.off_u.setZero();
  for (Index k = 0; k < N; ++k) {
    for (Index i = 0; i < nu; ++i) {  // u_k = u_{−1} + Σ_{j≤k} δu_j
      const Index row = k * nu + i;
      for (Index j = 0; j <= k; ++j)
        C(row, j * nu + i) = Scalar(1);
      qp.off_u(row, i) = Scalar(1);
      qp.l0(row) = p.u_min(i), qp.u0(row) = p.u_max(i);
    }
    for (Index i = 0; i < nx; ++i) {  // x_{k+1}
      const Index row = N * nu + k * nx + i;
      C.row(row) = gamma_d.row(k * nx + i);
      qp.off_x.row(row) = pred.phi.row(k * nx + i);
      qp.off_u.row(row) = psi.row(k * nx + i);
      qp.l0(row) = p.x_min(i), qp.u0(row) = p.x_max(i);
    }
  }
  for (Index k = 0; k < N; ++k) {
    qp.zl.segment(k * nu, nu) = p.du_min;
    qp.zu.segment(k * nu, nu) = p.du_max;
  }
}

}  // namespace ctrl::detail
