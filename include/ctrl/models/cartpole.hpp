#pragma once
/// \file
/// Cart-pole of exercises 2 and 3.

#include <cmath>

#include "ctrl/core/types.hpp"

namespace ctrl::models {

/// A cart of mass mc on a rail with a pendulum of point mass mp on a rod of length l; a force u
/// pushes the cart along +x. State s = (x, θ, ẋ, θ̇) with θ = 0 hanging straight down and θ = π
/// upright (exercise 2):
///
///     ẍ = (mp sin θ (l θ̇² + g cos θ) + u) / (mc + mp sin² θ)
///     θ̈ = −((mc + mp) g sin θ + mp l θ̇² sin θ cos θ + u cos θ) / (l (mc + mp sin² θ))
struct CartPole {
  static constexpr int nx = 4;  ///< state count
  static constexpr int nu = 1;  ///< input count

  /// Physical parameters in the order (mp, mc, l, g); the exercise's values are the defaults.
  struct Params {
    double mp = 2.0;   ///< pendulum mass [kg]
    double mc = 10.0;  ///< cart mass [kg]
    double l = 1.0;    ///< pendulum length [m]
    double g = 9.81;   ///< gravity [m/s²]
  };

  Params params;  ///< the physical parameters

  /// The model with the default parameters.
  CartPole() = default;
  /// The model with parameters p.
  explicit CartPole(const Params& p) : params(p) {}

  /// The state derivative ẋ = f(x, u) of the equations above (exercise 2), for any scalar T
  /// (double, float, AutoDiff). Cannot fail; non-finite inputs give non-finite derivatives.
  template <class T>
  Vector<T, nx> operator()(const Vector<T, nx>& s, const Vector<T, nu>& u) const {
    using std::cos;
    using std::sin;
    const T mp(params.mp), mc(params.mc), l(params.l), g(params.g);
    const T st = sin(s(1));
    const T ct = cos(s(1));
    // One operation per named value, in the order of the expressions
    //   ds(2) = (mp st (l w² + g cos θ) + u) / den,  den = mc + mp st st,
    //   ds(3) = −((mc + mp) g st + mp l w² st cos θ + u cos θ) / (l den):
    // for AutoDiff each line is then one plain derivative vector, where the nested expressions
    // instantiate a distinct expression type per subterm (about a third of the compile time
    // of linearizing this model). For double and float the arithmetic is the same.
    const T w2 = s(3) * s(3);
    const T mp_st = mp * st;
    const T den = mc + mp_st * st;
    const T lw2 = l * w2;
    const T gct = g * ct;
    const T swing = lw2 + gct;
    const T push = mp_st * swing;
    const T force = push + u(0);
    const T weight = mc + mp;
    const T gravity = weight * g;
    const T gravity_st = gravity * st;
    const T ml = mp * l;
    const T mlw2 = ml * w2;
    const T mlw2_st = mlw2 * st;
    const T centripetal = mlw2_st * ct;
    const T uct = u(0) * ct;
    const T torque = gravity_st + centripetal;
    const T total = torque + uct;
    const T lden = l * den;
    Vector<T, nx> ds;
    ds(0) = s(2);
    ds(1) = s(3);
    ds(2) = force / den;
    ds(3) = -total / lden;
    return ds;
  }
};

}  // namespace ctrl::models
