#pragma once
/// \file
/// Double integrator of Example 3.1.1 and Algorithm 3.2.1.

#include "ctrl/core/types.hpp"

namespace ctrl::models {

/// ẍ = u: state (x, ẋ), input u.
struct DoubleIntegrator {
  static constexpr int nx = 2;
  static constexpr int nu = 1;

  /// The model has no physical parameters; the struct keeps the shape shared by all models.
  struct Params {};

  Params params;

  DoubleIntegrator() = default;
  explicit DoubleIntegrator(const Params& p) : params(p) {}

  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& x, const Vector<T, nu>& u) const {
    Vector<T, nx> dx;
    dx(0) = x(1);
    dx(1) = u(0);
    return dx;
  }
};

}  // namespace ctrl::models
