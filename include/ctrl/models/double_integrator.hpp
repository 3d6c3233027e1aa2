#pragma once
/// \file
/// Double integrator of Example 3.1.1 and Algorithm 3.2.1.

#include "ctrl/core/types.hpp"

namespace ctrl::models {

/// ẍ = u: state (x, ẋ), input u.
struct DoubleIntegrator {
  static constexpr int nx = 2;  ///< state count
  static constexpr int nu = 1;  ///< input count

  /// The model has no physical parameters; the struct keeps the shape shared by all models.
  struct Params {};

  Params params;  ///< the physical parameters

  /// The model with the default parameters.
  DoubleIntegrator() = default;
  /// The model with parameters p.
  explicit DoubleIntegrator(const Params& p) : params(p) {}

  /// The state derivative ẋ = f(x, u) of the equations above (Example 3.1.1), for any scalar T
  /// (double, float, AutoDiff). Cannot fail; non-finite inputs give non-finite derivatives.
  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    Vector<T, nx> dx;
    dx(0) = x(1);
    dx(1) = u(0);
    return dx;
  }
};

}  // namespace ctrl::models
