#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/double_integrator.hpp>
#include <ctrl/models/pendulum.hpp>
#include <limits>

#include "support/allocation_counter.hpp"

using namespace ctrl;

TEST_CASE("a constant input gives the double integrator's exact parabola") {
  const models::DoubleIntegrator di;
  auto policy = [](double, const Vector<double, 2>&) { return Vector<double, 1>(2.0); };
  const auto r = simulate(di, policy, Vector<double, 2>(1.0, -1.0), 3.0, 0.1, 2);
  REQUIRE(r.ok());
  const auto& traj = r.value();
  REQUIRE(traj.t.size() == 31);
  REQUIRE(traj.x.size() == 31);
  REQUIRE(traj.u.size() == 30);
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    const double t = traj.t[k];
    CHECK(t == Approx(0.1 * static_cast<double>(k)));
    CHECK(traj.x[k](0) == Approx(1.0 - t + t * t).margin(1e-12));
    CHECK(traj.x[k](1) == Approx(-1.0 + 2.0 * t).margin(1e-12));
  }
}

namespace {
// ẋ = u, a single integrator.
struct Integrator1 {
  static constexpr int nx = 1, nu = 1;
  template <class T>
  Vector<T, 1> operator()(const Vector<T, 1>&, const Vector<T, 1>& u) const {
    return u;
  }
};
}  // namespace

TEST_CASE("the input is held between controller samples") {
  // ẋ = u with u = −x sampled every 0.5 s: x_{k+1} = x_k (1 − 0.5) exactly.
  auto policy = [](double, const Vector<double, 1>& x) { return Vector<double, 1>(-x(0)); };
  const auto r = simulate(Integrator1{}, policy, Vector<double, 1>(8.0), 2.0, 0.5, 7);
  REQUIRE(r.ok());
  const auto& x = r.value().x;
  REQUIRE(x.size() == 5);
  for (std::size_t k = 0; k < x.size(); ++k)
    CHECK(x[k](0) == Approx(8.0 * std::pow(0.5, static_cast<double>(k))));
  CHECK(r.value().u[1](0) == Approx(-4.0));
}

TEST_CASE("the disturbance hook adds to the state derivative, the input or the state") {
  const models::DoubleIntegrator di;
  auto zero = [](double, const Vector<double, 2>&) { return Vector<double, 1>(0.0); };
  // A constant ẋ offset (0, 2) acts like the input u = 2.
  auto force = [](Index, double, Vector<double, 2>&, Vector<double, 1>&, Vector<double, 2>& w) {
    w(1) = 2.0;
  };
  const auto a = simulate(di, zero, Vector<double, 2>(0.0, 0.0), 1.0, 0.1, 3, force);
  REQUIRE(a.ok());
  CHECK(a.value().x.back()(0) == Approx(1.0));
  // Input noise: the applied input is recorded.
  auto actuator = [](Index, double, Vector<double, 2>&, Vector<double, 1>& u, Vector<double, 2>&) {
    u(0) += 2.0;
  };
  const auto b = simulate(di, zero, Vector<double, 2>(0.0, 0.0), 1.0, 0.1, 3, actuator);
  REQUIRE(b.ok());
  CHECK(b.value().x.back()(0) == Approx(1.0));
  CHECK(b.value().u.front()(0) == 2.0);
  // A state jump on the first sample.
  auto kick = [](Index k, double, Vector<double, 2>& x, Vector<double, 1>&, Vector<double, 2>&) {
    if (k == 0) x(1) += 1.0;
  };
  const auto c = simulate(di, zero, Vector<double, 2>(0.0, 0.0), 1.0, 0.1, 3, kick);
  REQUIRE(c.ok());
  CHECK(c.value().x.back()(0) == Approx(1.0));
}

TEST_CASE("bad input and non-finite values give a status, not garbage") {
  const models::Pendulum pendulum;
  auto pd = [](double, const Vector<double, 2>& x) {
    return Vector<double, 1>(-20.0 * x(0) - 5.0 * x(1));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto r0 = simulate(pendulum, pd, Vector<double, 2>(nan, 0.0), 1.0, 0.01);
  CHECK(r0.status() == Status::InvalidInput);
  CHECK(r0.value().x.empty());
  CHECK(simulate(pendulum, pd, Vector<double, 2>(0.1, 0.0), 1.0, 0.0).status() ==
        Status::InvalidInput);
  CHECK(simulate(pendulum, pd, Vector<double, 2>(0.1, 0.0), -1.0, 0.1).status() ==
        Status::InvalidInput);
  CHECK(simulate(pendulum, pd, Vector<double, 2>(0.1, 0.0), 1.0, 0.1, 0).status() ==
        Status::InvalidInput);
  // A policy that fails after 0.5 s: the run stops there with the trajectory so far.
  auto failing = [&](double t, const Vector<double, 2>& x) {
    return t < 0.5 - 1e-9 ? pd(t, x) : Vector<double, 1>(nan);
  };
  const auto r1 = simulate(pendulum, failing, Vector<double, 2>(0.1, 0.0), 1.0, 0.1);
  CHECK(r1.status() == Status::NumericalFailure);
  CHECK(r1.value().x.size() == 6);
  CHECK(r1.value().x.back().allFinite());
  // A plant that blows up.
  auto huge = [](double, const Vector<double, 2>&) { return Vector<double, 1>(1e308); };
  const auto r2 = simulate(pendulum, huge, Vector<double, 2>(0.1, 0.0), 1.0, 0.1);
  CHECK(r2.status() == Status::NumericalFailure);
  for (const auto& x : r2.value().x)
    CHECK(x.allFinite());
}

TEST_CASE("a run beyond the sample cap fails fast instead of reserving without bound") {
  // Fuzz finding: t_final = 1e300 made the up-front reservation throw std::length_error, and a
  // denormal dt_control made t_final / dt_control infinite.
  const models::Pendulum pendulum;
  auto zero = [](double, const Vector<double, 2>&) { return Vector<double, 1>(0.0); };
  const Vector<double, 2> x0(0.1, 0.0);
  CHECK(simulate(pendulum, zero, x0, 1e300, 0.0625).status() == Status::InvalidInput);
  CHECK(simulate(pendulum, zero, x0, 1.0, 5e-324).status() == Status::InvalidInput);
  const double dt = 1e-3;
  CHECK(simulate(pendulum, zero, x0, dt * double(max_simulation_samples) * 1.01, dt).status() ==
        Status::InvalidInput);
  // A short run with a tiny step (10^4 samples) is well inside the cap and runs.
  CHECK(simulate(pendulum, zero, x0, 1e-3, 1e-7, 1).ok());
}

TEST_CASE("simulation steps do not allocate: only the up-front reservation does") {
  const models::Pendulum pendulum;
  auto pd = [](double, const Vector<double, 2>& x) {
    return Vector<double, 1>(-20.0 * x(0) - 5.0 * x(1));
  };
  std::size_t samples_short = 0, samples_long = 0;
  const long short_run = ctrl_test::count_allocations([&] {
    samples_short = simulate(pendulum, pd, Vector<double, 2>(0.1, 0.0), 0.1, 0.01).value().t.size();
  });
  const long long_run = ctrl_test::count_allocations([&] {
    samples_long = simulate(pendulum, pd, Vector<double, 2>(0.1, 0.0), 20.0, 0.01).value().t.size();
  });
  CHECK(samples_short == 11);
  CHECK(samples_long == 2001);
  CHECK(long_run == short_run);
  CHECK(long_run <= 3);
}
