#pragma once
/// \file
/// Compile-time detection of optional members: `detected_t<Op, Args...>` is `Op<Args...>` when
/// that type is well-formed and void otherwise, and `is_detected_v<Op, Args...>` says which. Op
/// is an alias template naming the expression to test, e.g. the call `c.inequality(t, x, u)`,
/// so each optional member a concept allows (closed-form Jacobians, constraint kinds) is one
/// alias instead of a pair of trait specializations.

#include <type_traits>

namespace ctrl {

namespace detail {
/// The primary template: Op<Args...> is ill-formed.
template <class Void, template <class...> class Op, class... Args>
struct detector {
  using type = void;
  static constexpr bool value = false;
};
/// Selected when Op<Args...> is well-formed.
template <template <class...> class Op, class... Args>
struct detector<std::void_t<Op<Args...>>, Op, Args...> {
  using type = Op<Args...>;
  static constexpr bool value = true;
};
}  // namespace detail

/// Op<Args...> when it is well-formed, otherwise void.
template <template <class...> class Op, class... Args>
using detected_t = typename detail::detector<void, Op, Args...>::type;

/// Whether Op<Args...> is well-formed.
template <template <class...> class Op, class... Args>
inline constexpr bool is_detected_v = detail::detector<void, Op, Args...>::value;

}  // namespace ctrl
