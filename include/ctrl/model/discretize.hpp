#pragma once
/// \file
/// From continuous to discrete time: a linear pair (A, B) by forward Euler or the exact
/// zero-order hold, and a nonlinear model ẋ = f(x, u) into a map x⁺ = f_d(x, u) by Euler or RK4.

#include <cmath>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/matrix_exponential.hpp"
#include "ctrl/model/integrate.hpp"
#include "ctrl/model/linear_model.hpp"

namespace ctrl {

namespace detail {
constexpr int sum_or_dynamic(int a, int b) {
  return a == Dynamic || b == Dynamic ? Dynamic : a + b;
}

template <typename Scalar, int Nx, int Nu>
const char* check_linear_pair(const Matrix<Scalar, Nx, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                              Scalar dt) {
  if (A.rows() != A.cols() || B.rows() != A.rows()) return "A must be square and B have A's rows";
  if (!A.allFinite() || !B.allFinite()) return "A or B has a non-finite entry";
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
    constexpr int Nz = sum_or_dynamic(Nx, Nu);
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

/// Forward Euler: A_d = I + dt A, B_d = dt B. First-order accurate in dt.
/// Fails with `InvalidInput` for non-finite data, wrong dynamic sizes or dt ≤ 0.
template <class DerivedA, class DerivedB>
auto discretize_euler(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                      typename DerivedA::Scalar dt) {
  return detail::discretize_linear<false>(A, B, dt);
}

/// Exact discretization under a zero-order hold of u over each step:
/// exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]], so A_d = e^{A dt} and
/// B_d = ∫₀^dt e^{A s} ds B, by the scaling-and-squaring Padé exponential of
/// `matrix_exponential`.
/// Fails with `InvalidInput` for non-finite data, wrong dynamic sizes or dt ≤ 0, and with
/// `NumericalFailure` when the exponential overflows.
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
/// It is itself a model functor templated on the scalar, so `linearize` differentiates it.
template <class Model>
struct DiscreteModel {
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;

  Model model;
  double dt = 0.1;
  Integrator method = Integrator::RK4;

  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    return method == Integrator::Euler ? euler_step(model, x, u, T(dt))
                                       : rk4_step(model, x, u, T(dt));
  }
};

/// The discrete map of `model` with step dt (dt > 0) by the given integrator.
template <class Model>
DiscreteModel<Model> discretize(const Model& model, double dt,
                                Integrator method = Integrator::RK4) {
  return DiscreteModel<Model>{model, dt, method};
}

}  // namespace ctrl
