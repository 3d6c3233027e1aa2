// Sampled PID: every feature against a hand-computed expectation or a closed form.

#include "ctrl/pid/pid.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "support/allocation_counter.hpp"

using ctrl::AntiWindup;
using ctrl::Pid;
using ctrl::PidDiscretization;
using ctrl::PidParams;
using ctrl::Status;

namespace {

Pid<double> make(const PidParams<double>& p) {
  auto r = Pid<double>::create(p);
  REQUIRE(r.ok());
  return r.value();
}

// Integrator plant y' = u under a PI loop (kp = ki = 1) with |u| <= 0.1 and a unit step: the
// largest overshoot of y above 1, exact zero-order-hold plant steps of h.
double integrator_step_overshoot(AntiWindup aw) {
  PidParams<double> p;
  p.kp = 1;
  p.ki = 1;
  p.u_min = -0.1;
  p.u_max = 0.1;
  p.anti_windup = aw;
  p.tt = 1;
  Pid<double> pid = make(p);
  const double h = 1e-3;
  double y = 0, peak = 0;
  for (int k = 0; k < 40000; ++k) {
    y += h * pid.update(1.0, y, h).value();
    peak = std::max(peak, y);
  }
  return peak - 1;
}

}  // namespace

TEST_CASE("proportional term with setpoint weight b and feedforward") {
  PidParams<double> p;
  p.kp = 2;
  p.b = 0.5;
  Pid<double> pid = make(p);
  // u = kp (b r − y) + ff = 2 (0.5·3 − 1) + 0.25
  const auto u = pid.update(3.0, 1.0, 0.1, 0.25);
  REQUIRE(u.ok());
  CHECK(u.value() == Approx(2 * (1.5 - 1) + 0.25).epsilon(1e-15));
}

TEST_CASE("integral of a ramp error: Tustin is exact, backward Euler adds h t / 2") {
  const double h = 0.01, ki = 3;
  const int K = 200;
  for (auto method : {PidDiscretization::BackwardEuler, PidDiscretization::Tustin}) {
    PidParams<double> p;
    p.ki = ki;
    p.discretization = method;
    Pid<double> pid = make(p);
    double u = 0;
    for (int k = 0; k <= K; ++k)
      u = pid.update(k * h, 0.0, h).value();  // e(t) = t
    const double t = K * h;
    const double expected =
        method == PidDiscretization::Tustin ? ki * t * t / 2 : ki * (t * t + h * t) / 2;
    CHECK(u == Approx(expected).epsilon(1e-12));
  }
}

TEST_CASE("derivative on measurement has no kick on a setpoint step; on error it kicks") {
  PidParams<double> p;
  p.kp = 1;
  p.kd = 0.5;
  p.tf = 0.02;
  const double h = 0.01;
  SECTION("c = 0: the step only moves the proportional term") {
    Pid<double> pid = make(p);
    pid.update(0.0, 0.0, h);
    const double u = pid.update(1.0, 0.0, h).value();
    CHECK(u == Approx(1.0).epsilon(1e-15));
    CHECK(pid.derivative() == 0.0);
  }
  SECTION("c = 1: D jumps by kd Δr / (tf + h)") {
    p.c = 1;
    Pid<double> pid = make(p);
    pid.update(0.0, 0.0, h);
    const double u = pid.update(1.0, 0.0, h).value();
    CHECK(u == Approx(1.0 + 0.5 / (0.02 + h)).epsilon(1e-14));
  }
}

