#pragma once
/// \file
/// One-step integrators for ẋ = f(x, u) with u held constant over the step.

#include "ctrl/core/types.hpp"

namespace ctrl {

/// Forward Euler: x + dt f(x, u). First-order accurate.
template <class F, typename T, int Nx, int Nu>
Vector<T, Nx> euler_step(const F& f, const Vector<T, Nx>& x, const Vector<T, Nu>& u,
                         const typename detail::NonDeduced<T>::type& dt) {
  return x + dt * f(x, u);
}

/// Classical fourth-order Runge–Kutta step. Its local error is O(dt⁵), the global error O(dt⁴).
template <class F, typename T, int Nx, int Nu>
Vector<T, Nx> rk4_step(const F& f, const Vector<T, Nx>& x, const Vector<T, Nu>& u,
                       const typename detail::NonDeduced<T>::type& dt) {
  const T half = dt / T(2);
  const Vector<T, Nx> k1 = f(x, u);
  const Vector<T, Nx> k2 = f(Vector<T, Nx>(x + half * k1), u);
  const Vector<T, Nx> k3 = f(Vector<T, Nx>(x + half * k2), u);
  const Vector<T, Nx> k4 = f(Vector<T, Nx>(x + dt * k3), u);
  return x + (dt / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
}

}  // namespace ctrl
