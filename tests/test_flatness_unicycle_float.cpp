// The unicycle's flat tracker in single precision (exercise 5, eq. 3.7): the cubic between the
// exercise's states against its closed form (the cubic Hermite interpolant), the feedforward input
// map against a = (ẋẍ + ẏÿ)/v, ω = (ẋÿ − ẏẍ)/v², and the closed loop from a displaced start
// against the same loop in double and against the error dynamics e'' + kd e' + kp e = 0.
//
// What float reaches (measured; each bound is stated where it is checked):
// - The fitted cubic and its first two derivatives: within 3.7e-3 of the bound
//   2 (κ∞ + 4) ε_float Σ_i |c_i| i!/(i−k)! tf^{i−k}, κ∞ = 54 the condition number of the
//   scaled boundary-condition matrix (largest gap 2.3e-6 in z, whose scale is 5).
// - The input map: within 0.12 of the bound 8 ε_float |z̈| max(1, 1/v).
// - 6 s of closed loop at 1 kHz: the float states stay within 2.1e-6 of double's, 1.6e-2 of the
//   bound 4 ε_float max|x| per sample so far; the float position error follows the error
//   dynamics to 2.9e-4 |e0| (the double test's bound, the 1 ms hold's error, is 2e-3 |e0|).
//
// A float tracker takes its gains from unicycle_tracking_gains<float>; the function returned
// double gains only, which a FlatTracker<float> could not take (Eigen refuses mixed scalars).

#include "ctrl/flatness/unicycle.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/model/simulate.hpp"
#include "ctrl/models/unicycle.hpp"
#include "support/allocation_counter.hpp"

namespace {

constexpr double eps = std::numeric_limits<float>::epsilon();
const double kPi = std::acos(-1.0);

// Exercise 5: (x, y, v, θ) from (0, 0, 0.5, −π/2) to (5, 5, 0.5, −π/2) in tf = 25, in scalar T.
template <typename T>
ctrl::Vector<T, 4> start() {
  return ctrl::Vector<T, 4>(T(0), T(0), T(0.5), T(-kPi / 2));
}
template <typename T>
ctrl::Vector<T, 4> goal() {
  return ctrl::Vector<T, 4>(T(5), T(5), T(0.5), T(-kPi / 2));
}
constexpr float kTf = 25;

// The tracker of eq. 3.7 (kp = kd = 2 on both outputs) along exercise 5's cubic, in scalar T.
template <typename T>
auto make_tracker() {
  const ctrl::UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, start<T>(), goal<T>(), T(kTf));
  REQUIRE(traj.ok());
  auto tracker = ctrl::make_flat_tracker<T>(flat, ctrl::flat_reference<2>(traj.value()));
  REQUIRE(tracker.set_gains(ctrl::unicycle_tracking_gains<T>(2, 2, 2, 2)).ok());
  return tracker;
}

}  // namespace

TEST_CASE("float exercise 5 cubic and feedforward against their closed forms",
          "[flatness][float]") {
  const ctrl::UnicycleFlatness flat;
  const auto tracker = make_tracker<float>();
  const auto& ref = tracker.reference();
  // The closed form in double from the float boundary data: per output, with p, ṗ at 0 and tf
  // (T = tf), c0 = p0, c1 = ṗ0, c2 = (3(pf − p0) − (2ṗ0 + ṗf) T)/T², c3 = (2(p0 − pf) +
  // (ṗ0 + ṗf) T)/T³.
  const Eigen::Vector4d s0 = start<float>().cast<double>(), sf = goal<float>().cast<double>();
  const double T = kTf;
  Eigen::Matrix<double, 4, 2> c;  // row i multiplies t^i
  for (int j = 0; j < 2; ++j) {
    const double p0 = s0(j), pf = sf(j);
    const double v0 = j == 0 ? s0(2) * std::cos(s0(3)) : s0(2) * std::sin(s0(3));
    const double vf = j == 0 ? sf(2) * std::cos(sf(3)) : sf(2) * std::sin(sf(3));
    c(0, j) = p0;
    c(1, j) = v0;
    c(2, j) = (3 * (pf - p0) - (2 * v0 + vf) * T) / (T * T);
    c(3, j) = (2 * (p0 - pf) + (v0 + vf) * T) / (T * T * T);
  }
  // The float fit solves the 4 × 4 system in τ = t/T, rows (z(0), z(T), ż(0), ż(T)) =
  // [[1,0,0,0], [1,1,1,1], [0,1,0,0], [0,1,2,3]], κ∞ = ‖M‖∞ ‖M⁻¹‖∞ = 6 · 9 = 54; Horner and the
  // rescaling add about 4 roundings. The scale of derivative k is Σ_i |c_i| i!/(i−k)! T^{i−k}.
  const double kappa = 54;
  double worst_z = 0, worst_u = 0, largest_z = 0;
  for (float t = 0; t <= kTf; t += 0.25f) {
    const ctrl::Matrix<float, 2, 3> d = ref(t);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 2; ++j) {
        double exact = 0, scale = 0;
        for (int i = k; i < 4; ++i) {
          double falling = 1;
          for (int m = 0; m < k; ++m)
            falling *= i - m;
          exact += c(i, j) * falling * std::pow(double(t), i - k);
          scale += std::abs(c(i, j)) * falling * std::pow(T, i - k);
        }
        const double bound = 2 * (kappa + 4) * eps * scale;
        const double gap = std::abs(double(d(j, k)) - exact);
        CHECK(gap <= bound);
        worst_z = std::max(worst_z, gap / bound);
        if (k == 0) largest_z = std::max(largest_z, gap);
      }
    }
    // The input map in float against the two-line derivation in double at the same reference.
    const Eigen::Matrix<double, 2, 3> dd = d.cast<double>();
    const double xd = dd(0, 1), yd = dd(1, 1), xdd = dd(0, 2), ydd = dd(1, 2);
    const double v = std::hypot(xd, yd);
    const auto ff = ctrl::flat_feedforward(flat, d);
    CHECK_FALSE(ff.guarded);
    // atan2, cos and sin round about once each, and the products and sums a few more times.
    const double bound = 8 * eps * std::hypot(xdd, ydd) * std::max(1.0, 1 / v);
    const double gap = std::max(std::abs(ff.u(0) - (xd * xdd + yd * ydd) / v),
                                std::abs(ff.u(1) - (xd * ydd - yd * xdd) / (v * v)));
    CHECK(gap <= bound);
    worst_u = std::max(worst_u, gap / bound);
  }
  INFO("worst gap / bound: cubic " << worst_z << " (largest gap in z " << largest_z
                                   << "), input map " << worst_u);
  CHECK(worst_z < 1);
}

