// The rank test of the PBH checks: full column rank by column-pivoted Householder QR, for real
// and complex matrices of known rank (products of random factors) and of known singular values
// (U Σ Vᵀ with U, V orthogonal), against the relative tolerance.
#include <catch2/catch.hpp>
#include <complex>
#include <random>

#include "ctrl/linalg/column_rank.hpp"
#include "support/random_matrices.hpp"

namespace {

using Complex = std::complex<double>;

template <typename T>
bool full_rank(Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> a, double tol) {
  Eigen::VectorXd norms(a.cols());
  return ctrl::has_full_column_rank<T, double>(ctrl::MatrixMap<T>(a.data(), a.rows(), a.cols()),
                                               ctrl::VectorMap<double>(norms.data(), norms.size()),
                                               tol);
}

}  // namespace

TEST_CASE("full column rank of real matrices of known rank", "[linalg]") {
  std::mt19937 rng(4);
  const double tol = 1e-10;
  for (int trial = 0; trial < 10; ++trial) {
    const auto F = ctrl_test::random_matrix<7, 5>(rng);
    CHECK(full_rank(Eigen::MatrixXd(F), tol));
    // Rank 4 < 5: a product through a 4-dimensional space.
    const Eigen::MatrixXd G =
        ctrl_test::random_matrix<7, 4>(rng) * ctrl_test::random_matrix<4, 5>(rng);
    CHECK_FALSE(full_rank(G, tol));
  }
  CHECK_FALSE(full_rank(Eigen::MatrixXd(Eigen::MatrixXd::Zero(4, 3)), tol));
  CHECK_FALSE(full_rank(Eigen::MatrixXd(Eigen::MatrixXd::Ones(2, 3)), tol));  // wide
  // Singular values 1, 10⁻⁹ and 10⁻¹¹: full rank at tolerance 10⁻¹⁰ only without the last.
  const auto U = ctrl_test::random_orthogonal<5>(rng);
  const auto V = ctrl_test::random_orthogonal<3>(rng);
  Eigen::Matrix<double, 5, 3> S = Eigen::Matrix<double, 5, 3>::Zero();
  S(0, 0) = 1;
  S(1, 1) = 1e-9;
  S(2, 2) = 1e-6;
  CHECK(full_rank(Eigen::MatrixXd(U * S * V.transpose()), tol));
  S(1, 1) = 1e-11;
  CHECK_FALSE(full_rank(Eigen::MatrixXd(U * S * V.transpose()), tol));
}

TEST_CASE("full column rank of complex matrices, whatever the column scaling", "[linalg]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const auto random_complex = [&](int r, int c) {
    Eigen::MatrixXcd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i)
        m(i, j) = Complex(normal(rng), normal(rng));
    return m;
  };
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::MatrixXcd full = random_complex(6, 4);
    CHECK(full_rank(full, 1e-10));
    // A complex rank deficiency that no real rearrangement shows: column 3 = i·column 0 +
    // (1 − 2i)·column 1.
    Eigen::MatrixXcd deficient = full;
    deficient.col(3) = Complex(0, 1) * full.col(0) + Complex(1, -2) * full.col(1);
    CHECK_FALSE(full_rank(deficient, 1e-10));
    // Column scaling changes neither rank.
    full.col(2) *= 1e6;
    CHECK(full_rank(full, 1e-10));
  }
}
