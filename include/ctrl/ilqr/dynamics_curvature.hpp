#pragma once
/// \file
/// The second-order dynamics term of DDP (eq. 3.49): Σ_i p_i ∇²f_i at (x, u), the Hessian of
/// pᵀf(x, u) in z = (x, u), which DDP adds to the local quadratic model of the backward pass.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/model/jacobians.hpp"
#include "ctrl/model/linearize.hpp"

namespace ctrl {

/// Σ_i p_i ∇²_{(x,u)} f_i(x, u), an (Nx + Nu)-square symmetric matrix, for DDP.
///
/// With `Differentiation::AutoDiff` (or when f has closed-form `jacobians`) it is the central
/// difference, along each coordinate of z = (x, u), of the exact gradient ∇(pᵀf) = [A B]ᵀp, with
/// steps ε^{1/3}·max(1, |z_j|): error O(h²), about 10⁻¹¹ relative on the cart-pole. That costs
/// 2(Nx + Nu) Jacobians, which on the RK4 cart-pole run faster than one nested-AutoDiff Hessian
/// (7.3 µs against 9.4 µs), and needs no second-order scalar type, whose instantiation through
/// the user's model is the largest part of a DDP program's compile time. With
/// `Differentiation::CentralDifference` it is the four-point second difference of pᵀf.
/// (`weighted_hessian` gives the exact nested-AutoDiff Hessian.) Allocates nothing with fixed
/// sizes.
template <class F, typename Scalar, int Nx, int Nu>
Matrix<Scalar, Nx + Nu, Nx + Nu> dynamics_curvature(const F& f, const Vector<Scalar, Nx>& x,
                                                    const Vector<Scalar, Nu>& u,
                                                    const Vector<Scalar, Nx>& p,
                                                    Differentiation method) {
  static_assert(Nx != Dynamic && Nu != Dynamic, "fixed sizes");
  constexpr int Nz = Nx + Nu;
  using Stacked = Vector<Scalar, Nz>;
  Stacked z;
  z << x, u;
  if (method == Differentiation::CentralDifference &&
      !detail::has_jacobians<F, Vector<Scalar, Nx>, Vector<Scalar, Nu>, Matrix<Scalar, Nx, Nx>,
                             Matrix<Scalar, Nx, Nu>>::value) {
    const auto contracted = [&](const Stacked& zs) {
      return p.dot(f(Vector<Scalar, Nx>(zs.template head<Nx>()),
                     Vector<Scalar, Nu>(zs.template tail<Nu>())));
    };
    return detail::hessian_by_differences(contracted, z);
  }
  Matrix<Scalar, Nx, Nx> A;
  Matrix<Scalar, Nx, Nu> B;
  const auto gradient_at = [&](const Stacked& zs) {
    jacobians(f, Vector<Scalar, Nx>(zs.template head<Nx>()),
              Vector<Scalar, Nu>(zs.template tail<Nu>()), method, A, B);
    Stacked g;
    g << A.transpose() * p, B.transpose() * p;
    return g;
  };
  const Scalar base = std::cbrt(std::numeric_limits<Scalar>::epsilon());
  Matrix<Scalar, Nz, Nz> H;
  Stacked plus = z, minus = z;
  for (Index j = 0; j < Nz; ++j) {
    const Scalar h = detail::difference_step(z(j), base);
    plus(j) = z(j) + h;
    minus(j) = z(j) - h;
    H.col(j) = (gradient_at(plus) - gradient_at(minus)) / (plus(j) - minus(j));
    plus(j) = minus(j) = z(j);
  }
  return Matrix<Scalar, Nz, Nz>((H + H.transpose()) / Scalar(2));
}

}  // namespace ctrl
