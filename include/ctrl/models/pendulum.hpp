#pragma once
/// \file
/// Inverted pendulum of Example 3.3.1.

#include <cmath>

#include "ctrl/core/types.hpp"

namespace ctrl::models {

/// Point mass m on a massless rod of length l, torque u at the pivot:
/// m l² θ̈ = m g l sin θ + u, with θ measured from upright (Example 3.3.1).
/// State (θ, θ̇), input u.
struct Pendulum {
  static constexpr int nx = 2;  ///< state count
  static constexpr int nu = 1;  ///< input count

  /// Physical parameters; the book's values are the defaults.
  struct Params {
    double m = 1.0;   ///< mass [kg]
    double l = 1.0;   ///< rod length [m]
    double g = 9.81;  ///< gravity [m/s²]
  };

  Params params;  ///< the physical parameters

  /// The model with the default parameters.
  Pendulum() = default;
  /// The model with parameters p.
  explicit Pendulum(const Params& p) : params(p) {}

  /// ẋ = (θ̇, (g/l) sin θ + u/(m l²)).
  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    using std::sin;
    // The parameters in T's plain scalar (float for float, double for double and for AutoDiff
    // over double): a float model does no double arithmetic.
    using Real = typename Eigen::NumTraits<T>::Literal;
    const Real m(params.m), l(params.l), g(params.g);
    const T ml2 = T(m * l * l);
    Vector<T, nx> dx;
    dx(0) = x(1);
    dx(1) = T(g / l) * sin(x(0)) + u(0) / ml2;
    return dx;
  }
};

}  // namespace ctrl::models
