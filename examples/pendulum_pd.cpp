// Exercise 1 of chapter 3: PD control of the inverted pendulum (m = l = 1, g = 9.81) with
// u = −10 θ − 0.5 θ̇. Prints the closed-loop Jacobian's eigenvalues by AutoDiff for a few gain
// pairs, simulates the nonlinear closed loop for 30 s from θ0 = 80° (the state-feedback PD, and
// ctrl::Pid sampling θ only, its derivative filtered), and writes pendulum_pd.csv.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/pendulum.hpp"
#include "ctrl/pid/pid.hpp"

namespace {

// ẋ = f(x, pd(x) + v) with the regulation error e = 0 − θ, ė = −θ̇ (eq. 3.3 with ki = 0).
struct PdClosedLoop {
  double kp, kd;
  ctrl::models::Pendulum plant;
  template <class T>
  ctrl::Vector<T, 2> operator()(const ctrl::Vector<T, 2>& x, const ctrl::Vector<T, 1>& v) const {
    ctrl::Vector<T, 1> u;
    u(0) = ctrl::pid_law(kp, 0.0, kd, T(-x(0)), T(0), T(-x(1))) + v(0);
    return plant(x, u);
  }
};

struct Eigen2 {
  std::complex<double> a, b;
};

Eigen2 closed_loop_eigenvalues(double kp, double kd) {
  const PdClosedLoop loop{kp, kd, {}};
  const auto lin = ctrl::linearize(loop, ctrl::Vector<double, 2>::Zero().eval(),
                                   ctrl::Vector<double, 1>::Zero().eval());
  const auto es = ctrl::eigenvalues(lin.A);
  return {es.value()(0), es.value()(1)};
}

std::string show(std::complex<double> z) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.4f %+.4fi", z.real(), z.imag());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const double pi = std::acos(-1.0);
  const ctrl::models::Pendulum pendulum;  // m = l = 1, g = 9.81
  const double kp = 10, kd = 0.5;

  std::printf("PD on the inverted pendulum, u = -kp theta - kd theta_dot\n");
  std::printf("closed-loop Jacobian at the upright, by AutoDiff through model and controller:\n");
  const double gains[][2] = {{kp, kd}, {20, 5}, {9, 0.5}, {10, 0}};
  for (const auto& g : gains) {
    const Eigen2 ev = closed_loop_eigenvalues(g[0], g[1]);
    const double re = std::max(ev.a.real(), ev.b.real());
    const char* verdict = re < -1e-12 ? "stable" : re > 1e-12 ? "unstable" : "marginal (undamped)";
    std::printf("  kp = %5.2f  kd = %4.2f   lambda = %s, %s   %s\n", g[0], g[1], show(ev.a).c_str(),
                show(ev.b).c_str(), verdict);
  }
  // Closed form for m = l = 1: θ̈ = (g − kp) θ − kd θ̇, λ = −kd/2 ± ½√(kd² − 4(kp − g)).
  const std::complex<double> root = std::sqrt(std::complex<double>(kd * kd - 4 * (kp - 9.81)));
  std::printf("  closed form for kp = 10, kd = 0.5: %s, %s\n", show(-kd / 2 + root / 2.0).c_str(),
              show(-kd / 2 - root / 2.0).c_str());

  // The nonlinear closed loop from θ0 = 80°, 30 s, controller at 100 Hz.
  const ctrl::Vector<double, 2> x0(80 * pi / 180, 0);
  const double t_final = 30, dt = 0.01;
  auto pd = [&](double, const ctrl::Vector<double, 2>& x) {
    return ctrl::Vector<double, 1>(ctrl::pid_law(kp, 0.0, kd, -x(0), 0.0, -x(1)));
  };
  const auto sim = ctrl::simulate(pendulum, pd, x0, t_final, dt);
  // The same gains in ctrl::Pid, which sees only θ: derivative on measurement, filtered with
  // N = 20 (tf = kd/(kp N)).
  ctrl::PidParams<double> p;
  p.kp = kp;
  p.kd = kd;
  p.tf = ctrl::derivative_time_constant(kp, kd, 20.0).value();
  // As a policy (t, x) for simulate: setpoint 0, measurement θ = x(0), sampled every dt.
  auto sampled = ctrl::make_pid_policy(
      ctrl::Pid<double>::create(p).value(), 0.0,
      [](const ctrl::Vector<double, 2>& x) { return x(0); }, dt);
  const auto sim_pid = ctrl::simulate(pendulum, sampled, x0, t_final, dt);
  if (!sim.ok() || !sim_pid.ok()) {
    std::printf("simulation failed: %s / %s\n", sim.message(), sim_pid.message());
    return 1;
  }

  std::ofstream csv(dir + "/pendulum_pd.csv");
  csv << "t,theta,theta_dot,u,theta_pid,theta_dot_pid,u_pid\n";
  const auto& a = sim.value();
  const auto& b = sim_pid.value();
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    const std::size_t ku = std::min(k, a.u.size() - 1);
    csv << a.t[k] << ',' << a.x[k](0) << ',' << a.x[k](1) << ',' << a.u[ku](0) << ',' << b.x[k](0)
        << ',' << b.x[k](1) << ',' << b.u[ku](0) << '\n';
  }
  double peak_u = 0;
  for (const auto& u : a.u)
    peak_u = std::max(peak_u, std::abs(u(0)));
  std::printf("nonlinear closed loop from theta0 = 80 deg over %.0f s:\n", t_final);
  std::printf("  state-feedback PD: |theta(30)| = %.2e rad, peak |u| = %.2f N m\n",
              std::abs(a.x.back()(0)), peak_u);
  std::printf("  ctrl::Pid (theta only, filtered derivative): |theta(30)| = %.2e rad\n",
              std::abs(b.x.back()(0)));
  std::printf("wrote %s/pendulum_pd.csv\n", dir.c_str());
  return 0;
}
