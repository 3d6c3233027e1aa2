#pragma once
/// \file
/// The model concept, stated once and checked at compile time.
///
/// A ctrl *model* is a functor ẋ = f(x, u) (continuous) or x⁺ = f(x, u) (discrete) with
///
/// - `static constexpr int nx` and `static constexpr int nu`, its state and input counts;
/// - a `const` call operator templated on the scalar, so that `linearize` can run it on
///   AutoDiff scalars:
///   `template <class T> Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u)
///   const;`
/// - optionally, closed-form Jacobians A = ∂f/∂x, B = ∂f/∂u (eq. 3.42), which `jacobians` then
///   uses instead of differentiating:
///   `void jacobians(const Vector<S, nx>& x, const Vector<S, nu>& u, Matrix<S, nx, nx>& A,
///   Matrix<S, nx, nu>& B) const;` for the scalar S it is used with.
///
/// ```cpp
/// struct MyModel {
///   static constexpr int nx = 4, nu = 1;
///   template <class T>
///   ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& x, const ctrl::Vector<T, 1>& u) const;
/// };
/// ```
///
/// `check_model<Model>()` states these requirements as `static_assert`s; `discretize`,
/// `DiscreteModel`, `simulate`, and `linearize`/`jacobians` of a functor that declares `nx` or
/// `nu` call it. A type that breaks the concept then fails to compile with one of these
/// messages (the first requirement it breaks):
///
/// - "a ctrl model needs static constexpr int nx (its state count)"
/// - "a ctrl model needs static constexpr int nu (its input count)"
/// - "a ctrl model needs a const operator() templated on the scalar: template <class T>
///   Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const"
/// - "a ctrl model's operator()(x, u) must return the state derivative or successor as a
///   Vector<T, nx>"
///
/// `linearize` and `jacobians` also take plain maps f(x, u) without `nx`/`nu` (a lambda, say);
/// those are not checked.

#include <type_traits>
#include <utility>

#include "ctrl/core/detection.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

namespace detail {

/// The call `f.jacobians(x, u, A, B)` filling A = ∂f/∂x and B = ∂f/∂u, a model's optional
/// closed-form member (`is_detected_v` of it says whether f has one).
template <class F, class X, class U, class A, class B>
using jacobians_call = decltype(std::declval<const F&>().jacobians(
    std::declval<const X&>(), std::declval<const U&>(), std::declval<A&>(), std::declval<B&>()));

/// True when M has an integral static member `nx`.
template <class M, class = void>
struct has_nx : std::false_type {};
/// Specialization selected when `M::nx` names an integral constant.
template <class M>
struct has_nx<M, std::void_t<decltype(M::nx)>>
    : std::is_integral<std::remove_cv_t<decltype(M::nx)>> {};

/// True when M has an integral static member `nu`.
template <class M, class = void>
struct has_nu : std::false_type {};
/// Specialization selected when `M::nu` names an integral constant.
template <class M>
struct has_nu<M, std::void_t<decltype(M::nu)>>
    : std::is_integral<std::remove_cv_t<decltype(M::nu)>> {};

/// True when `M::operator()` is a template whose first parameter is the scalar (checked by
/// naming its `double` specialization) and a const M can be called on double vectors.
template <class M, class = void>
struct has_scalar_call : std::false_type {};
/// Specialization selected when the double call is well-formed.
template <class M>
struct has_scalar_call<M, std::void_t<decltype(&M::template operator()<double>),
                                      decltype(std::declval<const M&>()(
                                          std::declval<const Vector<double, M::nx>&>(),
                                          std::declval<const Vector<double, M::nu>&>()))>>
    : std::true_type {};

/// True when the double call returns something convertible to `Vector<double, nx>`.
template <class M, bool Callable = has_scalar_call<M>::value>
struct returns_state : std::false_type {};
/// Specialization for a callable M: checks the return type.
template <class M>
struct returns_state<M, true>
    : std::is_convertible<decltype(std::declval<const M&>()(
                              std::declval<const Vector<double, M::nx>&>(),
                              std::declval<const Vector<double, M::nu>&>())),
                          Vector<double, M::nx>> {};

/// True when F declares `nx` or `nu`, i.e. claims to be a model rather than a plain map.
template <class F>
inline constexpr bool declares_model_sizes = has_nx<F>::value || has_nu<F>::value;

}  // namespace detail

/// True when Model satisfies the model concept of this header (sizes, scalar-templated call
/// returning a `Vector<T, nx>`). A query: it never fails to compile.
template <class Model>
inline constexpr bool is_model_v = [] {
  if constexpr (detail::has_nx<Model>::value && detail::has_nu<Model>::value)
    return detail::returns_state<Model>::value;
  else
    return false;
}();

/// Compile-time check of the model concept: a `static_assert` with a readable message for the
/// first requirement Model breaks (the messages are listed in this header's description).
/// Returns true so that it can sit in a `static_assert` or a constant expression itself.
template <class Model>
constexpr bool check_model() {
  constexpr bool nx_ok = detail::has_nx<Model>::value;
  constexpr bool nu_ok = detail::has_nu<Model>::value;
  static_assert(nx_ok, "a ctrl model needs static constexpr int nx (its state count)");
  static_assert(!nx_ok || nu_ok, "a ctrl model needs static constexpr int nu (its input count)");
  if constexpr (nx_ok && nu_ok) {
    constexpr bool call_ok = detail::has_scalar_call<Model>::value;
    static_assert(call_ok,
                  "a ctrl model needs a const operator() templated on the scalar: template "
                  "<class T> Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, "
                  "nu>& u) const");
    static_assert(!call_ok || detail::returns_state<Model>::value,
                  "a ctrl model's operator()(x, u) must return the state derivative or "
                  "successor as a Vector<T, nx>");
  }
  return true;
}

namespace detail {
/// `check_model<F>()` when F declares `nx` or `nu`; nothing for a plain map f(x, u).
template <class F>
constexpr bool check_if_model() {
  if constexpr (declares_model_sizes<F>) return check_model<F>();
  return true;
}
}  // namespace detail

}  // namespace ctrl