TEST_CASE("derivative filter response to a measurement step matches its closed form") {
  const double kd = 2, tf = 0.1, h = 0.01;
  SECTION("backward Euler: D_k = −kd/(tf+h) (tf/(tf+h))^(k−1)") {
    PidParams<double> p;
    p.kd = kd;
    p.tf = tf;
    Pid<double> pid = make(p);
    pid.update(0.0, 0.0, h);
    for (int k = 1; k <= 50; ++k) {
      const double u = pid.update(0.0, 1.0, h).value();
      CHECK(u == Approx(-kd / (tf + h) * std::pow(tf / (tf + h), k - 1)).epsilon(1e-12));
    }
  }
  SECTION("Tustin: D_k = −2kd/(2tf+h) ((2tf−h)/(2tf+h))^(k−1), close to −kd/tf e^(−t/tf)") {
    PidParams<double> p;
    p.kd = kd;
    p.tf = tf;
    p.discretization = PidDiscretization::Tustin;
    Pid<double> pid = make(p);
    pid.update(0.0, 0.0, h);
    const double pole = (2 * tf - h) / (2 * tf + h);
    for (int k = 1; k <= 50; ++k) {
      const double u = pid.update(0.0, 1.0, h).value();
      CHECK(u == Approx(-2 * kd / (2 * tf + h) * std::pow(pole, k - 1)).epsilon(1e-12));
      // The continuous response of kd s/(1 + tf s) to a unit step, sampled at the interval
      // midpoints: ln(pole) = −h/tf − (h/tf)³/12 − …, so the relative error is O((h/tf)²) at
      // the start and drifts by (h/tf)³/12 per sample.
      const double t_mid = (k - 0.5) * h;
      const double drift = k * std::pow(h / tf, 3) / 12;
      CHECK(
          u ==
          Approx(-kd / tf * std::exp(-t_mid / tf)).epsilon(std::pow(h / tf, 2) / 4 + 1.5 * drift));
    }
  }
}

TEST_CASE("filter coefficient N gives tf = kd / (kp N)") {
  const auto tf = ctrl::derivative_time_constant(2.0, 0.5, 10.0);
  REQUIRE(tf.ok());
  CHECK(tf.value() == Approx(0.5 / (2.0 * 10.0)).epsilon(1e-15));
  CHECK(ctrl::derivative_time_constant(0.0, 0.5, 10.0).status() == Status::InvalidInput);
  CHECK(ctrl::derivative_time_constant(2.0, 0.5, -1.0).status() == Status::InvalidInput);
}

TEST_CASE("rate limit: a step ramps at rate_limit until it reaches the unlimited output") {
  PidParams<double> p;
  p.kp = 1;
  p.rate_limit = 2;  // units per second
  const double h = 0.05;
  Pid<double> pid = make(p);
  CHECK(pid.update(0.0, 0.0, h).value() == 0.0);
  for (int k = 1; k <= 20; ++k) {
    const double u = pid.update(1.0, 0.0, h).value();
    CHECK(u == Approx(std::min(1.0, 2 * h * k)).epsilon(1e-12));
  }
}

TEST_CASE("output limits: saturated step without windup overshoot, plain PI overshoots") {
  // With clamping the integrator stays at 0 while saturated; the loop leaves saturation at
  // e = 0.1 with u = 0.1, i.e. e(0) = 0.1, e'(0) = −0.1, then e'' + e' + e = 0. Its closed form
  // e(t) = exp(−t/2) (0.1 cos ωt + B sin ωt), ω = √3/2, B = −0.05/ω, has overshoot −min e.
  const double w = std::sqrt(3.0) / 2, B = -0.05 / w;
  double e_min = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double t = i * 1e-4;
    e_min = std::min(e_min, std::exp(-t / 2) * (0.1 * std::cos(w * t) + B * std::sin(w * t)));
  }
  const double clamped = integrator_step_overshoot(AntiWindup::Clamping);
  const double back = integrator_step_overshoot(AntiWindup::BackCalculation);
  const double plain = integrator_step_overshoot(AntiWindup::None);
  CHECK(clamped == Approx(-e_min).margin(1e-3));
  // Without anti-windup the integral of about 10 s of unit error must be unwound: the
  // overshoot is of the order of the step itself.
  CHECK(plain > 0.5);
  CHECK(back < 0.1);
  CHECK(back > 0.0);
}

TEST_CASE("back-calculation pulls the integral to the limit with time constant tt") {
  // Saturated with a constant error, the implicit update I = (I + ki h e + g (hi − P)) / (1+g)
  // with g = h/tt converges to the fixed point I* = hi − P + tt ki e.
  PidParams<double> p;
  p.kp = 1;
  p.ki = 0.5;
  p.u_max = 0.2;
  p.anti_windup = AntiWindup::BackCalculation;
  p.tt = 0.3;
  Pid<double> pid = make(p);
  for (int k = 0; k < 2000; ++k)
    pid.update(1.0, 0.0, 0.01);
  CHECK(pid.integral() == Approx(0.2 - 1.0 + 0.3 * 0.5 * 1.0).epsilon(1e-9));
  CHECK(pid.output() == 0.2);
}

