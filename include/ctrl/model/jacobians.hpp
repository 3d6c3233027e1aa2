#pragma once
/// \file
/// The Jacobians A = ∂f/∂x, B = ∂f/∂u of a model or discrete map f: its own closed-form
/// `jacobians` member when it has one, otherwise `linearize` (AutoDiff or central differences).
/// Closed-form derivatives are cheaper to run and to compile than AutoDiff.

#include <type_traits>
#include <utility>

#include "ctrl/core/types.hpp"
#include "ctrl/model/linearize.hpp"

namespace ctrl {

namespace detail {
/// True when f has a member `f.jacobians(x, u, A, B)` filling A = ∂f/∂x and B = ∂f/∂u.
template <class F, class X, class U, class A, class B, class = void>
struct has_jacobians : std::false_type {};
template <class F, class X, class U, class A, class B>
struct has_jacobians<F, X, U, A, B,
                     std::void_t<decltype(std::declval<const F&>().jacobians(
                         std::declval<const X&>(), std::declval<const U&>(), std::declval<A&>(),
                         std::declval<B&>()))>> : std::true_type {};
}  // namespace detail

/// A = ∂f/∂x and B = ∂f/∂u at (x, u) (eq. 3.42): f's closed-form `jacobians` when it has one,
/// otherwise `linearize(f, x, u, method)`. Allocates nothing with fixed sizes.
template <class F, typename Scalar, int Nx, int Nu>
void jacobians(const F& f, const Vector<Scalar, Nx>& x, const Vector<Scalar, Nu>& u,
               Differentiation method, Matrix<Scalar, Nx, Nx>& A, Matrix<Scalar, Nx, Nu>& B) {
  if constexpr (detail::has_jacobians<F, Vector<Scalar, Nx>, Vector<Scalar, Nu>,
                                      Matrix<Scalar, Nx, Nx>, Matrix<Scalar, Nx, Nu>>::value) {
    (void)method;
    f.jacobians(x, u, A, B);
  } else {
    const LinearModel<Scalar, Nx, Nu> J = linearize(f, x, u, method);
    A = J.A;
    B = J.B;
  }
}

}  // namespace ctrl
