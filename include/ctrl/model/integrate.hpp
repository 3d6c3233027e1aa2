#pragma once
/// \file
/// One-step integrators for ẋ = f(x, u) with u held constant over the step.

#include <type_traits>

#include "ctrl/core/types.hpp"

namespace ctrl {

namespace detail {
/// v itself when it is already a `Plain`, otherwise v evaluated into a `Plain`: a step taken on
/// stored vectors copies nothing.
template <class Plain, class Derived>
std::conditional_t<std::is_same_v<Plain, Derived>, const Plain&, Plain> as_plain(
    const Eigen::MatrixBase<Derived>& v) {
  return v.derived();
}
}  // namespace detail

/// Forward Euler: x + dt f(x, u) (eq. 3.62). First-order accurate. x and u may be Eigen
/// expressions; the scalar (and dt's type) is x's. Cannot fail: non-finite data give non-finite
/// states.
template <class F, class DerivedX, class DerivedU>
Vector<typename DerivedX::Scalar, DerivedX::RowsAtCompileTime> euler_step(
    const F& f, const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u,
    const typename DerivedX::Scalar& dt) {
  using Scalar = typename DerivedX::Scalar;
  using X = Vector<Scalar, DerivedX::RowsAtCompileTime>;
  using U = Vector<Scalar, DerivedU::RowsAtCompileTime>;
  const auto& xs = detail::as_plain<X>(x);
  const auto& us = detail::as_plain<U>(u);
  return xs + dt * f(xs, us);
}

/// Classical fourth-order Runge–Kutta step. Its local error is O(dt⁵), the global error O(dt⁴).
/// x and u may be Eigen expressions; the scalar (and dt's type) is x's. Cannot fail: non-finite
/// data give non-finite states.
template <class F, class DerivedX, class DerivedU>
Vector<typename DerivedX::Scalar, DerivedX::RowsAtCompileTime> rk4_step(
    const F& f, const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u,
    const typename DerivedX::Scalar& dt) {
  using Scalar = typename DerivedX::Scalar;
  using X = Vector<Scalar, DerivedX::RowsAtCompileTime>;
  using U = Vector<Scalar, DerivedU::RowsAtCompileTime>;
  const auto& x0 = detail::as_plain<X>(x);
  const auto& us = detail::as_plain<U>(u);
  const Scalar half = dt / Scalar(2);
  const X k1 = f(x0, us);
  const X k2 = f(X(x0 + half * k1), us);
  const X k3 = f(X(x0 + half * k2), us);
  const X k4 = f(X(x0 + dt * k3), us);
  return x0 + (dt / Scalar(6)) * (k1 + Scalar(2) * k2 + Scalar(2) * k3 + k4);
}

}  // namespace ctrl
