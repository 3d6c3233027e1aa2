// Exercise 5 of chapter 3: flatness-based trajectory tracking for the dynamically extended
// unicycle. A cubic flat-output trajectory from (x, y, v, θ) = (0, 0, 0.5, −π/2) to
// (5, 5, 0.5, −π/2) in tf = 25 s (501 samples), its open-loop inputs a(t), ω(t), and the same
// seeded disturbance applied to an open-loop and a closed-loop (eq. 3.7, kp = kd = 2, |ω| ≤ 1)
// run. Writes unicycle_tracking.csv and prints the final position errors.
//
// Disturbance, as in the exercise: Gaussian noise of variance 0.2 on v and on ω, drawn once
// per sample (std::mt19937, seed 42) and held over it. The noise on ω is added to the applied
// input; the noise n_v on v enters the kinematics, ẋ = (v + n_v) cos θ, ẏ = (v + n_v) sin θ,
// as an ẋ offset (the speed state itself is not perturbed, as when v is an actuator command).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/flatness/unicycle.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/unicycle.hpp"

int main(int argc, char** argv) {
  using V2 = ctrl::Vector<double, 2>;
  using V4 = ctrl::Vector<double, 4>;
  const std::string dir = argc > 1 ? argv[1] : ".";
  const double pi = std::acos(-1.0);
  const double tf = 25;
  const int samples = 500;  // 501 sample times
  const double dt = tf / samples;
  const V4 start(0, 0, 0.5, -pi / 2), goal(5, 5, 0.5, -pi / 2);

  const ctrl::UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, start, goal, tf);
  if (!traj.ok()) {
    std::printf("trajectory failed: %s\n", traj.message());
    return 1;
  }
  const auto reference = ctrl::flat_reference<2>(traj.value());
  // The polynomials with their signs; coefficients below 1e-12 of the largest one are rounding
  // (cos(-pi/2) = 6.1e-17, say) and are left out.
  const auto& c = traj->coefficients();
  const double scale = c.cwiseAbs().maxCoeff();
  auto polynomial = [&](ctrl::Index col) {
    std::string text;
    for (ctrl::Index i = 0; i < c.rows(); ++i) {
      const double v = c(i, col);
      if (std::abs(v) <= 1e-12 * scale) continue;
      char term[48];
      std::snprintf(term, sizeof term,
                    i == 0   ? "%.6g"
                    : i == 1 ? "%.6g t"
                             : "%.6g t^%d",
                    std::abs(v), static_cast<int>(i));
      text += text.empty() ? (v < 0 ? "-" : "") : (v < 0 ? " - " : " + ");
      text += term;
    }
    return text.empty() ? std::string("0") : text;
  };
  std::printf("cubic flat outputs: x_d(t) = %s\n", polynomial(0).c_str());
  std::printf("                    y_d(t) = %s\n", polynomial(1).c_str());

  // The seeded noise, one (n_v, n_omega) pair per sample, shared by both runs.
  std::mt19937 rng(42);
  std::normal_distribution<double> normal(0.0, std::sqrt(0.2));
  std::vector<V2> noise(samples);
  for (auto& n : noise) {
    n(0) = normal(rng);  // drawn in sequence: n_v first, then n_omega
    n(1) = normal(rng);
  }
  auto disturbance = [&](ctrl::Index k, double, V4& x, V2& u, V4& w) {
    const V2 n = noise[static_cast<std::size_t>(k)];
    w(0) = n(0) * std::cos(x(3));
    w(1) = n(0) * std::sin(x(3));
    u(1) += n(1);
  };

  auto open_loop = [&](double t, const V4&) {
    return ctrl::flat_feedforward(flat, reference(t)).u;
  };
  auto tracker = ctrl::make_flat_tracker(flat, reference);
  tracker.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2));
  const double inf = std::numeric_limits<double>::infinity();
  tracker.set_input_limits(V2(-inf, -1), V2(inf, 1));
  int guarded = 0, saturated = 0, failed = 0;
  auto closed_loop = [&](double t, const V4& x) {
    const auto cmd = tracker.command(t, x);
    if (!cmd.ok()) {
      ++failed;  // the command's input is then the tracker's finite fall-back
      return cmd->u;
    }
    guarded += cmd->guarded;
    saturated += cmd->saturated;
    return cmd->u;
  };

  const ctrl::models::Unicycle model;
  const auto ideal = ctrl::simulate(model, open_loop, start, tf, dt);
  const auto ol = ctrl::simulate(model, open_loop, start, tf, dt, 10, disturbance);
  const auto cl = ctrl::simulate(model, closed_loop, start, tf, dt, 10, disturbance);
  if (!ideal.ok() || !ol.ok() || !cl.ok()) {
    std::printf("simulation failed: %s %s %s\n", ideal.message(), ol.message(), cl.message());
    return 1;
  }

  std::ofstream csv(dir + "/unicycle_tracking.csv");
  // a_cl and omega_cl are the inputs as applied: the command plus the noise on omega.
  csv << "t,x_d,y_d,v_d,theta_d,a_d,omega_d,x_ol,y_ol,v_ol,theta_ol,x_cl,y_cl,v_cl,theta_cl,"
         "a_cl,omega_cl\n";
  double worst_cl = 0;
  for (std::size_t k = 0; k <= static_cast<std::size_t>(samples); ++k) {
    const double t = cl->t[k];
    const auto ff = ctrl::flat_feedforward(flat, reference(t));
    const std::size_t ku = std::min(k, cl->u.size() - 1);
    const V4& xo = ol->x[k];
    const V4& xc = cl->x[k];
    worst_cl = std::max(worst_cl, (xc.head<2>() - ff.x.head<2>()).norm());
    csv << t << ',' << ff.x(0) << ',' << ff.x(1) << ',' << ff.x(2) << ',' << ff.x(3) << ','
        << ff.u(0) << ',' << ff.u(1) << ',' << xo(0) << ',' << xo(1) << ',' << xo(2) << ',' << xo(3)
        << ',' << xc(0) << ',' << xc(1) << ',' << xc(2) << ',' << xc(3) << ',' << cl->u[ku](0)
        << ',' << cl->u[ku](1) << '\n';
  }

  const double e_ideal = (ideal->x.back().head<2>() - goal.head<2>()).norm();
  const double e_ol = (ol->x.back().head<2>() - goal.head<2>()).norm();
  const double e_cl = (cl->x.back().head<2>() - goal.head<2>()).norm();
  std::printf("final position error, goal (5, 5), tf = %.0f s, dt = %.2f s:\n", tf, dt);
  std::printf("  open loop, no disturbance:  %.4f m\n", e_ideal);
  std::printf("  open loop, disturbed:       %.4f m  (misses)\n", e_ol);
  std::printf("  closed loop, disturbed:     %.4f m  (tracks; largest error on the way %.3f m)\n",
              e_cl, worst_cl);
  std::printf("  closed loop: |omega| limit active on %d of %d samples, v guard on %d\n", saturated,
              samples, guarded);
  if (failed > 0) std::printf("  closed loop: the tracker failed on %d samples\n", failed);
  std::printf("wrote %s/unicycle_tracking.csv\n", dir.c_str());
  return 0;
}
