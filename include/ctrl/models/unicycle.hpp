#pragma once
/// \file
/// Dynamically extended unicycle of Example 3.1.2.

#include <cmath>

#include "ctrl/core/types.hpp"

namespace ctrl::models {

/// ẋ = v cos θ, ẏ = v sin θ, v̇ = a, θ̇ = ω (Example 3.1.2). State (x, y, v, θ), input (a, ω).
struct Unicycle {
  static constexpr int nx = 4;  ///< state count
  static constexpr int nu = 2;  ///< input count

  /// The model has no physical parameters; the struct keeps the shape shared by all models.
  struct Params {};

  Params params;  ///< the physical parameters

  /// The model with the default parameters.
  Unicycle() = default;
  /// The model with parameters p.
  explicit Unicycle(const Params& p) : params(p) {}

  /// The state derivative ẋ = f(x, u) of the equations above (Example 3.1.2), for any scalar T
  /// (double, float, AutoDiff). Cannot fail; non-finite inputs give non-finite derivatives.
  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    using std::cos;
    using std::sin;
    Vector<T, nx> dx;
    dx(0) = x(2) * cos(x(3));
    dx(1) = x(2) * sin(x(3));
    dx(2) = u(0);
    dx(3) = u(1);
    return dx;
  }
};

}  // namespace ctrl::models
