#pragma once
/// \file
/// First and second derivatives of models and costs: the Jacobians A = ∂f/∂x, B = ∂f/∂u of
/// eq. 3.42, gradients and Hessians of scalar functions (costs), and the second derivatives of
/// the dynamics that DDP contracts with the cost-to-go gradient (eq. 3.49).
///
/// Every function takes a functor templated on the scalar type, as ctrl's models are, and
/// differentiates it either by forward-mode automatic differentiation (Eigen's AutoDiffScalar
/// with a fixed-size derivative vector when the sizes are fixed, so nothing allocates) or by
/// central finite differences with a step scaled to each coordinate.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/model/linear_model.hpp"
#include "ctrl/model/model.hpp"

// AutoDiff needs Eigen/Core first (it does not include it); types.hpp above brings it.
#include <unsupported/Eigen/AutoDiff>

namespace ctrl {

/// How derivatives are computed.
enum class Differentiation {
  AutoDiff,          ///< forward-mode automatic differentiation: exact to rounding
  CentralDifference  ///< central differences, error O(h²) with h ≈ ε^{1/3} (ε^{1/4} for Hessians)
};

namespace detail {

/// Step for central differences in coordinate value z: base · max(1, |z|), rounded so that
/// z + h is exactly representable.
template <typename T>
T difference_step(T z, T base) {
  using std::abs;
  const T h = base * std::max(T(1), abs(z));
  volatile T zp = z + h;  // the step actually taken, free of rounding in h
  return zp - z;
}

template <typename T>
T first_difference_base() {
  return std::cbrt(std::numeric_limits<T>::epsilon());
}

/// Central differences of fun along each coordinate of v0: calls store(j, (fun(v0 + h e_j) −
/// fun(v0 − h e_j)) / 2h) for every j, with fun returning a vector (a Jacobian column) or a
/// scalar (a gradient entry).
template <class Fun, class V, class Store>
void central_differences(const Fun& fun, const V& v0, Store&& store) {
  using T = typename V::Scalar;
  const T base = first_difference_base<T>();
  V plus = v0, minus = v0;
  for (Index j = 0; j < v0.size(); ++j) {
    const T h = difference_step(v0(j), base);
    plus(j) = v0(j) + h;
    minus(j) = v0(j) - h;
    store(j, (fun(plus) - fun(minus)) / (T(2) * h));
    plus(j) = minus(j) = v0(j);
  }
}

template <typename T>
T second_difference_base() {
  return std::pow(std::numeric_limits<T>::epsilon(), T(0.25));
}

}  // namespace detail

/// The Jacobians A = ∂f/∂x and B = ∂f/∂u of f(x, u) at (x, u) (eq. 3.42). f may be a
/// continuous model (giving the continuous linearization) or a discrete map such as
/// `DiscreteModel` (giving the discrete one), or any functor templated on the scalar; a functor
/// that declares `nx` or `nu` must satisfy the model concept of `ctrl/model/model.hpp`
/// (checked at compile time by `check_model`). Works with fixed and dynamic sizes; with fixed
/// sizes and AutoDiff nothing is allocated. Cannot fail: non-finite inputs give non-finite
/// Jacobians.
template <class F, class DerivedX, class DerivedU>
auto linearize(const F& f, const Eigen::MatrixBase<DerivedX>& x_in,
               const Eigen::MatrixBase<DerivedU>& u_in,
               Differentiation method = Differentiation::AutoDiff) {
  static_assert(detail::check_if_model<F>());
  using T = typename DerivedX::Scalar;
  constexpr int Nx = DerivedX::RowsAtCompileTime;
  constexpr int Nu = DerivedU::RowsAtCompileTime;
  const Vector<T, Nx> x = x_in;
  const Vector<T, Nu> u = u_in;
  const Index n = x.size();
  const Index m = u.size();
  LinearModel<T, Nx, Nu> J;
  J.A.resize(n, n);
  J.B.resize(n, m);
  if (method == Differentiation::AutoDiff) {
    constexpr int Nz = size_sum(Nx, Nu);
    using Ad = Eigen::AutoDiffScalar<Vector<T, Nz>>;
    Vector<Ad, Nx> xa(n);
    Vector<Ad, Nu> ua(m);
    for (Index i = 0; i < n; ++i)
      xa(i) = Ad(x(i), n + m, i);
    for (Index j = 0; j < m; ++j)
      ua(j) = Ad(u(j), n + m, n + j);
    const Vector<Ad, Nx> y = f(xa, ua);
    for (Index i = 0; i < n; ++i) {
      const auto& d = y(i).derivatives();
      if (d.size() == 0) {  // a constant output: zero derivatives
        J.A.row(i).setZero();
        J.B.row(i).setZero();
        continue;
      }
      J.A.row(i) = d.head(n).transpose();
      J.B.row(i) = d.tail(m).transpose();
    }
    return J;
  }
  detail::central_differences([&](const Vector<T, Nx>& xs) { return f(xs, u); }, x,
                              [&](Index j, const auto& column) { J.A.col(j) = column; });
  detail::central_differences([&](const Vector<T, Nu>& us) { return f(x, us); }, u,
                              [&](Index j, const auto& column) { J.B.col(j) = column; });
  return J;
}

/// Gradient of a scalar function g(z) templated on the scalar (a cost, say).
template <class G, class Derived>
auto gradient(const G& g, const Eigen::MatrixBase<Derived>& z_in,
              Differentiation method = Differentiation::AutoDiff) {
  using T = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  const Vector<T, N> z = z_in;
  const Index n = z.size();
  Vector<T, N> grad(n);
  if (method == Differentiation::AutoDiff) {
    using Ad = Eigen::AutoDiffScalar<Vector<T, N>>;
    Vector<Ad, N> za(n);
    for (Index i = 0; i < n; ++i)
      za(i) = Ad(z(i), n, i);
    const Ad y = g(za);
    if (y.derivatives().size() == 0)
      grad.setZero();
    else
      grad = y.derivatives();
    return grad;
  }
  detail::central_differences(g, z, [&](Index j, T derivative) { grad(j) = derivative; });
  return grad;
}

namespace detail {

/// Hessian of g at z by nested forward-mode AutoDiff (exact to rounding), not symmetrized.
template <class G, typename T, int N>
Matrix<T, N, N> hessian_by_autodiff(const G& g, const Vector<T, N>& z) {
  const Index n = z.size();
  Matrix<T, N, N> H(n, n);
  using Inner = Eigen::AutoDiffScalar<Vector<T, N>>;
  using Outer = Eigen::AutoDiffScalar<Vector<Inner, N>>;
  Vector<Outer, N> za(n);
  for (Index i = 0; i < n; ++i) {
    za(i).value() = Inner(z(i), n, i);
    za(i).derivatives() = Vector<Inner, N>::Zero(n);
    for (Index j = 0; j < n; ++j)
      za(i).derivatives()(j).derivatives() = Vector<T, N>::Zero(n);
    za(i).derivatives()(i).value() = T(1);
  }
  const Outer y = g(za);
  H.setZero();
  if (y.derivatives().size() == n)
    for (Index i = 0; i < n; ++i)
      if (y.derivatives()(i).derivatives().size() == n)
        H.row(i) = y.derivatives()(i).derivatives().transpose();
  return H;
}

/// Hessian of g at z by the four-point central second difference with steps ε^{1/4}·max(1, |z|),
/// error O(h²); exactly symmetric.
template <class G, typename T, int N>
Matrix<T, N, N> hessian_by_differences(const G& g, const Vector<T, N>& z) {
  const Index n = z.size();
  Matrix<T, N, N> H(n, n);
  const T base = second_difference_base<T>();
  Vector<T, N> h(n);
  for (Index i = 0; i < n; ++i)
    h(i) = difference_step(z(i), base);
  Vector<T, N> w = z;
  auto at = [&](Index i, T si, Index j, T sj) {
    w(i) += si * h(i);
    w(j) += sj * h(j);
    const T v = g(w);
    w(i) = z(i);
    w(j) = z(j);
    return v;
  };
  for (Index i = 0; i < n; ++i) {
    for (Index j = i; j < n; ++j) {
      T v;
      if (i == j) {
        const T g0 = g(z);
        w(i) = z(i) + T(2) * h(i);
        const T gp = g(w);
        w(i) = z(i) - T(2) * h(i);
        const T gm = g(w);
        w(i) = z(i);
        v = (gp - T(2) * g0 + gm) / (T(4) * h(i) * h(i));
      } else {
        v = (at(i, 1, j, 1) - at(i, 1, j, -1) - at(i, -1, j, 1) + at(i, -1, j, -1)) /
            (T(4) * h(i) * h(j));
      }
      H(i, j) = H(j, i) = v;
    }
  }
  return H;
}

}  // namespace detail

/// Hessian of a scalar function g(z) templated on the scalar: by nested forward-mode
/// AutoDiff, or by the four-point central second difference. The result is made exactly
/// symmetric by `symmetrize` (`ctrl/linalg/symmetric.hpp`).
template <class G, class Derived>
auto hessian(const G& g, const Eigen::MatrixBase<Derived>& z_in,
             Differentiation method = Differentiation::AutoDiff) {
  using T = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  const Vector<T, N> z = z_in;
  Matrix<T, N, N> H = method == Differentiation::AutoDiff ? detail::hessian_by_autodiff(g, z)
                                                          : detail::hessian_by_differences(g, z);
  symmetrize(H);
  return H;
}

/// Second derivatives of the dynamics contracted with a weight vector w:
/// ∇²_{(x,u)} Σ_i w_i f_i(x, u), an (Nx+Nu)-square matrix with blocks [[f_xx, f_xu], [f_ux, f_uu]].
/// With w = p_{t+1} (the cost-to-go gradient at the next state) this is the term DDP adds to
/// H_xx, H_xu and H_uu (eq. 3.49).
template <class F, class DerivedX, class DerivedU, class DerivedW>
auto weighted_hessian(const F& f, const Eigen::MatrixBase<DerivedX>& x_in,
                      const Eigen::MatrixBase<DerivedU>& u_in,
                      const Eigen::MatrixBase<DerivedW>& w_in,
                      Differentiation method = Differentiation::AutoDiff) {
  using T = typename DerivedX::Scalar;
  constexpr int Nx = DerivedX::RowsAtCompileTime;
  constexpr int Nu = DerivedU::RowsAtCompileTime;
  const Vector<T, Nx> x = x_in;
  const Vector<T, Nu> u = u_in;
  const Vector<T, Nx> w = w_in;
  constexpr int Nz = size_sum(Nx, Nu);
  const Index n = x.size();
  const Index m = u.size();
  Vector<T, Nz> z(n + m);
  z << x, u;
  auto contracted = [&](const auto& zs) {
    using S = typename std::decay_t<decltype(zs)>::Scalar;
    const Vector<S, Nx> xs = zs.head(n);
    const Vector<S, Nu> us = zs.tail(m);
    const Vector<S, Nx> fs = f(xs, us);
    S sum = S(0);
    for (Index i = 0; i < n; ++i)
      sum += S(w(i)) * fs(i);
    return sum;
  };
  return hessian(contracted, z, method);
}

/// The Hessian ∇²_{(x,u)} f_i of one component i of the dynamics.
template <class F, class DerivedX, class DerivedU>
auto component_hessian(const F& f, const Eigen::MatrixBase<DerivedX>& x,
                       const Eigen::MatrixBase<DerivedU>& u, Index i,
                       Differentiation method = Differentiation::AutoDiff) {
  using T = typename DerivedX::Scalar;
  Vector<T, DerivedX::RowsAtCompileTime> w = Vector<T, DerivedX::RowsAtCompileTime>::Zero(x.size());
  w(i) = T(1);
  return weighted_hessian(f, x, u, w, method);
}

}  // namespace ctrl
