#pragma once
/// \file
/// The second-order dynamics term of DDP (eq. 3.49): Σ_i p_i ∇²f_i at (x, u), the Hessian of
/// pᵀf(x, u) in z = (x, u), which DDP adds to the local quadratic model of the backward pass.

#include <Eigen/Core>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/model/jacobians.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/model.hpp"

namespace ctrl {

namespace detail {

/// `dynamics_curvature` on evaluated vectors; sizes fixed or `Dynamic`.
template <typename Scalar, int Nx, int Nu, class F>
Matrix<Scalar, size_sum(Nx, Nu), size_sum(Nx, Nu)> dynamics_curvature_of(
    const F& f, const Vector<Scalar, Nx>& x, const Vector<Scalar, Nu>& u,
    const Vector<Scalar, Nx>& p, Differentiation method) {
  constexpr int Nz = size_sum(Nx, Nu);
  using StateVector = Vector<Scalar, Nx>;
  using InputVector = Vector<Scalar, Nu>;
  using Stacked = Vector<Scalar, Nz>;
  const Index nx = x.size(), nu = u.size(), nz = nx + nu;
  // z = (x, u) is stacked, split and differenced by plain loops over coefficients (Eigen's
  // comma initializers and block copies at these sizes would be instantiations of their own in
  // every iLQR program, which compiles this term even when DDP is off); the products stay
  // Eigen's, which run faster than loops here.
  if (method == Differentiation::CentralDifference &&
      !is_detected_v<jacobians_call, F, StateVector, InputVector, Matrix<Scalar, Nx, Nx>,
                     Matrix<Scalar, Nx, Nu>>) {
    Stacked z(nz);
    for (Index i = 0; i < nz; ++i)
      z(i) = i < nx ? x(i) : u(i - nx);
    StateVector xs(nx);
    InputVector us(nu);
    const auto contracted = [&](const Stacked& zs) {  // pᵀf at zs
      for (Index i = 0; i < nz; ++i)
        (i < nx ? xs(i) : us(i - nx)) = zs(i);
      const StateVector next = f(xs, us);
      Scalar sum = Scalar(0);
      for (Index i = 0; i < nx; ++i)
        sum += p(i) * next(i);
      return sum;
    };
    return hessian_by_differences(contracted, z);
  }
  Matrix<Scalar, Nx, Nx> A(nx, nx);
  Matrix<Scalar, Nx, Nu> B(nx, nu);
  const auto gradient_at = [&](const Stacked& zs, Stacked& g) {  // ∇(pᵀf) = [Aᵀp; Bᵀp] at zs
    StateVector xs(nx);
    InputVector us(nu);
    for (Index i = 0; i < nz; ++i)
      (i < nx ? xs(i) : us(i - nx)) = zs(i);
    jacobians(f, xs, us, method, A, B);
    g.template head<Nx>(nx).noalias() = A.transpose() * p;
    g.template segment<Nu>(nx, nu).noalias() = B.transpose() * p;
  };
  const Scalar base = first_difference_base<Scalar>();
  Matrix<Scalar, Nz, Nz> H(nz, nz);
  Stacked plus(nz), g_plus(nz), g_minus(nz);
  for (Index i = 0; i < nz; ++i)
    plus(i) = i < nx ? x(i) : u(i - nx);
  Stacked minus = plus;
  for (Index j = 0; j < nz; ++j) {
    const Scalar zj = plus(j), h = difference_step(zj, base);
    plus(j) = zj + h;
    minus(j) = zj - h;
    gradient_at(plus, g_plus);
    gradient_at(minus, g_minus);
    for (Index i = 0; i < nz; ++i)
      H(i, j) = (g_plus(i) - g_minus(i)) / (plus(j) - minus(j));
    plus(j) = minus(j) = zj;
  }
  symmetrize(H);
  return H;
}

}  // namespace detail

/// Σ_i p_i ∇²_{(x,u)} f_i(x, u) (eq. 3.49), an (nx + nu)-square symmetric matrix with blocks
/// [[f_xx, f_xu], [f_ux, f_uu]] contracted with p, for DDP's backward pass.
///
/// f is a map templated on the scalar, x⁺ = f(x, u), optionally with a closed-form
/// `jacobians(x, u, A, B)` member (see `ctrl::jacobians`). x, u and p are any Eigen vector
/// expressions of sizes nx, nu and nx; the sizes may be fixed or `Dynamic`.
///
/// With `Differentiation::AutoDiff`, or when f has closed-form `jacobians`, the result is the
/// central difference, along each coordinate of z = (x, u), of the exact gradient
/// ∇(pᵀf) = [A B]ᵀp, with steps ε^{1/3}·max(1, |z_j|): error O(h²). That costs 2(nx + nu)
/// Jacobians and needs no second-order scalar type, whose instantiation through the user's
/// model dominates the compile time of a DDP program. With `Differentiation::CentralDifference`
/// it is the four-point second difference of pᵀf. `weighted_hessian` gives the exact
/// nested-AutoDiff Hessian. Preconditions: p has as many entries as x and f(x, u) does.
/// Allocates nothing with fixed sizes.
template <class F, class DerivedX, class DerivedU, class DerivedP>
Matrix<typename DerivedX::Scalar,
       size_sum(DerivedX::RowsAtCompileTime, DerivedU::RowsAtCompileTime),
       size_sum(DerivedX::RowsAtCompileTime, DerivedU::RowsAtCompileTime)>
dynamics_curvature(const F& f, const Eigen::MatrixBase<DerivedX>& x,
                   const Eigen::MatrixBase<DerivedU>& u, const Eigen::MatrixBase<DerivedP>& p,
                   Differentiation method = Differentiation::AutoDiff) {
  using Scalar = typename DerivedX::Scalar;
  constexpr int Nx = DerivedX::RowsAtCompileTime;
  constexpr int Nu = DerivedU::RowsAtCompileTime;
  return detail::dynamics_curvature_of<Scalar, Nx, Nu>(
      f, Vector<Scalar, Nx>(x), Vector<Scalar, Nu>(u), Vector<Scalar, Nx>(p), method);
}

}  // namespace ctrl