TEST_CASE("back-calculation without integral action leaves no bias") {
  PidParams<double> p;
  p.kp = 1;
  p.u_max = 0.5;
  p.anti_windup = AntiWindup::BackCalculation;
  p.tt = 0.1;
  Pid<double> pid = make(p);
  for (int k = 0; k < 50; ++k)
    CHECK(pid.update(2.0, 0.0, 0.01).value() == 0.5);
  CHECK(pid.integral() == 0.0);
  CHECK(pid.update(0.3, 0.0, 0.01).value() == Approx(0.3).epsilon(1e-15));
}

TEST_CASE("changing the gains at run time does not bump the output") {
  PidParams<double> p;
  p.kp = 1;
  p.ki = 2;
  p.b = 0.7;
  const double h = 0.01;
  Pid<double> pid = make(p);
  for (int k = 0; k < 30; ++k)
    pid.update(1.0, 0.4, h);
  const double before = pid.output();
  PidParams<double> q = p;
  q.kp = 5;
  q.ki = 4;
  q.b = 1;
  REQUIRE(pid.set_params(q).ok());
  // Same r and y: the only change is the new integral increment ki h e.
  const double after = pid.update(1.0, 0.4, h).value();
  CHECK(after == Approx(before + 4 * h * 0.6).epsilon(1e-13));
  // A controller created with the new gains from scratch would sit far away (the bump avoided).
  CHECK(std::abs(make(q).update(1.0, 0.4, h).value() - before) > 1.0);
}

TEST_CASE("manual to automatic transfer is bumpless") {
  PidParams<double> p;
  p.kp = 2;
  p.ki = 1;
  p.kd = 0.3;
  p.tf = 0.05;
  const double h = 0.01;
  Pid<double> pid = make(p);
  REQUIRE(pid.set_manual(0.8).ok());
  CHECK(pid.is_manual());
  double y = 0;
  for (int k = 0; k < 50; ++k) {
    const double u = pid.update(1.0, y, h).value();
    CHECK(u == 0.8);
    y += 0.002;  // a moving measurement, so P and D change while manual
  }
  const double d_manual = pid.derivative();
  pid.set_automatic();
  CHECK_FALSE(pid.is_manual());
  // While manual, I = 0.8 − P − D. Switching back with the measurement still moving, the output
  // continues from 0.8 by one sample's increments: ΔP = −kp Δy, ΔI = ki h e, ΔD from the filter.
  const double d_next = (0.05 * d_manual + 0.3 * (-0.002)) / (0.05 + h);
  const double u = pid.update(1.0, y, h).value();
  CHECK(u == Approx(0.8 - 2 * 0.002 + 1 * h * (1.0 - y) + (d_next - d_manual)).epsilon(1e-12));
  // Without tracking the output would have jumped to about P + D = 2 (1 − 0.1) − 0.06.
  CHECK(std::abs(u - 0.8) < 0.01);
  CHECK(pid.set_manual(std::numeric_limits<double>::quiet_NaN()).status() == Status::InvalidInput);
}

