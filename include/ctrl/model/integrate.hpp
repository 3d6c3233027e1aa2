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
  const X dx = f(xs, us);
  X next(xs.size());
  for (Index i = 0; i < xs.size(); ++i)  // one scalar at a time: see `rk4_step`
    next(i) = xs(i) + dt * dx(i);
  return next;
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
  // The combinations run one scalar at a time: with AutoDiff scalars, a vector expression
  // instantiates Eigen's expression and evaluator types over AutoDiff coefficients for each
  // form, where a loop instantiates only the scalar operations that the model needs anyway.
  // The arithmetic is the same.
  const Index n = x0.size();
  const Scalar half = dt / Scalar(2), sixth = dt / Scalar(6);
  const auto stage = [&](const X& k, const Scalar& h) {
    X y(n);
    for (Index i = 0; i < n; ++i)
      y(i) = x0(i) + h * k(i);
    return y;
  };
  const X k1 = f(x0, us);
  const X k2 = f(stage(k1, half), us);
  const X k3 = f(stage(k2, half), us);
  const X k4 = f(stage(k3, dt), us);
  X next(n);
  for (Index i = 0; i < n; ++i)
    next(i) = x0(i) + sixth * (k1(i) + Scalar(2) * k2(i) + Scalar(2) * k3(i) + k4(i));
  return next;
}

}  // namespace ctrl
