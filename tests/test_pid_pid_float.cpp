// Pid in single precision: a saturating PID step response on a first-order lag against the same
// loop in double, the three anti-windup paths while the output sits at its limit against their
// closed forms, a proportional loop on an integrator against its closed form, no heap use, the
// statuses of a float update whose terms overflow or whose inputs are not finite, and a PD loop
// run by simulate through make_pid_policy against the same loop in double.
//
// What float reaches (measured; each bound is stated where it is checked):
// - The PID step response (backward Euler with clamping, Tustin with back-calculation): the
//   float output stays within 6.7e-7 of double's over 600 samples (|u| ≤ u_max = 1.2), at most
//   2.1e-2 of the bound 16 ε_float u_max per sample so far (about 16 roundings per sample of
//   controller and plant); on the 11 samples at the output limit both are the limit exactly.
// - Back-calculation at a held limit converges geometrically to I* = u_max − P + ki tt e: within
//   2.7e-6 of the closed form, a fifth of the bound 4 ε_float (1 + g)/g · max(1, |I*|),
//   g = h/tt. Clamping keeps I at 0 exactly; without anti-windup I = k ki h e to k ε_float
//   relative.
// - P control of ẋ = u sampled at h: x_k = r (1 − (1 − kp h)^k), reached to 9e-3 of the bound
//   4 k ε_float (four roundings per sample, the loop contracting).
// - PD through simulate at h = 1 ms: the sampled derivative kd Δy/h multiplies float's rounding
//   of the measurement by kd/h = 4000, so the inputs differ from double's by up to 1.2e-4 (0.94
//   of the bound that this amplification of the states' own difference gives), while the states
//   differ by 2.2e-6 (1.3e-3 of their bound) and follow the book's response to 6.3e-4.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "ctrl/model/simulate.hpp"
#include "ctrl/models/double_integrator.hpp"
#include "ctrl/pid/pid.hpp"
#include "support/allocation_counter.hpp"

namespace {

constexpr double eps = std::numeric_limits<float>::epsilon();

// A PID with a filtered derivative on measurement and output limits [−1, 1.2]: a unit setpoint
// step saturates it for the first samples (kp · 1 = 2 > 1.2).
template <typename T>
ctrl::PidParams<T> step_params(bool tustin) {
  ctrl::PidParams<T> p;
  p.kp = T(2);
  p.ki = T(1.5);
  p.kd = T(0.2);
  p.tf = T(0.05);
  p.u_min = T(-1);
  p.u_max = T(1.2);
  if (tustin) {
    p.discretization = ctrl::PidDiscretization::Tustin;
    p.anti_windup = ctrl::AntiWindup::BackCalculation;
    p.tt = T(0.3);
  }
  return p;
}

// The outputs of the PID on the lag y' = (u − y)/τ, τ = 0.5 s, sampled exactly at h = 0.01 s
// (y⁺ = a y + (1 − a) u, a = e^{−h/τ} rounded to T), from rest with r = 1.
template <typename T>
std::vector<T> step_response(bool tustin, int samples) {
  auto pid = ctrl::Pid<T>::create(step_params<T>(tustin));
  REQUIRE(pid.ok());
  const T h = T(0.01), a = T(std::exp(-0.01 / 0.5));
  T y = 0;
  std::vector<T> u;
  for (int k = 0; k < samples; ++k) {
    const auto out = pid->update(T(1), y, h);
    REQUIRE(out.ok());
    u.push_back(out.value());
    y = a * y + (T(1) - a) * out.value();
  }
  return u;
}

}  // namespace

TEST_CASE("float PID step response with saturation follows double", "[pid][float]") {
  const int samples = 600;
  for (const bool tustin : {false, true}) {
    INFO((tustin ? "Tustin, back-calculation" : "backward Euler, clamping"));
    const std::vector<double> ud = step_response<double>(tustin, samples);
    const std::vector<float> uf = step_response<float>(tustin, samples);
    int saturated = 0;
    double worst = 0, largest = 0;
    for (int k = 0; k < samples; ++k) {
      const auto i = static_cast<std::size_t>(k);
      // About 16 roundings per sample in controller and plant (a rounded to float included),
      // relative to max|u| = u_max = 1.2; the loop is stable, so the errors at most add up.
      const double bound = 16.0 * eps * 1.2 * (k + 1);
      const double gap = std::abs(double(uf[i]) - ud[i]);
      CHECK(gap <= bound);
      worst = std::max(worst, gap / bound);
      largest = std::max(largest, gap);
      if (ud[i] == 1.2) {
        ++saturated;
        CHECK(uf[i] == 1.2f);  // the clamp returns the limit itself
      }
    }
    INFO("saturated samples " << saturated << ", largest gap " << largest << ", worst gap / bound "
                              << worst);
    CHECK(saturated >= 5);
    CHECK(std::abs(ud.back() - 1) < 1e-2);  // settled at u = y = r = 1
  }
}

