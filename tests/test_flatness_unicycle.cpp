// The unicycle as a flat system (Example 3.1.2): the flat map and its inverse, eq. 3.6 checked
// by AutoDiff, the v = 0 guard, exercise 5's cubic and its open-loop inputs, and the eq. 3.7
// tracking law's error dynamics.

#include "ctrl/flatness/unicycle.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/unicycle.hpp"
#include "support/allocation_counter.hpp"

using ctrl::Status;
using ctrl::UnicycleFlatness;
using V2 = ctrl::Vector<double, 2>;
using V4 = ctrl::Vector<double, 4>;

namespace {

const double kPi = std::acos(-1.0);

// Exercise 5: (x, y, v, θ) from (0, 0, 0.5, −π/2) to (5, 5, 0.5, −π/2) in tf = 25.
const V4 kStart(0, 0, 0.5, -kPi / 2);
const V4 kGoal(5, 5, 0.5, -kPi / 2);
constexpr double kTf = 25;

// ż of the unicycle as a functor of (x, u), padded to the state size so that linearize gives
// ∂ż/∂x; then z̈ = (∂ż/∂x) f(x, u) independently of eq. 3.6.
struct FlatVelocity {
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& s, const ctrl::Vector<T, 2>&) const {
    const auto z = UnicycleFlatness{}.flat_outputs(s);
    ctrl::Vector<T, 4> out;
    out << z(0, 1), z(1, 1), T(0), T(0);
    return out;
  }
};

}  // namespace

TEST_CASE("flat outputs and the state map are inverse for v > 0") {
  const UnicycleFlatness flat;
  for (double th : {-3.0, -kPi / 2, -0.4, 0.0, 1.2, 3.1}) {
    for (double v : {0.05, 0.5, 3.0}) {
      const V4 s(1.5, -2.0, v, th);
      const V4 back = flat.state(flat.flat_outputs(s));
      CHECK((back - s).norm() < 1e-14);
    }
  }
}

TEST_CASE("z-double-dot = J(theta, v) u (eq. 3.6), by AutoDiff of z-dot along the dynamics") {
  const UnicycleFlatness flat;
  const ctrl::models::Unicycle model;
  for (double th : {-2.5, -kPi / 2, 0.3, 2.0}) {
    for (double v : {-0.7, 0.2, 1.5}) {
      const V4 s(0.3, 0.1, v, th);
      const V2 u(0.4, -0.9);
      const auto lin = ctrl::linearize(FlatVelocity{}, s, u);
      const V2 zdd = (lin.A * model(s, u)).head<2>();
      CHECK((flat.jacobian(s) * u - zdd).norm() < 1e-14);
      // input() inverts J: J(θ, v) input(s, w) = w.
      const V2 w(-0.6, 1.1);
      const auto in = flat.input(s, w);
      CHECK_FALSE(in.guarded);
      CHECK((flat.jacobian(s) * in.u - w).norm() < 1e-14);
    }
  }
}

TEST_CASE("at v = 0 the input map is guarded: finite, flagged, a exact") {
  const UnicycleFlatness flat;  // min_speed = 0.01
  const V2 w(0.3, 0.4);
  for (double v : {0.0, 0.004, -0.004}) {
    const V4 s(0, 0, v, 0.5);
    const auto in = flat.input(s, w);
    CHECK(in.guarded);
    REQUIRE(in.u.allFinite());
    CHECK(in.u(0) == Approx(std::cos(0.5) * 0.3 + std::sin(0.5) * 0.4).epsilon(1e-15));
    const double v_used = v < 0 ? -0.01 : 0.01;
    CHECK(in.u(1) == Approx((-std::sin(0.5) * 0.3 + std::cos(0.5) * 0.4) / v_used).epsilon(1e-14));
  }
  // At ż = 0 the heading is undefined: state() returns v = 0 and θ = 0.
  const auto s0 = flat.state(ctrl::Matrix<double, 2, 2>::Zero().eval());
  CHECK(s0(2) == 0.0);
  CHECK(s0(3) == 0.0);
}

