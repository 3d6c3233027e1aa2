#pragma once
/// \file
/// The constraint concept of the constrained trajectory optimizer
/// (`ctrl/ilqr/constrained_ilqr.hpp`) and the evaluation of constraints and their Jacobians.
///
/// A constraint set for a problem with Nx states and Nu inputs is a functor with up to four
/// members templated on the scalar, one for each kind of constraint it has (a kind whose count
/// is 0 needs no member):
///
/// ```cpp
/// struct MyConstraints {
///   // Ni stage inequalities c_t(x, u) ≤ 0, t = 0..N−1
///   template <class T>
///   ctrl::Vector<T, Ni> inequality(ctrl::Index t, const ctrl::Vector<T, Nx>& x,
///                                  const ctrl::Vector<T, Nu>& u) const;
///   // Ne stage equalities c_t(x, u) = 0
///   template <class T>
///   ctrl::Vector<T, Ne> equality(ctrl::Index t, const ctrl::Vector<T, Nx>& x,
///                                const ctrl::Vector<T, Nu>& u) const;
///   // Nti terminal inequalities c_N(x) ≤ 0 and Nte terminal equalities c_N(x) = 0
///   template <class T>
///   ctrl::Vector<T, Nti> terminal_inequality(const ctrl::Vector<T, Nx>& x) const;
///   template <class T>
///   ctrl::Vector<T, Nte> terminal_equality(const ctrl::Vector<T, Nx>& x) const;
/// };
/// ```
///
/// Their Jacobians come from Eigen's forward-mode AutoDiff (fixed-size derivative vectors, so
/// nothing allocates) unless the functor has the matching closed-form member, which is then
/// used instead, as a model's `jacobians` member is (`ctrl/model/jacobians.hpp`):
///
/// ```cpp
///   void inequality_jacobians(Index t, const Vector<S, Nx>& x, const Vector<S, Nu>& u,
///                             Matrix<S, Ni, Nx>& Cx, Matrix<S, Ni, Nu>& Cu) const;
///   void equality_jacobians(Index t, const Vector<S, Nx>& x, const Vector<S, Nu>& u,
///                           Matrix<S, Ne, Nx>& Cx, Matrix<S, Ne, Nu>& Cu) const;
///   void terminal_inequality_jacobian(const Vector<S, Nx>& x, Matrix<S, Nti, Nx>& Cx) const;
///   void terminal_equality_jacobian(const Vector<S, Nx>& x, Matrix<S, Nte, Nx>& Cx) const;
/// ```
///
/// for the scalar S of the solver. A missing value member for a nonzero count is a compile
/// error with a message naming it. Box limits on u are not constraints of this kind: they stay
/// the solver's box bounds (`ConstrainedIlqr::set_input_bounds`).

#include <type_traits>
#include <utility>

#include "ctrl/core/detection.hpp"
#include "ctrl/core/types.hpp"

// AutoDiff needs Eigen/Core first (it does not include it); types.hpp above brings it.
#include <unsupported/Eigen/AutoDiff>

