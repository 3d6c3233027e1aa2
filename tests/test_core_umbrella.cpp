// The umbrella header compiles on its own with every public header together (no clashes between
// folders), and one pipeline through several of them gives what the math says: the double
// integrator linearized by AutoDiff, discretized exactly, and designed by dlqr has closed-loop
// eigenvalues that are the roots of the characteristic polynomial of A_d − B_d K computed here,
// all inside the unit disc.
#include <ctrl/ctrl.hpp>

#include <algorithm>
#include <catch2/catch.hpp>
#include <complex>
#include <string>
#include <vector>

TEST_CASE("the umbrella header gives a working linearize-discretize-dlqr pipeline", "[core]") {
  const ctrl::models::DoubleIntegrator model;
  const auto lin =
      ctrl::linearize(model, ctrl::Vector<double, 2>::Zero(), ctrl::Vector<double, 1>::Zero());
  const auto discrete = ctrl::discretize_zoh(lin.A, lin.B, 0.1);
  REQUIRE(discrete.ok());
  const auto& d = discrete.value();
  // Exact ZOH of the double integrator: A_d = [[1, dt], [0, 1]], B_d = [dt²/2, dt].
  CHECK(d.A(0, 1) == Approx(0.1).epsilon(1e-14));
  CHECK(d.B(0) == Approx(0.005).epsilon(1e-14));

  const auto design = ctrl::dlqr(d.A, d.B, ctrl::Matrix<double, 2, 2>::Identity(),
                                 ctrl::Matrix<double, 1, 1>::Constant(0.1));
  REQUIRE(design.ok());
  const ctrl::Matrix<double, 2, 2> closed = d.A - d.B * design.value().K;
  // Roots of λ² − tr λ + det.
  const double tr = closed.trace(), det = closed.determinant();
  const std::complex<double> root = std::sqrt(std::complex<double>(tr * tr - 4 * det));
  std::vector<std::complex<double>> mine{(tr + root) / 2.0, (tr - root) / 2.0};
  std::vector<std::complex<double>> theirs(design.value().eigenvalues.data(),
                                           design.value().eigenvalues.data() + 2);
  const auto by_parts = [](std::complex<double> a, std::complex<double> b) {
    return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
  };
  std::sort(mine.begin(), mine.end(), by_parts);
  std::sort(theirs.begin(), theirs.end(), by_parts);
  for (int i = 0; i < 2; ++i) {
    CHECK(std::abs(mine[i] - theirs[i]) < 1e-12);
    CHECK(std::abs(mine[i]) < 1.0);
  }
  CHECK(std::string(ctrl::to_string(design.status())) == "Ok");
}