TEST_CASE("exercise 5: the cubic, its states and open-loop inputs") {
  const UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, kStart, kGoal, kTf);
  REQUIRE(traj.ok());
  // Boundary states are reproduced by β.
  const auto ref = ctrl::flat_reference<2>(traj.value());
  CHECK((ctrl::flat_feedforward(flat, ref(0.0)).x - kStart).norm() < 1e-12);
  CHECK((ctrl::flat_feedforward(flat, ref(kTf)).x - kGoal).norm() < 1e-12);
  // The inputs against a second derivation: v = |ż| so a = v̇ = (ẋẍ + ẏÿ)/v, and
  // θ = atan2(ẏ, ẋ) so ω = θ̇ = (ẋÿ − ẏẍ)/v².
  double v_min = 1e9;
  for (double t = 0; t <= kTf; t += 0.25) {
    const auto d = ref(t);
    const double xd = d(0, 1), yd = d(1, 1), xdd = d(0, 2), ydd = d(1, 2);
    const double v = std::hypot(xd, yd);
    v_min = std::min(v_min, v);
    const auto ff = ctrl::flat_feedforward(flat, d);
    CHECK_FALSE(ff.guarded);
    CHECK(ff.u(0) == Approx((xd * xdd + yd * ydd) / v).margin(1e-13));
    CHECK(ff.u(1) == Approx((xd * ydd - yd * xdd) / (v * v)).margin(1e-13));
  }
  CHECK(v_min > 0.1);  // the trajectory never stops, so J stays invertible along it
  CHECK(ctrl::flat_trajectory_between(flat, kStart, kGoal, 0.0).status() == Status::InvalidInput);
  CHECK(ctrl::flat_trajectory_between(flat, V4(V4::Constant(std::nan(""))), kGoal, kTf).status() ==
        Status::InvalidInput);
}

TEST_CASE("open-loop feedforward reaches the goal without disturbance, error O(dt)") {
  const UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, kStart, kGoal, kTf);
  REQUIRE(traj.ok());
  const auto ref = ctrl::flat_reference<2>(traj.value());
  auto final_error = [&](double dt) {
    // Sampled at the midpoint of each hold interval, the feedforward's hold error is O(dt²).
    auto open_loop = [&](double t, const V4&) {
      return ctrl::flat_feedforward(flat, ref(std::min(t + dt / 2, kTf))).u;
    };
    const auto sim = ctrl::simulate(ctrl::models::Unicycle{}, open_loop, kStart, kTf, dt);
    REQUIRE(sim.ok());
    return (sim->x.back().head<2>() - kGoal.head<2>()).norm();
  };
  const double e1 = final_error(0.05), e2 = final_error(0.025);
  CHECK(e1 < 1e-3);
  CHECK(e2 < e1 / 3);  // second order in dt
}

TEST_CASE("eq. 3.7 tracking: the position error obeys e'' + kd e' + kp e = 0") {
  const UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, kStart, kGoal, kTf);
  REQUIRE(traj.ok());
  auto tracker = ctrl::make_flat_tracker(flat, ctrl::flat_reference<2>(traj.value()));
  REQUIRE(tracker.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2)).ok());
  // Start displaced by e0 with the reference velocity: e(t) = e^{−t}(cos t + sin t) e0 for
  // kp = kd = 2 (roots −1 ± i, ė(0) = 0).
  const V2 e0(0.2, -0.1);
  V4 x0 = kStart;
  x0.head<2>() -= e0;
  const double dt = 1e-3, t_end = 6;
  const auto sim = ctrl::simulate(ctrl::models::Unicycle{}, tracker, x0, t_end, dt, 1);
  REQUIRE(sim.ok());
  const auto& ref = tracker.reference();
  double worst = 0;
  for (std::size_t k = 0; k < sim->t.size(); k += 100) {
    const double t = sim->t[k];
    const V2 e = ref(t).col(0) - sim->x[k].head<2>();
    const V2 expected = std::exp(-t) * (std::cos(t) + std::sin(t)) * e0;
    worst = std::max(worst, (e - expected).norm());
  }
  CHECK(worst < 2e-3 * e0.norm());
}

