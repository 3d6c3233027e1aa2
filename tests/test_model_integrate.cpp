#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/model/integrate.hpp>

using namespace ctrl;

namespace {
// Harmonic oscillator ẋ = (x2, −x1) + (0, u): with u = 0, x(t) = R(t) x0.
struct Oscillator {
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    return Vector<T, 2>(x(1), -x(0) + u(0));
  }
};

template <class Step>
double error_at_one(Step step, int n) {
  const Oscillator f;
  Vector<double, 2> x(1.0, 0.0);
  const Vector<double, 1> u(0.0);
  const double dt = 1.0 / n;
  for (int i = 0; i < n; ++i)
    x = step(f, x, u, dt);
  return (x - Vector<double, 2>(std::cos(1.0), -std::sin(1.0))).norm();
}
}  // namespace

TEST_CASE("RK4's error falls with order 4, Euler's with order 1") {
  auto rk4 = [](const auto& f, const auto& x, const auto& u, double dt) {
    return rk4_step(f, x, u, dt);
  };
  auto euler = [](const auto& f, const auto& x, const auto& u, double dt) {
    return euler_step(f, x, u, dt);
  };
  for (int n : {10, 20, 40}) {
    const double ratio_rk4 = error_at_one(rk4, n) / error_at_one(rk4, 2 * n);
    CHECK(ratio_rk4 == Approx(16.0).epsilon(0.1));
    const double ratio_euler = error_at_one(euler, n) / error_at_one(euler, 2 * n);
    CHECK(ratio_euler == Approx(2.0).epsilon(0.1));
  }
}

TEST_CASE("one RK4 step is exact for a quadratic-in-time solution") {
  // ẍ = u with constant u: x(t) = x0 + v0 t + u t²/2.
  auto f = [](const Vector<double, 2>& x, const Vector<double, 1>& u) {
    return Vector<double, 2>(x(1), u(0));
  };
  const Vector<double, 2> x = rk4_step(f, Vector<double, 2>(1.0, 2.0), Vector<double, 1>(3.0), 0.5);
  CHECK(x(0) == Approx(1.0 + 2.0 * 0.5 + 3.0 * 0.125).epsilon(1e-15));
  CHECK(x(1) == Approx(2.0 + 3.0 * 0.5).epsilon(1e-15));
}
