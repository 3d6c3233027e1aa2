// The flat-system plug-in point: two systems other than the unicycle tracked by the same
// FlatTracker. The pendulum (flat output θ, order 2, u = m l² (w − (g/l) sin θ)) checks a
// nonlinear input map; a triple integrator checks an order-3 law, e''' + k2 e'' + k1 e' + k0 e = 0.

#include "ctrl/flatness/flat_system.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <type_traits>

#include "ctrl/model/simulate.hpp"
#include "ctrl/models/pendulum.hpp"

namespace {

struct PendulumFlatness {
  static constexpr int nx = 2, nu = 1, nz = 1, order = 2;
  ctrl::models::Pendulum::Params params;
  template <class T>
  ctrl::Matrix<T, 1, 2> flat_outputs(const ctrl::Vector<T, 2>& x) const {
    return x.transpose();
  }
  template <class T>
  ctrl::Vector<T, 2> state(const ctrl::Matrix<T, 1, 2>& z) const {
    return z.transpose();
  }
  template <class T>
  ctrl::FlatInput<T, 1> input(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& w) const {
    using std::sin;
    ctrl::FlatInput<T, 1> in;
    const double ml2 = params.m * params.l * params.l;
    in.u(0) = T(ml2) * (w(0) - T(params.g / params.l) * sin(x(0)));
    return in;
  }
};

// x''' = u with state (x, ẋ, ẍ).
struct TripleIntegrator {
  static constexpr int nx = 3, nu = 1;
  template <class T>
  ctrl::Vector<T, 3> operator()(const ctrl::Vector<T, 3>& x, const ctrl::Vector<T, 1>& u) const {
    return ctrl::Vector<T, 3>(x(1), x(2), u(0));
  }
};

struct TripleIntegratorFlatness {
  static constexpr int nx = 3, nu = 1, nz = 1, order = 3;
  template <class T>
  ctrl::Matrix<T, 1, 3> flat_outputs(const ctrl::Vector<T, 3>& x) const {
    return x.transpose();
  }
  template <class T>
  ctrl::Vector<T, 3> state(const ctrl::Matrix<T, 1, 3>& z) const {
    return z.transpose();
  }
  template <class T>
  ctrl::FlatInput<T, 1> input(const ctrl::Vector<T, 3>&, const ctrl::Vector<T, 1>& w) const {
    return {w, false};
  }
};

}  // namespace

TEST_CASE("a pendulum plugged into FlatTracker: feedback linearization, error e'' + kd e' + kp e") {
  const PendulumFlatness flat;
  // θ_d(t) = 0.5 sin t with its first two derivatives.
  auto reference = [](double t) {
    return ctrl::Matrix<double, 1, 3>(0.5 * std::sin(t), 0.5 * std::cos(t), -0.5 * std::sin(t));
  };
  auto tracker = ctrl::make_flat_tracker(flat, reference);
  const double kp = 4, kd = 4;  // double root at −2
  REQUIRE(tracker.set_gains(ctrl::Matrix<double, 1, 2>(kp, kd)).ok());
  // On the reference the command is the feedforward m l² (θ̈_d − (g/l) sin θ_d).
  const auto ff = ctrl::flat_feedforward(flat, reference(0.7));
  CHECK(ff.u(0) == Approx(-0.5 * std::sin(0.7) - 9.81 * std::sin(0.5 * std::sin(0.7))));
  // From θ(0) = 0.3 off the reference (θ̇ on it): e(t) = e0 (1 + 2t) e^{−2t}.
  const double e0 = -0.3;
  const ctrl::Vector<double, 2> x0(0.3, 0.5);
  const double dt = 1e-3;
  const auto sim = ctrl::simulate(ctrl::models::Pendulum{}, tracker, x0, 5.0, dt, 1);
  REQUIRE(sim.ok());
  double worst = 0;
  for (std::size_t k = 0; k < sim->t.size(); k += 50) {
    const double t = sim->t[k];
    const double e = reference(t)(0) - sim->x[k](0);
    worst = std::max(worst, std::abs(e - e0 * (1 + 2 * t) * std::exp(-2 * t)));
  }
  CHECK(worst < 2e-3 * std::abs(e0));
}

TEST_CASE("an order-3 flat system: e''' + 3e'' + 3e' + e = 0") {
  const TripleIntegratorFlatness flat;
  auto reference = [](double t) {  // z_d = t², so z_d''' = 0
    return ctrl::Matrix<double, 1, 4>(t * t, 2 * t, 2, 0);
  };
  auto tracker = ctrl::make_flat_tracker(flat, reference);
  REQUIRE(tracker.set_gains(ctrl::Matrix<double, 1, 3>(1, 3, 3)).ok());  // (s + 1)³
  // e(0) = e0, ė(0) = ë(0) = 0: e(t) = e0 (1 + t + t²/2) e^{−t}.
  const double e0 = 0.5;
  const ctrl::Vector<double, 3> x0(-e0, 0, 2);
  const auto sim = ctrl::simulate(TripleIntegrator{}, tracker, x0, 8.0, 1e-3, 1);
  REQUIRE(sim.ok());
  double worst = 0;
  for (std::size_t k = 0; k < sim->t.size(); k += 50) {
    const double t = sim->t[k];
    const double e = t * t - sim->x[k](0);
    worst = std::max(worst, std::abs(e - e0 * (1 + t + t * t / 2) * std::exp(-t)));
  }
  CHECK(worst < 2e-3 * e0);
}

TEST_CASE("FlatTracker takes Eigen expressions and puts the scalar first", "[flatness]") {
  const TripleIntegratorFlatness flat;
  auto reference = [](double t) { return ctrl::Matrix<double, 1, 4>(t * t, 2 * t, 2, 0); };
  auto tracker = ctrl::make_flat_tracker(flat, reference);
  STATIC_REQUIRE(
      std::is_same_v<decltype(tracker),
                     ctrl::FlatTracker<double, TripleIntegratorFlatness, decltype(reference)>>);
  // Gains and limits as expressions: 0.5·(2, 6, 6) = (1, 3, 3).
  REQUIRE(tracker.set_gains(0.5 * ctrl::Matrix<double, 1, 3>(2, 6, 6)).ok());
  CHECK(tracker.gains() == ctrl::Matrix<double, 1, 3>(1, 3, 3));
  REQUIRE(
      tracker.set_input_limits(-ctrl::Vector<double, 1>::Ones(), ctrl::Vector<double, 1>::Ones())
          .ok());
  // At t = 1 the reference is (1, 2, 2, 0); from x = (0.9, 2, 2), given as an expression, the
  // virtual input is 0 + k0 · 0.1 = 0.1, inside the limits.
  const ctrl::Vector<double, 3> on(1.0, 2.0, 2.0);
  const auto c = tracker.command(1.0, on - ctrl::Vector<double, 3>(0.1, 0, 0));
  REQUIRE(c.ok());
  CHECK(c->u(0) == Approx(0.1).epsilon(1e-14));
  CHECK(tracker(1.0, on - ctrl::Vector<double, 3>(0.1, 0, 0))(0) == c->u(0));
}