namespace ctrl {

/// The kinds of constraint a constraint set may have (see the file comment).
enum class ConstraintKind {
  Inequality,          ///< stage inequalities c_t(x, u) ≤ 0
  Equality,            ///< stage equalities c_t(x, u) = 0
  TerminalInequality,  ///< terminal inequalities c_N(x) ≤ 0
  TerminalEquality     ///< terminal equalities c_N(x) = 0
};

/// A constraint set with no constraints: `ConstrainedIlqr` with it solves exactly the problem of
/// `Ilqr`, with the same result.
struct NoConstraints {};

namespace detail {

/// The calls a constraint set may offer (`detected_t` of one is void when the member is missing).
template <class C, class X, class U>
using inequality_call = decltype(std::declval<const C&>().inequality(
    Index{}, std::declval<const X&>(), std::declval<const U&>()));
template <class C, class X, class U>
using equality_call = decltype(std::declval<const C&>().equality(Index{}, std::declval<const X&>(),
                                                                 std::declval<const U&>()));
template <class C, class X>
using terminal_inequality_call =
    decltype(std::declval<const C&>().terminal_inequality(std::declval<const X&>()));
template <class C, class X>
using terminal_equality_call =
    decltype(std::declval<const C&>().terminal_equality(std::declval<const X&>()));

/// The closed-form Jacobian members of each kind.
template <class C, class X, class U, class Jx, class Ju>
using inequality_jacobians_call = decltype(std::declval<const C&>().inequality_jacobians(
    Index{}, std::declval<const X&>(), std::declval<const U&>(), std::declval<Jx&>(),
    std::declval<Ju&>()));
template <class C, class X, class U, class Jx, class Ju>
using equality_jacobians_call = decltype(std::declval<const C&>().equality_jacobians(
    Index{}, std::declval<const X&>(), std::declval<const U&>(), std::declval<Jx&>(),
    std::declval<Ju&>()));
template <class C, class X, class Jx>
using terminal_inequality_jacobian_call =
    decltype(std::declval<const C&>().terminal_inequality_jacobian(std::declval<const X&>(),
                                                                   std::declval<Jx&>()));
template <class C, class X, class Jx>
using terminal_equality_jacobian_call =
    decltype(std::declval<const C&>().terminal_equality_jacobian(std::declval<const X&>(),
                                                                 std::declval<Jx&>()));

/// Compile-time check that C has a value member of each kind whose count is nonzero, returning
/// a Vector<Scalar, count>; each broken requirement is a `static_assert` naming the member.
template <class C, typename Scalar, int Nx, int Nu, int Ni, int Ne, int Nti, int Nte>
constexpr bool check_constraints() {
  using X = Vector<Scalar, Nx>;
  using U = Vector<Scalar, Nu>;
  using I = detected_t<inequality_call, C, X, U>;
  using E = detected_t<equality_call, C, X, U>;
  using TI = detected_t<terminal_inequality_call, C, X>;
  using TE = detected_t<terminal_equality_call, C, X>;
  static_assert(Ni == 0 || std::is_convertible_v<I, Vector<Scalar, Ni>>,
                "constraints with Ni > 0 need a const member template <class T> Vector<T, Ni> "
                "inequality(Index t, const Vector<T, Nx>& x, const Vector<T, Nu>& u)");
  static_assert(Ne == 0 || std::is_convertible_v<E, Vector<Scalar, Ne>>,
                "constraints with Ne > 0 need a const member template <class T> Vector<T, Ne> "
                "equality(Index t, const Vector<T, Nx>& x, const Vector<T, Nu>& u)");
  static_assert(Nti == 0 || std::is_convertible_v<TI, Vector<Scalar, Nti>>,
                "constraints with Nti > 0 need a const member template <class T> Vector<T, Nti> "
                "terminal_inequality(const Vector<T, Nx>& x)");
  static_assert(Nte == 0 || std::is_convertible_v<TE, Vector<Scalar, Nte>>,
                "constraints with Nte > 0 need a const member template <class T> Vector<T, Nte> "
                "terminal_equality(const Vector<T, Nx>& x)");
  return true;
}

/// Calls the value member of `Kind` on scalars of the arguments' type.
template <ConstraintKind Kind, class C, class X, class U>
auto stage_constraint_value(const C& c, Index t, const X& x, const U& u) {
  if constexpr (Kind == ConstraintKind::Inequality)
    return c.inequality(t, x, u);
  else
    return c.equality(t, x, u);
}
template <ConstraintKind Kind, class C, class X>
auto terminal_constraint_value(const C& c, const X& x) {
  if constexpr (Kind == ConstraintKind::TerminalInequality)
    return c.terminal_inequality(x);
  else
    return c.terminal_equality(x);
}

}  // namespace detail

/// The value c = c_t(x, u) of the stage constraints of `Kind` (`Inequality` or `Equality`) and
/// their Jacobians Cx = ∂c/∂x, Cu = ∂c/∂u: from the constraint set's closed-form member when it
/// has one, by forward-mode AutoDiff otherwise. With fixed sizes nothing allocates. Cannot fail:
/// non-finite arguments or values give non-finite results, which the caller rejects.
template <ConstraintKind Kind, class C, typename Scalar, int Nx, int Nu, int Nc>
void stage_constraint_jacobians(const C& constraints, Index t, const Vector<Scalar, Nx>& x,
                                const Vector<Scalar, Nu>& u, Vector<Scalar, Nc>& c,
                                Matrix<Scalar, Nc, Nx>& Cx, Matrix<Scalar, Nc, Nu>& Cu) {
  static_assert(Kind == ConstraintKind::Inequality || Kind == ConstraintKind::Equality);
  using X = Vector<Scalar, Nx>;
  using U = Vector<Scalar, Nu>;
  using Jx = Matrix<Scalar, Nc, Nx>;
  using Ju = Matrix<Scalar, Nc, Nu>;
  constexpr bool closed_form =
      Kind == ConstraintKind::Inequality
          ? is_detected_v<detail::inequality_jacobians_call, C, X, U, Jx, Ju>
          : is_detected_v<detail::equality_jacobians_call, C, X, U, Jx, Ju>;
  if constexpr (closed_form) {
    c = detail::stage_constraint_value<Kind>(constraints, t, x, u);
    if constexpr (Kind == ConstraintKind::Inequality)
      constraints.inequality_jacobians(t, x, u, Cx, Cu);
    else
      constraints.equality_jacobians(t, x, u, Cx, Cu);
  } else {
    constexpr int Nz = Nx + Nu;
    using Ad = Eigen::AutoDiffScalar<Vector<Scalar, Nz>>;
    Vector<Ad, Nx> xa;
    Vector<Ad, Nu> ua;
    for (Index i = 0; i < Nx; ++i)
      xa(i) = Ad(x(i), Nz, i);
    for (Index j = 0; j < Nu; ++j)
      ua(j) = Ad(u(j), Nz, Nx + j);
    const Vector<Ad, Nc> y = detail::stage_constraint_value<Kind>(constraints, t, xa, ua);
    for (Index i = 0; i < Nc; ++i) {
      c(i) = y(i).value();
      Cx.row(i) = y(i).derivatives().template head<Nx>().transpose();
      Cu.row(i) = y(i).derivatives().template tail<Nu>().transpose();
    }
  }
}

/// The value c = c_N(x) of the terminal constraints of `Kind` (`TerminalInequality` or
/// `TerminalEquality`) and their Jacobian Cx = ∂c/∂x, as `stage_constraint_jacobians` does for
/// stages.
template <ConstraintKind Kind, class C, typename Scalar, int Nx, int Nc>
void terminal_constraint_jacobian(const C& constraints, const Vector<Scalar, Nx>& x,
                                  Vector<Scalar, Nc>& c, Matrix<Scalar, Nc, Nx>& Cx) {
  static_assert(Kind == ConstraintKind::TerminalInequality ||
                Kind == ConstraintKind::TerminalEquality);
  using X = Vector<Scalar, Nx>;
  using Jx = Matrix<Scalar, Nc, Nx>;
  constexpr bool closed_form =
      Kind == ConstraintKind::TerminalInequality
          ? is_detected_v<detail::terminal_inequality_jacobian_call, C, X, Jx>
          : is_detected_v<detail::terminal_equality_jacobian_call, C, X, Jx>;
  if constexpr (closed_form) {
    c = detail::terminal_constraint_value<Kind>(constraints, x);
    if constexpr (Kind == ConstraintKind::TerminalInequality)
      constraints.terminal_inequality_jacobian(x, Cx);
    else
      constraints.terminal_equality_jacobian(x, Cx);
  } else {
    using Ad = Eigen::AutoDiffScalar<Vector<Scalar, Nx>>;
    Vector<Ad, Nx> xa;
    for (Index i = 0; i < Nx; ++i)
      xa(i) = Ad(x(i), Nx, i);
    const Vector<Ad, Nc> y = detail::terminal_constraint_value<Kind>(constraints, xa);
    for (Index i = 0; i < Nc; ++i) {
      c(i) = y(i).value();
      Cx.row(i) = y(i).derivatives().transpose();
    }
  }
}

}  // namespace ctrl
