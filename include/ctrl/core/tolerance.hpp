#pragma once
/// \file
/// The relative tolerance of ctrl's input checks. Every check compares against the scale of its
/// own data (the largest absolute entry, or the largest absolute eigenvalue), so rescaling a
/// problem never changes a verdict.

#include <limits>

namespace ctrl {

/// Relative tolerance of the symmetry, definiteness and rank checks on input data for scalar
/// type T: 1e-10 for double and wider types, 1e-4 for float.
template <typename T>
constexpr T default_check_tolerance() {
  return std::numeric_limits<T>::epsilon() >= T(1e-10) ? T(1e-4) : T(1e-10);
}

}  // namespace ctrl
