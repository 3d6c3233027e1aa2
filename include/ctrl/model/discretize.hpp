#pragma once
/// \file
/// From continuous to discrete time: a linear pair (A, B) by forward Euler or the exact
/// zero-order hold, and a nonlinear model ẋ = f(x, u) into a map x⁺ = f_d(x, u) by Euler or RK4.

#include <cmath>
#include <type_traits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/matrix_exponential.hpp"
#include "ctrl/model/integrate.hpp"
#include "ctrl/model/linear_model.hpp"
#include "ctrl/model/model.hpp"

namespace ctrl {

namespace detail {
/// The message naming the wrong argument of a linear pair (A, B) with step dt, or null.
template <typename Scalar, int Nx, int Nu>
const char* check_linear_pair(const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                              Scalar dt) {
  if (A.rows() != A.cols()) return "A must be square (nx rows and nx columns)";
  if (B.rows() != A.rows()) return "B must have nx rows, as many as A";
  if (!A.allFinite()) return "A has a non-finite entry";
  if (!B.allFinite()) return "B has a non-finite entry";
  if (!(dt > Scalar(0)) || !std::isfinite(dt)) return "dt must be positive and finite";
  return nullptr;
}

/// Euler or exact zero-order-hold discretization of (A, B); see the two public functions.
template <bool Exact, class DerivedA, class DerivedB>
auto discretize_linear(const Eigen::MatrixBase<DerivedA>& A_in,
                       const Eigen::MatrixBase<DerivedB>& B_in, typename DerivedA::Scalar dt) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime;
  constexpr int Nu = DerivedB::ColsAtCompileTime;
  using Discrete = LinearModel<Scalar, Nx, Nu>;
  const Matrix<Scalar, Nx, Nx> A = A_in;
  const Matrix<Scalar, Nx, Nu> B = B_in;
  if (const char* error = check_linear_pair(A, B, dt))
    return Result<Discrete>(Status::InvalidInput, error);
  const Index n = A.rows();
  const Index m = B.cols();
  Discrete d;
  if constexpr (Exact) {
    constexpr int Nz = size_sum(Nx, Nu);
    Matrix<Scalar, Nz, Nz> M = Matrix<Scalar, Nz, Nz>::Zero(n + m, n + m);
    M.topLeftCorner(n, n) = A * dt;
    M.topRightCorner(n, m) = B * dt;
    const Result<Matrix<Scalar, Nz, Nz>> E = matrix_exponential(M);
    if (!E.ok())
      return Result<Discrete>(Status::NumericalFailure, "the matrix exponential overflowed");
    d.A = E->topLeftCorner(n, n);
    d.B = E->topRightCorner(n, m);
  } else {
    d.A = Matrix<Scalar, Nx, Nx>::Identity(n, n) + dt * A;
    d.B = dt * B;
  }
  return Result<Discrete>(d);
}
}  // namespace detail

/// Forward Euler: A_d = I + dt A, B_d = dt B (eq. 3.62). First-order accurate in dt.
/// Fails with `InvalidInput`, naming the argument, when A is not square, B has not A's rows,
/// A or B has a non-finite entry, or dt is not positive and finite.
template <class DerivedA, class DerivedB>
auto discretize_euler(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                      typename DerivedA::Scalar dt) {
  return detail::discretize_linear<false>(A, B, dt);
}

/// Exact discretization under a zero-order hold of u over each step:
/// exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]], so A_d = e^{A dt} and
/// B_d = ∫₀^dt e^{A s} ds B, by the scaling-and-squaring Padé exponential of
/// `matrix_exponential`.
/// Fails with `InvalidInput`, naming the argument, when A is not square, B has not A's rows,
/// A or B has a non-finite entry, or dt is not positive and finite; with `NumericalFailure`
/// when the exponential overflows.
template <class DerivedA, class DerivedB>
auto discretize_zoh(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                    typename DerivedA::Scalar dt) {
  return detail::discretize_linear<true>(A, B, dt);
}

/// How `DiscreteModel` integrates over one step.
enum class Integrator {
  Euler,  ///< x⁺ = x + dt f(x, u), as in exercises 2 and 3 (eq. 3.62)
  RK4     ///< one classical Runge–Kutta step
};

/// The discrete-time map x⁺ = f_d(x, u) of a continuous model over a step dt with u held.
/// It is itself a model (`ctrl/model/model.hpp`) templated on the scalar, so `linearize`
/// differentiates it. Scalar is the type of the step; the map runs in the scalar of its
/// arguments. Precondition: dt > 0 and finite.
template <class Model, typename Scalar = double>
struct DiscreteModel {
  static_assert(check_model<Model>());
  static_assert(std::is_floating_point_v<Scalar>,
                "the step dt of a DiscreteModel must be a "
                "floating-point scalar (seconds)");

  static constexpr int nx = Model::nx;  ///< state count of the model
  static constexpr int nu = Model::nu;  ///< input count of the model

  Model model;                          ///< the continuous model ẋ = f(x, u)
  Scalar dt = Scalar(0.1);              ///< step [s]
  Integrator method = Integrator::RK4;  ///< integrator of one step

  /// x⁺ = x + dt f(x, u) (Euler) or one RK4 step of f from x over dt.
  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    return method == Integrator::Euler ? euler_step(model, x, u, T(dt))
                                       : rk4_step(model, x, u, T(dt));
  }
};

/// The discrete map of `model` with step dt by the given integrator; its step has the type of
/// dt (double or float). Model must satisfy the model concept (`check_model`, a compile-time
/// check). Precondition: dt > 0 and finite (a step that is not gives non-finite or
/// meaningless successors; `discretize_euler` and `discretize_zoh` check it for linear pairs).
template <class Model, typename Scalar>
DiscreteModel<Model, Scalar> discretize(const Model& model, Scalar dt,
                                        Integrator method = Integrator::RK4) {
  static_assert(check_model<Model>());
  return DiscreteModel<Model, Scalar>{model, dt, method};
}

}  // namespace ctrl
