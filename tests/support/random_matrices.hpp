#pragma once
// Random fixed-size test matrices: Gaussian entries, and symmetric positive definite weights.

#include <random>

#include "ctrl/core/types.hpp"

namespace ctrl_test {

template <int R, int C>
using Mat = ctrl::Matrix<double, R, C>;

/// Entries drawn from N(0, scale²).
template <int R, int C>
Mat<R, C> random_matrix(std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  Mat<R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j)
      m(i, j) = normal(rng);
  return m;
}

/// L Lᵀ / N + shift · I with L Gaussian: symmetric, with eigenvalues at least shift.
template <int N>
Mat<N, N> random_spd(std::mt19937& rng, double shift) {
  const Mat<N, N> L = random_matrix<N, N>(rng);
  return L * L.transpose() / double(N) + shift * Mat<N, N>::Identity();
}

}  // namespace ctrl_test