TEST_CASE("float anti-windup at a held limit against the closed forms", "[pid][float]") {
  // y held at 0 with r = 1: e = 1, P = kp = 2 above u_max = 0.5 at every sample.
  ctrl::PidParams<float> p;
  p.kp = 2;
  p.ki = 1;
  p.u_max = 0.5f;
  const float h = 0.01f;
  const int samples = 300;
  const double s = double(p.ki * h);  // the integral step ki h e, as float computes it

  SECTION("back-calculation: I → I* = u_max − P + ki tt e geometrically") {
    p.anti_windup = ctrl::AntiWindup::BackCalculation;
    p.tt = 0.2f;
    auto pid = ctrl::Pid<float>::create(p);
    REQUIRE(pid.ok());
    // I_{k+1} = (I_k + s + g (u_max − P)) / (1 + g), g = h/tt: I_k = I* (1 − (1 + g)^{−k}).
    const double g = double(h / p.tt), I_star = s / g + 0.5 - 2.0;
    // Each step rounds about 4 times (relative to max(1, |I*|)); the map contracts by 1/(1 + g).
    const double bound = 4 * eps * (1 + g) / g * std::max(1.0, std::abs(I_star));
    double largest = 0;
    for (int k = 1; k <= samples; ++k) {
      const auto u = pid->update(1, 0, h);
      REQUIRE(u.ok());
      CHECK(u.value() == 0.5f);
      const double exact = I_star * (1 - std::pow(1 + g, -k));
      const double gap = std::abs(double(pid->integral()) - exact);
      CHECK(gap <= bound);
      largest = std::max(largest, gap);
    }
    INFO("largest gap " << largest << ", bound " << bound);
    CHECK(std::abs(pid->integral() - I_star) < 0.01);  // near the fixed point
  }
  SECTION("clamping: no integration into the limit, I stays 0 exactly") {
    auto pid = ctrl::Pid<float>::create(p);
    REQUIRE(pid.ok());
    for (int k = 0; k < samples; ++k)
      REQUIRE(pid->update(1, 0, h).value() == 0.5f);
    CHECK(pid->integral() == 0.0f);
  }
  SECTION("no anti-windup: I winds up as k ki h e") {
    p.anti_windup = ctrl::AntiWindup::None;
    auto pid = ctrl::Pid<float>::create(p);
    REQUIRE(pid.ok());
    for (int k = 1; k <= samples; ++k) {
      REQUIRE(pid->update(1, 0, h).value() == 0.5f);
      CHECK(std::abs(double(pid->integral()) - k * s) <= k * eps * k * s);  // k sums, each ε
    }
  }
}

TEST_CASE("float P control of an integrator reaches the closed form; no heap", "[pid][float]") {
  // ẋ = u sampled at h with u = kp (r − x) held: x_k = r (1 − (1 − kp h)^k) exactly.
  ctrl::PidParams<float> p;
  p.kp = 2;
  auto pid = ctrl::Pid<float>::create(p);
  REQUIRE(pid.ok());
  const float h = 0.01f, r = 1;
  float x = 0;
  double largest = 0;
  bool ok = true;
  const int samples = 500;
  const long allocations = ctrl_test::count_allocations([&] {
    for (int k = 1; k <= samples; ++k) {
      const auto u = pid->update(r, x, h);
      ok = ok && u.ok();
      x += h * u.value();
      const double exact = 1 - std::pow(1 - double(p.kp * h), k);
      // About 4 roundings per sample (kp h rounded once), and the loop contracts.
      largest = std::max(largest, std::abs(double(x) - exact) / (4 * eps * k));
    }
  });
  CHECK(ok);
  CHECK(allocations == 0);
  INFO("largest gap / bound " << largest);
  CHECK(largest <= 1);
  CHECK(std::abs(x - r) < 1e-4f);
}