TEST_CASE("float eq. 3.7 tracking follows the double closed loop and the error dynamics",
          "[flatness][float]") {
  auto tf = make_tracker<float>();
  auto td = make_tracker<double>();
  const Eigen::Vector2d e0(0.2, -0.1);
  ctrl::Vector<float, 4> x0f = start<float>();
  x0f.head<2>() -= e0.cast<float>();
  const ctrl::Vector<double, 4> x0d = x0f.cast<double>();
  const float dt = 1e-3f;
  const auto sf = ctrl::simulate(ctrl::models::Unicycle{}, tf, x0f, 6.0f, dt, 1);
  const auto sd = ctrl::simulate(ctrl::models::Unicycle{}, td, x0d, 6.0, double(dt), 1);
  REQUIRE(sf.ok());
  REQUIRE(sd.ok());
  REQUIRE(sf->x.size() == sd->x.size());
  double max_x = 0;
  for (const auto& x : sd->x)
    max_x = std::max(max_x, x.cwiseAbs().maxCoeff());
  double worst = 0, largest = 0, worst_dynamics = 0;
  for (std::size_t k = 0; k < sf->x.size(); ++k) {
    // Each sample rounds the command and the RK4 step a few times (4 ε max|x|); the loop is
    // stable, so the errors at most add up.
    const double bound = 4 * eps * max_x * double(k + 1);
    const double gap = (sf->x[k].cast<double>() - sd->x[k]).cwiseAbs().maxCoeff();
    CHECK(gap <= bound);
    worst = std::max(worst, gap / bound);
    largest = std::max(largest, gap);
    if (k % 100 == 0) {
      // e(t) = e^{−t}(cos t + sin t) e0 for kp = kd = 2 (roots −1 ± i, ė(0) = 0), the bound of
      // the double test (the hold's O(dt) error) plus the float gap just checked.
      const double t = sd->t[k];
      const Eigen::Vector2d e =
          tf.reference()(sf->t[k]).col(0).cast<double>() - sf->x[k].head<2>().cast<double>();
      const Eigen::Vector2d expected = std::exp(-t) * (std::cos(t) + std::sin(t)) * e0;
      const double miss = (e - expected).norm();
      CHECK(miss < 2e-3 * e0.norm() + 2 * bound);
      worst_dynamics = std::max(worst_dynamics, miss / e0.norm());
    }
  }
  INFO("largest state gap " << largest << ", worst gap / bound " << worst
                            << ", worst error-dynamics miss / |e0| " << worst_dynamics);
  CHECK(largest > 0);
  CHECK(worst < 1);
}

TEST_CASE("float tracker command allocates nothing", "[flatness][float][alloc]") {
  const auto tracker = make_tracker<float>();
  ctrl::Vector<float, 4> x = start<float>();
  float sum = 0;
  const long n = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 200; ++k) {
      sum += tracker(0.1f * float(k), x).sum();
      x(0) += 0.01f;
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
}
