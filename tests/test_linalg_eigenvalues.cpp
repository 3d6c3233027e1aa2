// Eigenvalues of general and symmetric matrices against matrices built from known eigenvalues:
// V D V⁻¹ with D block diagonal (real eigenvalues and 2 × 2 rotation-scaling blocks a ± ib),
// U diag(λ) Uᵀ with U orthogonal, companion matrices of polynomials with known roots, and a
// Jordan block, whose eigenvalue is only determined to ε^(1/k).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/linalg/symmetric_eigenvalues.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_matrices.hpp"

namespace {

using Complex = std::complex<double>;

// The eigenvalues in a canonical order (by real, then imaginary part).
template <class V>
std::vector<Complex> sorted(const V& values) {
  std::vector<Complex> v(values.data(), values.data() + values.size());
  std::sort(v.begin(), v.end(), [](Complex a, Complex b) {
    return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
  });
  return v;
}

// Largest distance between two eigenvalue lists after sorting both.
double distance(std::vector<Complex> a, std::vector<Complex> b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// V D V⁻¹ for D with the given real eigenvalues and complex pairs, V = U S with U orthogonal and
// S a diagonal scaling of condition `spread`, so that V⁻¹ = S⁻¹Uᵀ is exact to rounding.
template <int N>
ctrl_test::Mat<N, N> similar(std::mt19937& rng, const std::vector<double>& real,
                             const std::vector<Complex>& pairs, double spread,
                             std::vector<Complex>& expected) {
  ctrl_test::Mat<N, N> D = ctrl_test::Mat<N, N>::Zero();
  expected.clear();
  int k = 0;
  for (const double r : real) {
    if (k >= N) break;
    D(k, k) = r;
    expected.push_back(r);
    ++k;
  }
  for (const Complex z : pairs) {
    if (k + 1 >= N) break;
    D(k, k) = D(k + 1, k + 1) = z.real();
    D(k, k + 1) = z.imag();
    D(k + 1, k) = -z.imag();
    expected.push_back(z);
    expected.push_back(std::conj(z));
    k += 2;
  }
  const auto U = ctrl_test::random_orthogonal<N>(rng);
  ctrl_test::Mat<N, 1> s;
  for (int i = 0; i < N; ++i)
    s(i) = std::pow(spread, double(i) / (N - 1));
  const ctrl_test::Mat<N, N> V = U * s.asDiagonal();
  const ctrl_test::Mat<N, N> Vinv = s.cwiseInverse().asDiagonal() * U.transpose();
  return V * D * Vinv;
}

}  // namespace

TEST_CASE("eigenvalues of V D V⁻¹ are those of D, real and complex", "[linalg]") {
  std::mt19937 rng(11);
  std::vector<Complex> expected;
  for (int trial = 0; trial < 20; ++trial) {
    const auto A =
        similar<6>(rng, {-2.0, 0.5}, {Complex(0.3, 1.2), Complex(-1.0, 0.01)}, 10.0, expected);
    const auto ev = ctrl::eigenvalues(A);
    REQUIRE(ev.ok());
    // Eigenvalue errors are about ε·‖A‖·cond(V) = ε·‖A‖·10 here.
    CHECK(distance(sorted(ev.value()), sorted(expected)) < 1e-12);
  }
  // Repeated real eigenvalues, a pure imaginary pair, and a dynamic-size copy.
  const auto A = similar<5>(rng, {1.0, 1.0, -3.0}, {Complex(0, 2)}, 3.0, expected);
  const auto fixed = ctrl::eigenvalues(A);
  const Eigen::MatrixXd Ad = A;
  const auto dyn = ctrl::eigenvalues(Ad);
  REQUIRE(fixed.ok());
  REQUIRE(dyn.ok());
  CHECK(distance(sorted(fixed.value()), sorted(expected)) < 1e-7);  // double root: √ε
  CHECK(distance(sorted(fixed.value()), sorted(dyn.value())) == 0.0);
}

TEST_CASE("eigenvalues of companion matrices are the roots of their polynomials", "[linalg]") {
  // (λ − 1)(λ − 2)(λ − 3)(λ² + 1) = λ⁵ − 6λ⁴ + 12λ³ − 12λ² + 11λ − 6.
  const double c[] = {-6, 11, -12, 12, -6};  // coefficients of λ⁰ … λ⁴
  ctrl_test::Mat<5, 5> C = ctrl_test::Mat<5, 5>::Zero();
  for (int i = 1; i < 5; ++i)
    C(i, i - 1) = 1;
  for (int i = 0; i < 5; ++i)
    C(i, 4) = -c[i];
  const auto ev = ctrl::eigenvalues(C);
  REQUIRE(ev.ok());
  CHECK(distance(sorted(ev.value()), sorted(std::vector<Complex>{1, 2, 3, {0, 1}, {0, -1}})) <
        1e-12);
  // A small real eigenvalue beside a large imaginary pair: 10⁻⁴ and ±10³ i.
  ctrl_test::Mat<3, 3> D = ctrl_test::Mat<3, 3>::Zero();
  D(0, 0) = 1e-4;
  D(1, 2) = 1e3;
  D(2, 1) = -1e3;
  const auto ed = ctrl::eigenvalues(D);
  REQUIRE(ed.ok());
  CHECK(distance(sorted(ed.value()), sorted(std::vector<Complex>{1e-4, {0, 1e3}, {0, -1e3}})) <
        1e-10);
}

TEST_CASE("a Jordan block's eigenvalue is found to the accuracy it has", "[linalg]") {
  // J = I + N (N the shift) of order 4: the eigenvalue 1 is perturbed by about ε^(1/4).
  ctrl_test::Mat<4, 4> J = ctrl_test::Mat<4, 4>::Identity();
  for (int i = 0; i + 1 < 4; ++i)
    J(i, i + 1) = 1;
  const auto ev = ctrl::eigenvalues(J);
  REQUIRE(ev.ok());
  for (int i = 0; i < 4; ++i)
    CHECK(std::abs(ev.value()(i) - 1.0) < 1e-3);
  // Triangular and diagonal matrices need no iteration.
  ctrl_test::Mat<3, 3> T;
  T << 2, 5, -1, 0, -3, 7, 0, 0, 0.5;
  const auto et = ctrl::eigenvalues(T);
  REQUIRE(et.ok());
  CHECK(distance(sorted(et.value()), sorted(std::vector<Complex>{-3, 0.5, 2})) < 1e-14);
  CHECK(ctrl::eigenvalues(ctrl_test::Mat<1, 1>::Constant(-7)).value()(0) == Complex(-7));
  CHECK(ctrl::eigenvalues(ctrl_test::Mat<3, 3>::Zero().eval()).value().cwiseAbs().maxCoeff() ==
        0.0);
}

TEST_CASE("eigenvalues reports bad input and allocates nothing with fixed sizes", "[linalg]") {
  ctrl_test::Mat<3, 3> A = ctrl_test::Mat<3, 3>::Identity();
  A(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK(ctrl::eigenvalues(A).status() == ctrl::Status::InvalidInput);
  CHECK(ctrl::eigenvalues(Eigen::MatrixXd(2, 3)).status() == ctrl::Status::InvalidInput);
  CHECK(ctrl::symmetric_eigenvalues(A).status() == ctrl::Status::InvalidInput);
  CHECK(ctrl::symmetric_eigenvalues(Eigen::MatrixXd(2, 3)).status() == ctrl::Status::InvalidInput);
  std::mt19937 rng(5);
  const auto M = ctrl_test::random_matrix<8, 8>(rng);
  bool ok = false;
  CHECK(ctrl_test::count_allocations(
            [&] { ok = ctrl::eigenvalues(M).ok() && ctrl::symmetric_eigenvalues(M).ok(); }) == 0);
  CHECK(ok);
}

TEST_CASE("symmetric eigenvalues of U diag(λ) Uᵀ are λ, ascending, at any scale", "[linalg]") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (const double scale : {1.0, 1e150, 1e-150}) {
    for (int trial = 0; trial < 10; ++trial) {
      ctrl_test::Mat<7, 1> lambda;
      for (int i = 0; i < 7; ++i)
        lambda(i) = scale * uniform(rng);
      lambda(3) = lambda(5);  // a double eigenvalue
      const auto U = ctrl_test::random_orthogonal<7>(rng);
      const ctrl_test::Mat<7, 7> A = U * lambda.asDiagonal() * U.transpose();
      const auto ev = ctrl::symmetric_eigenvalues(A);
      REQUIRE(ev.ok());
      std::sort(lambda.data(), lambda.data() + 7);
      CHECK((ev.value() - lambda).cwiseAbs().maxCoeff() < 1e-14 * scale);
      for (int i = 0; i + 1 < 7; ++i)
        CHECK(ev.value()(i) <= ev.value()(i + 1));
    }
  }
  // Only the symmetric part counts.
  ctrl_test::Mat<2, 2> skewed;
  skewed << 2, 3, -1, 2;  // symmetric part [[2, 1], [1, 2]]: eigenvalues 1 and 3
  const auto ev = ctrl::symmetric_eigenvalues(skewed);
  REQUIRE(ev.ok());
  CHECK(ev.value()(0) == Approx(1.0));
  CHECK(ev.value()(1) == Approx(3.0));
}
