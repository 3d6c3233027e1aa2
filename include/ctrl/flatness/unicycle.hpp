#pragma once
/// \file
/// The dynamically extended unicycle (Example 3.1.2) as a flat system: flat outputs (x, y),
/// order 2, z̈ = J(θ, v) u (eq. 3.6), and the PD tracking law of eq. 3.7 on it.

#include <cmath>

#include "ctrl/core/types.hpp"
#include "ctrl/flatness/flat_system.hpp"

namespace ctrl {

/// Flat map of `ctrl::models::Unicycle` (state (x, y, v, θ), input (a, ω)), for `FlatTracker`:
///
///     flat outputs   z = (x, y),  ż = (v cos θ, v sin θ)
///     state β        v = √(ẋ² + ẏ²),  θ = atan2(ẏ, ẋ)
///     input          z̈ = J(θ, v) (a, ω),  J = [[cos θ, −v sin θ], [sin θ, v cos θ]]   (eq. 3.6)
///                    a = cos θ w₁ + sin θ w₂,  ω = (−sin θ w₁ + cos θ w₂) / v
///
/// det J = v, so J is singular at v = 0. Guard: when |v| < min_speed, ω is computed with v
/// replaced by ±min_speed (the sign of v, + at 0) and the result is flagged `guarded`; a stays
/// exact. The controller therefore never divides by zero, and the ω it commands near standstill
/// is large but finite (an input limit on ω, as exercise 5's |ω| ≤ 1, bounds it). At ż = 0 the
/// heading of β is undefined and `state` returns θ = atan2(0, 0) = 0 (and v = 0).
struct UnicycleFlatness {
  static constexpr int nx = 4;     ///< state (x, y, v, θ)
  static constexpr int nu = 2;     ///< input (a, ω)
  static constexpr int nz = 2;     ///< flat outputs (x, y)
  static constexpr int order = 2;  ///< the flat outputs' chain: z̈ = w

  /// Below this |v| the input map is guarded (see the type's comment). Must be positive.
  double min_speed = 1e-2;

  /// z and ż from the state, as the columns of a 2 × 2 matrix.
  template <class T>
  Matrix<T, nz, order> flat_outputs(const Vector<T, nx>& s) const {
    using std::cos;
    using std::sin;
    Matrix<T, nz, order> z;
    z(0, 0) = s(0);
    z(1, 0) = s(1);
    z(0, 1) = s(2) * cos(s(3));
    z(1, 1) = s(2) * sin(s(3));
    return z;
  }

  /// The state (x, y, v, θ) from z and ż, with v ≥ 0 and θ ∈ (−π, π].
  template <class T>
  Vector<T, nx> state(const Matrix<T, nz, order>& z) const {
    using std::atan2;
    using std::sqrt;
    Vector<T, nx> s;
    s(0) = z(0, 0);
    s(1) = z(1, 0);
    s(2) = sqrt(z(0, 1) * z(0, 1) + z(1, 1) * z(1, 1));
    s(3) = atan2(z(1, 1), z(0, 1));
    return s;
  }

  /// The Jacobian J(θ, v) of eq. 3.6 at state s: z̈ = J u.
  template <class T>
  SquareMatrix<T, 2> jacobian(const Vector<T, nx>& s) const {
    using std::cos;
    using std::sin;
    SquareMatrix<T, 2> j;
    j << cos(s(3)), -s(2) * sin(s(3)), sin(s(3)), s(2) * cos(s(3));
    return j;
  }

  /// (a, ω) = J⁻¹(θ, v) w, guarded near v = 0 as described above.
  template <class T>
  FlatInput<T, nu> input(const Vector<T, nx>& s, const Vector<T, nz>& w) const {
    using std::abs;
    using std::cos;
    using std::sin;
    FlatInput<T, nu> in;
    const T c = cos(s(3)), sn = sin(s(3));
    T v = s(2);
    if (abs(v) < T(min_speed)) {
      v = v < T(0) ? T(-min_speed) : T(min_speed);
      in.guarded = true;
    }
    in.u(0) = c * w(0) + sn * w(1);
    in.u(1) = (-sn * w(0) + c * w(1)) / v;
    return in;
  }
};

/// Gains of eq. 3.7 in the layout of `FlatTracker::GainMatrix`: [[kpx, kdx], [kpy, kdy]], in
/// the tracker's scalar (`unicycle_tracking_gains<float>(…)` for a `FlatTracker<float, …>`;
/// double when not named).
template <typename Scalar = double>
Matrix<Scalar, 2, 2> unicycle_tracking_gains(typename detail::NonDeduced<Scalar>::type kpx,
                                             typename detail::NonDeduced<Scalar>::type kdx,
                                             typename detail::NonDeduced<Scalar>::type kpy,
                                             typename detail::NonDeduced<Scalar>::type kdy) {
  Matrix<Scalar, 2, 2> k;
  k << kpx, kdx, kpy, kdy;
  return k;
}

}  // namespace ctrl
