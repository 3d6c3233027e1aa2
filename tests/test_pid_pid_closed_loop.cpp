// Example 3.1.1: PD control of the double integrator. The closed loop ẋ = f(x, pd(x)) is a
// functor templated on the scalar; its Jacobian by AutoDiff (through model and controller) has
// the eigenvalues λ = −kd/2 ± ½√(kd² − 4kp).

#include <algorithm>
#include <catch2/catch.hpp>
#include <complex>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/models/double_integrator.hpp"
#include "ctrl/pid/pid.hpp"

namespace {

// ẋ = f(x, u + pd(x)) with e = r − x1 = −x1 and ė = −x2 (regulation to r = 0); the extra
// input v lets linearize take the closed loop as f(x, v).
struct PdClosedLoop {
  double kp, kd;
  ctrl::models::DoubleIntegrator plant;
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& v) const {
    const T e = -x(0);
    const T e_dot = -x(1);
    ctrl::Vector<T, 1> u;
    u(0) = ctrl::pid_law(kp, 0.0, kd, e, T(0), e_dot) + v(0);
    return plant(x, u);
  }
};

// Eigenvalues sorted by imaginary part, then real part.
std::pair<std::complex<double>, std::complex<double>> sorted_pair(std::complex<double> a,
                                                                  std::complex<double> b) {
  auto less = [](std::complex<double> p, std::complex<double> q) {
    return p.imag() != q.imag() ? p.imag() < q.imag() : p.real() < q.real();
  };
  return less(a, b) ? std::make_pair(a, b) : std::make_pair(b, a);
}

}  // namespace

TEST_CASE("Example 3.1.1: eigenvalues of the PD closed loop by AutoDiff") {
  struct Gains {
    double kp, kd;
  };
  // Underdamped, critically damped, overdamped, and kd = 0 (a purely imaginary pair).
  const Gains cases[] = {{4.0, 1.0}, {4.0, 4.0}, {2.0, 5.0}, {9.0, 0.0}, {1.0, 0.3}};
  for (const auto& g : cases) {
    const PdClosedLoop loop{g.kp, g.kd, {}};
    const ctrl::Vector<double, 2> x(0.3, -0.7);  // linear loop: any point gives the same A
    const auto lin = ctrl::linearize(loop, x, ctrl::Vector<double, 1>::Zero().eval());
    // The closed-loop matrix of the book, [[0, 1], [−kp, −kd]].
    CHECK(lin.A(0, 0) == 0.0);
    CHECK(lin.A(0, 1) == 1.0);
    CHECK(lin.A(1, 0) == -g.kp);
    CHECK(lin.A(1, 1) == -g.kd);
    const auto es = ctrl::eigenvalues(lin.A);
    REQUIRE(es.ok());
    const auto got = sorted_pair(es.value()(0), es.value()(1));
    const std::complex<double> root = std::sqrt(std::complex<double>(g.kd * g.kd - 4 * g.kp));
    const auto want = sorted_pair(-g.kd / 2 + root / 2.0, -g.kd / 2 - root / 2.0);
    CHECK(std::abs(got.first - want.first) < 1e-7);
    CHECK(std::abs(got.second - want.second) < 1e-7);
    if (g.kd == 0.0) {
      CHECK(got.first.real() == Approx(0.0).margin(1e-12));
      CHECK(got.second.imag() == Approx(std::sqrt(g.kp)).epsilon(1e-12));
    } else {
      CHECK(got.first.real() < 0);
      CHECK(got.second.real() < 0);
    }
  }
}