TEST_CASE("invalid dt or inputs give InvalidInput and leave output and state unchanged") {
  PidParams<double> p;
  p.kp = 1;
  p.ki = 1;
  p.kd = 0.1;
  p.tf = 0.01;
  Pid<double> pid = make(p);
  pid.update(1.0, 0.0, 0.01);
  pid.update(1.0, 0.2, 0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Pid<double> twin = pid;
  const double u = pid.output();
  const ctrl::Result<double> bad[] = {pid.update(1.0, 0.2, 0.0),  pid.update(1.0, 0.2, -0.01),
                                      pid.update(1.0, 0.2, nan),  pid.update(nan, 0.2, 0.01),
                                      pid.update(1.0, inf, 0.01), pid.update(1.0, 0.2, 0.01, nan)};
  for (const auto& r : bad) {
    CHECK(r.status() == Status::InvalidInput);
    CHECK(r.value() == u);
  }
  CHECK(pid.output() == u);
  // The state is untouched: the next valid sample matches a copy taken before the bad calls.
  CHECK(pid.update(1.0, 0.3, 0.01).value() == twin.update(1.0, 0.3, 0.01).value());
}

TEST_CASE("overflowing terms are NumericalFailure, never a NaN or infinite Ok (fuzz finding)") {
  constexpr double big = std::numeric_limits<double>::max();
  // Zero gains with Tustin: the trapezoid of two huge errors must not make 0 * inf = NaN.
  PidParams<double> zero;
  zero.discretization = PidDiscretization::Tustin;
  Pid<double> quiet = make(zero);
  const auto first = quiet.update(-0.54375, big, 0.001);
  REQUIRE(first.ok());
  CHECK(first.value() == 0.0);
  const auto next = quiet.update(0, 0, 0.001);
  REQUIRE(next.ok());
  CHECK(next.value() == 0.0);

  // A finite gain on an error that overflows: the output would be -inf.
  PidParams<double> p;
  p.kp = 2;
  Pid<double> pid = make(p);
  REQUIRE(pid.update(1.0, 0.5, 0.01).ok());
  const double before = pid.output();
  const auto overflow = pid.update(big, -big, 0.01);
  CHECK(overflow.status() == Status::NumericalFailure);
  CHECK(overflow.value() == before);
  CHECK(pid.output() == before);
  // The state is intact: the next ordinary sample is finite and what the law gives.
  const auto after = pid.update(1.0, 0.25, 0.01);
  REQUIRE(after.ok());
  CHECK(after.value() == Approx(1.5));

  ctrl::PidVector<double, 2> vec;
  REQUIRE(vec.set_params(p).ok());
  const auto both = vec.update(Eigen::Vector2d(1.0, big), Eigen::Vector2d(0.0, -big), 0.01);
  CHECK(both.status() == Status::NumericalFailure);
  CHECK(both.value()(0) == 2.0);  // the healthy channel updated
  CHECK(both.value()(1) == 0.0);  // the overflowing one kept its output
}

TEST_CASE("output limits win over the rate limit when they do not meet (fuzz finding)") {
  // kp = 1, rate 1/s: the first sample is not rate limited (u = 10); lowering u_max to 0 puts
  // the rate window [9.9, 10.1] outside [u_min, u_max], and the output goes to the limit.
  PidParams<double> p;
  p.kp = 1;
  p.rate_limit = 1;
  Pid<double> pid = make(p);
  REQUIRE(pid.update(10, 0, 0.1).value() == 10.0);
  p.u_max = 0;
  REQUIRE(pid.set_params(p).ok());
  const auto u = pid.update(10, 0, 0.1);
  REQUIRE(u.ok());
  CHECK(u.value() == 0.0);
  // Raising u_min above the window likewise jumps up to it.
  p.u_max = std::numeric_limits<double>::infinity();
  p.u_min = 5;
  REQUIRE(pid.set_params(p).ok());
  CHECK(pid.update(-10, 0, 0.1).value() == 5.0);
}

TEST_CASE("invalid parameters are rejected and change nothing") {
  PidParams<double> good;
  good.kp = 1;
  Pid<double> pid = make(good);
  auto with = [&](auto edit) {
    PidParams<double> p = good;
    edit(p);
    return p;
  };
  const PidParams<double> bad[] = {
      with([](auto& p) { p.kp = std::numeric_limits<double>::quiet_NaN(); }),
      with([](auto& p) { p.tf = -1; }),
      with([](auto& p) { p.u_min = 1, p.u_max = 0; }),
      with([](auto& p) { p.rate_limit = 0; }),
      with([](auto& p) { p.u_max = std::numeric_limits<double>::quiet_NaN(); }),
      with([](auto& p) { p.anti_windup = AntiWindup::BackCalculation, p.tt = 0; }),
      with([](auto& p) { p.discretization = PidDiscretization::Tustin, p.kd = 1, p.tf = 0; }),
  };
  for (const auto& p : bad) {
    CHECK(pid.set_params(p).status() == Status::InvalidInput);
    CHECK(Pid<double>::create(p).status() == Status::InvalidInput);
  }
  CHECK(pid.params().kp == 1);
}

TEST_CASE("reset clears the state and the mode") {
  PidParams<double> p;
  p.kp = 1;
  p.ki = 1;
  Pid<double> pid = make(p);
  pid.set_manual(3.0);
  for (int k = 0; k < 10; ++k)
    pid.update(1.0, 0.0, 0.1);
  pid.reset();
  CHECK_FALSE(pid.is_manual());
  CHECK(pid.output() == 0.0);
  CHECK(pid.integral() == 0.0);
  CHECK(pid.update(1.0, 0.0, 0.1).value() == Approx(1.0 + 0.1).epsilon(1e-15));
}

TEST_CASE("update allocates nothing") {
  PidParams<double> p;
  p.kp = 1;
  p.ki = 0.5;
  p.kd = 0.1;
  p.tf = 0.01;
  p.u_max = 1;
  p.u_min = -1;
  p.rate_limit = 10;
  p.anti_windup = AntiWindup::BackCalculation;
  Pid<double> pid = make(p);
  ctrl::PidVector<double, 3> vec;
  REQUIRE(vec.set_params(p).ok());
  const ctrl::Vector<double, 3> r(1, 2, 3), y(0, 0, 0);
  double sum = 0;
  const long n = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 100; ++k) {
      sum += pid.update(1.0, 0.01 * k, 0.01).value();
      sum += vec.update(r, y, 0.01).value().sum();
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
  // The policy form (t, x) allocates nothing either.
  auto policy = ctrl::make_pid_policy(
      pid, [](double t) { return std::sin(t); },
      [](const ctrl::Vector<double, 2>& x) { return x(0); }, 0.01);
  const ctrl::Vector<double, 2> x(0.5, 0.0);
  const long m = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 100; ++k)
      sum += policy(0.01 * k, x)(0);
  });
  CHECK(m == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("vector form: independent channels with their own gains and limits") {
  ctrl::PidVector<double, 2> vec;
  PidParams<double> a, b;
  a.kp = 1;
  a.ki = 1;
  a.u_max = 0.5;
  b.kp = 3;
  b.kd = 0.2;
  b.tf = 0.05;
  REQUIRE(vec.set_params(0, a).ok());
  REQUIRE(vec.set_params(1, b).ok());
  CHECK(vec.set_params(2, a).status() == Status::InvalidInput);
  CHECK(vec.set_params(-1, a).status() == Status::InvalidInput);
  Pid<double> ca = make(a), cb = make(b);
  for (int k = 0; k < 20; ++k) {
    const ctrl::Vector<double, 2> r(1.0, -2.0), y(0.01 * k, 0.03 * k), ff(0.0, 0.1);
    const auto u = vec.update(r, y, 0.02, ff);
    REQUIRE(u.ok());
    CHECK(u.value()(0) == ca.update(r(0), y(0), 0.02, ff(0)).value());
    CHECK(u.value()(1) == cb.update(r(1), y(1), 0.02, ff(1)).value());
  }
  CHECK(vec.output()(0) == 0.5);  // channel 0 is saturated at its own limit
  // A non-finite entry in one channel fails the whole update and changes no channel.
  const ctrl::Vector<double, 2> before = vec.output();
  const auto bad = vec.update(ctrl::Vector<double, 2>(1.0, std::nan("")),
                              ctrl::Vector<double, 2>(0.0, 0.0), 0.02);
  CHECK(bad.status() == Status::InvalidInput);
  CHECK(bad.value() == before);
  CHECK(vec.update(ctrl::Vector<double, 2>(1, 1), ctrl::Vector<double, 2>(0, 0), -1.0).status() ==
        Status::InvalidInput);
  CHECK(vec.output() == before);
  PidParams<double> invalid;
  invalid.tf = -1;
  CHECK(vec.set_params(invalid).status() == Status::InvalidInput);
  vec.reset();
  CHECK(vec.output() == ctrl::Vector<double, 2>::Zero());
}
