#pragma once
// Random fixed-size test matrices: Gaussian entries, orthogonal matrices, and symmetric positive
// definite weights.

#include <cmath>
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

/// A random orthogonal matrix: the product of 4·N² plane rotations by uniform angles (orthogonal
/// to rounding, and built without any decomposition, so that tests of the decompositions do not
/// depend on one).
template <int N>
Mat<N, N> random_orthogonal(std::mt19937& rng) {
  std::uniform_int_distribution<int> index(0, N - 1);
  std::uniform_real_distribution<double> angle(0.0, 2 * std::acos(-1.0));
  Mat<N, N> U = Mat<N, N>::Identity();
  for (int r = 0; r < 4 * N * N && N > 1; ++r) {
    const int i = index(rng);
    int j = index(rng);
    if (j == i) j = (i + 1) % N;
    const double theta = angle(rng);
    const double c = std::cos(theta), s = std::sin(theta);
    for (int k = 0; k < N; ++k) {
      const double a = U(i, k), b = U(j, k);
      U(i, k) = c * a - s * b;
      U(j, k) = s * a + c * b;
    }
  }
  return U;
}

}  // namespace ctrl_test
