// Example 3.1.1: PD control of the double integrator. The closed loop ẋ = f(x, pd(x)) is a
// functor templated on the scalar; its Jacobian by AutoDiff (through model and controller) has
// the eigenvalues λ = −kd/2 ± ½√(kd² − 4kp). Pid and PidVector run in closed loop with simulate
// through PidPolicy, the policy form (t, x) of every controller.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/double_integrator.hpp"
#include "ctrl/pid/pid.hpp"

using ctrl::Status;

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

namespace {
// Two decoupled integrators ẋ_i = u_i, for the vector form.
struct TwoIntegrators {
  static constexpr int nx = 2, nu = 2;
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>&, const ctrl::Vector<T, 2>& u) const {
    return u;
  }
};
}  // namespace

TEST_CASE("a Pid is a policy (t, x) for simulate: PD on the double integrator", "[pid]") {
  // ẍ = kp (r − x) − kd ẋ with kp = kd = 4: a double pole at −2, so from rest at 0 with r = 1,
  // x(t) = 1 − (1 + 2t) e^{−2t}. The sampled derivative (on measurement, no filter) lags the
  // continuous one by about half a sample, an O(h) difference.
  ctrl::PidParams<double> p;
  p.kp = 4;
  p.kd = 4;
  const auto pid = ctrl::Pid<double>::create(p);
  REQUIRE(pid.ok());
  const double h = 1e-3;
  auto policy = ctrl::make_pid_policy(
      pid.value(), 1.0, [](const ctrl::Vector<double, 2>& x) { return x(0); }, h);
  const auto sim = ctrl::simulate(ctrl::models::DoubleIntegrator{}, policy,
                                  ctrl::Vector<double, 2>::Zero(), 3.0, h, 1);
  REQUIRE(sim.ok());
  for (std::size_t k = 0; k < sim->t.size(); k += 500) {
    const double t = sim->t[k];
    CHECK(std::abs(sim->x[k](0) - (1 - (1 + 2 * t) * std::exp(-2 * t))) < 5e-3);
  }
  // The controller's state carried across samples: its last output is the last applied input.
  CHECK(policy.controller().output() == sim->u.back()(0));
}

TEST_CASE("a PidVector is a policy with a time-varying setpoint r(t)", "[pid]") {
  // P control with kp = 2 of ẋ_i = u_i to r = (1, −1) from t = 0: x_i(t) = r_i (1 − e^{−2t})
  // up to the sampling (explicit Euler in the controller: a factor (1 − 2h) per sample).
  ctrl::PidVector<double, 2> vec;
  ctrl::PidParams<double> p;
  p.kp = 2;
  REQUIRE(vec.set_params(p).ok());
  const double h = 1e-2;
  auto setpoint = [](double) { return ctrl::Vector<double, 2>(1.0, -1.0); };
  auto policy = ctrl::make_pid_policy(
      vec, setpoint, [](const auto& x) { return x; }, h);
  const auto sim =
      ctrl::simulate(TwoIntegrators{}, policy, ctrl::Vector<double, 2>::Zero(), 2.0, h, 1);
  REQUIRE(sim.ok());
  const double expected = 1 - std::pow(1 - 2 * h, 200);  // exact for the sampled loop
  CHECK(sim->x.back()(0) == Approx(expected).epsilon(1e-12));
  CHECK(sim->x.back()(1) == Approx(-expected).epsilon(1e-12));
}

TEST_CASE("the PID policy's failure is reported by step; the call returns the last output",
          "[pid]") {
  ctrl::PidParams<double> p;
  p.kp = 1;
  auto policy = ctrl::make_pid_policy(
      ctrl::Pid<double>::create(p).value(), 1.0,
      [](const ctrl::Vector<double, 1>& x) { return x(0); }, 0.1);
  const auto first = policy.step(0.0, ctrl::Vector<double, 1>(0.25));
  REQUIRE(first.ok());
  CHECK(first.value()(0) == 0.75);
  const auto bad = policy.step(0.1, ctrl::Vector<double, 1>(std::nan("")));
  CHECK(bad.status() == Status::InvalidInput);
  CHECK(bad.value()(0) == 0.75);
  CHECK(policy(0.2, ctrl::Vector<double, 1>(std::nan("")))(0) == 0.75);
  // A sample time that is not positive is reported by every step.
  auto broken = ctrl::make_pid_policy(
      ctrl::Pid<double>{}, 0.0, [](const ctrl::Vector<double, 1>& x) { return x(0); }, 0.0);
  CHECK(broken.step(0.0, ctrl::Vector<double, 1>(1.0)).status() == Status::InvalidInput);
  CHECK(broken(0.0, ctrl::Vector<double, 1>(1.0)).allFinite());
}