TEST_CASE("float PID statuses: overflow and non-finite inputs", "[pid][float]") {
  ctrl::PidParams<float> p;
  p.kp = 10;
  p.ki = 1;
  auto pid = ctrl::Pid<float>::create(p);
  REQUIRE(pid.ok());
  REQUIRE(pid->update(1, 0, 0.1f).ok());
  const float u = pid->output();
  const float integral = pid->integral();
  // kp r = 1e39 overflows float (3.4e38), though r itself is finite: NumericalFailure, the state
  // unchanged and the previous output returned.
  const auto overflow = pid->update(1e38f, 0, 0.1f);
  CHECK(overflow.status() == ctrl::Status::NumericalFailure);
  CHECK(overflow.value() == u);
  CHECK(pid->integral() == integral);
  const auto nan = pid->update(1, std::numeric_limits<float>::quiet_NaN(), 0.1f);
  CHECK(nan.status() == ctrl::Status::InvalidInput);
  CHECK(nan.value() == u);
  CHECK(pid->update(1, 0, 0).status() == ctrl::Status::InvalidInput);
  p.tf = -1;
  CHECK(ctrl::Pid<float>::create(p).status() == ctrl::Status::InvalidInput);
}

TEST_CASE("a float Pid policy under simulate follows the double loop", "[pid][float]") {
  // PD with kp = kd = 4 on ẍ = u to r = 1 (test_pid_pid_closed_loop.cpp), sampled at 1 ms.
  const auto run = [](auto zero) {
    using T = decltype(zero);
    ctrl::PidParams<T> p;
    p.kp = 4;
    p.kd = 4;
    auto policy = ctrl::make_pid_policy(
        ctrl::Pid<T>::create(p).value(), T(1), [](const ctrl::Vector<T, 2>& x) { return x(0); },
        T(1e-3));
    auto sim = ctrl::simulate(ctrl::models::DoubleIntegrator{}, policy,
                              ctrl::Vector<T, 2>::Zero().eval(), T(3), T(1e-3), 1);
    REQUIRE(sim.ok());
    return sim.value();
  };
  const auto sd = run(0.0);
  const auto sf = run(0.0f);
  REQUIRE(sf.x.size() == sd.x.size());
  // The sampled derivative kd (y_k − y_{k−1})/h amplifies a difference δy of the measurements by
  // kd/h = 4000, so a float input may differ from double's by (kp + kd/h)|δy_k| + (kd/h)|δy_{k−1}|
  // for the states' own difference (the bound is nearly reached where consecutive differences
  // have opposite signs), plus the controller's roundings (16 ε max|u|, max|u| = 4).
  // The states round about 4 times per RK4 step, and the input's amplified rounding moves them by
  // h (2 kd/h) ε |x| per sample: (4 + 2 kd) ε max(1, |x|) per sample, at most added up.
  const double kp = 4, kd = 4, h = 1e-3;
  double largest_x = 0, largest_u = 0, worst_x = 0, worst_u = 0, worst_response = 0;
  for (std::size_t k = 0; k < sd.u.size(); ++k) {
    const double dy = std::abs(double(sf.x[k](0)) - sd.x[k](0));
    const double dy_prev = k == 0 ? 0.0 : std::abs(double(sf.x[k - 1](0)) - sd.x[k - 1](0));
    const double bound_u = (kp + kd / h) * dy + kd / h * dy_prev + 16 * eps * 4;
    const double gap_u = std::abs(double(sf.u[k](0)) - sd.u[k](0));
    CHECK(gap_u <= bound_u);
    const double bound_x = (4 + 2 * kd) * eps * double(k + 1);
    const double gap_x = (sf.x[k].cast<double>() - sd.x[k]).cwiseAbs().maxCoeff();
    CHECK(gap_x <= bound_x);
    largest_u = std::max(largest_u, gap_u);
    largest_x = std::max(largest_x, gap_x);
    worst_u = std::max(worst_u, gap_u / bound_u);
    worst_x = std::max(worst_x, gap_x / bound_x);
    // And the float loop is the book's response x(t) = 1 − (1 + 2t) e^{−2t}, to the O(h) lag of
    // the sampled derivative (the double test's 5e-3).
    const double t = sd.t[k];
    worst_response = std::max(worst_response,
                              std::abs(double(sf.x[k](0)) - (1 - (1 + 2 * t) * std::exp(-2 * t))));
  }
  INFO("largest gap: inputs " << largest_u << " (" << worst_u << " of the bound), states "
                              << largest_x << " (" << worst_x << " of the bound); response "
                              << worst_response);
  CHECK(worst_response < 5e-3);
  CHECK(largest_u > 1e3 * eps);  // the amplification is real: far above the controller's ε
}