TEST_CASE("tracker limits, guard flag and failure paths") {
  const UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, kStart, kGoal, kTf);
  REQUIRE(traj.ok());
  auto tracker = ctrl::make_flat_tracker(flat, ctrl::flat_reference<2>(traj.value()));
  REQUIRE(tracker.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2)).ok());
  REQUIRE(tracker.set_input_limits(V2(-10, -1), V2(10, 1)).ok());

  // Far off the path and standing still: the guard acts and |ω| is limited to 1.
  const auto c = tracker.command(1.0, V4(3, -2, 0, 0));
  REQUIRE(c.ok());
  CHECK(c->guarded);
  CHECK(c->saturated);
  CHECK(std::abs(c->u(1)) == 1.0);
  // On the reference, the command is the feedforward.
  const auto on = ctrl::flat_feedforward(flat, tracker.reference()(3.0));
  const auto c_on = tracker.command(3.0, on.x);
  REQUIRE(c_on.ok());
  CHECK((c_on->u - on.u).norm() < 1e-14);
  CHECK_FALSE(c_on->guarded);
  CHECK_FALSE(c_on->saturated);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(tracker.command(nan, kStart).status() == Status::InvalidInput);
  CHECK(tracker.command(0.0, V4(0, nan, 0, 0)).status() == Status::InvalidInput);
  // The policy call never returns a non-finite input: on failure it applies the fall-back,
  // zero clamped to the limits (here |ω| <= 1 and a free, so zero).
  CHECK(tracker(0.0, V4(0, nan, 0, 0)).allFinite());
  CHECK(tracker(0.0, V4(0, nan, 0, 0)) == tracker.fallback_input());
  CHECK(tracker.fallback_input() == V2::Zero());
  CHECK(tracker.set_gains(ctrl::Matrix<double, 2, 2>::Constant(nan)).status() ==
        Status::InvalidInput);
  CHECK(tracker.gains()(0, 0) == 2.0);
  CHECK(tracker.set_input_limits(V2(1, 0), V2(0, 0)).status() == Status::InvalidInput);
  CHECK(tracker.set_input_limits(V2(nan, 0), V2(0, 0)).status() == Status::InvalidInput);

  // A reference that is not finite.
  auto bad_ref = ctrl::make_flat_tracker(flat, [](double) {
    return ctrl::Matrix<double, 2, 3>::Constant(std::numeric_limits<double>::infinity());
  });
  CHECK(bad_ref.command(0.0, kStart).status() == Status::InvalidInput);
  // Without the guard (min_speed = 0) the input map divides by zero; `command` reports it, and
  // the policy applies the finite fall-back (zero), so the unicycle, at rest, stays where it is.
  UnicycleFlatness unguarded;
  unguarded.min_speed = 0;
  auto raw = ctrl::make_flat_tracker(unguarded, ctrl::flat_reference<2>(traj.value()));
  REQUIRE(raw.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2)).ok());
  CHECK(raw.command(0.0, V4(1, 1, 0, 0)).status() == Status::NumericalFailure);
  const auto sim = ctrl::simulate(ctrl::models::Unicycle{}, raw, V4(1, 1, 0, 0), 1.0, 0.1);
  REQUIRE(sim.ok());
  for (const V2& u : sim->u)
    CHECK(u == V2::Zero());
  CHECK(sim->x.back() == V4(1, 1, 0, 0));
  // With limits that exclude zero the fall-back is the nearest admissible input.
  REQUIRE(raw.set_input_limits(V2(0.5, -1), V2(1, 1)).ok());
  CHECK(raw(0.0, V4(1, 1, 0, 0)) == V2(0.5, 0));
}

TEST_CASE("tracker command allocates nothing") {
  const UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, kStart, kGoal, kTf);
  REQUIRE(traj.ok());
  auto tracker = ctrl::make_flat_tracker(flat, ctrl::flat_reference<2>(traj.value()));
  REQUIRE(tracker.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2)).ok());
  V4 x = kStart;
  double sum = 0;
  const long n = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 200; ++k) {
      const V2 u = tracker(0.1 * k, x);
      sum += u.sum();
      x(0) += 0.01;
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
}
