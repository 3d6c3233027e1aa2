// Exercise 2, part 4: LQR tracking of x̄(t) = a sin(2πt/T) (a = 10, T = 10) with the pendulum
// kept upright (θ̄ = π, ū = 0), starting upright at s(0) = (0, π, 0, 0), on the nonlinear
// continuous cart-pole sampled at 10 Hz. The tracking policy u = ū_t − K_t (s − s̄_t) (eq. 3.38,
// returned as an AffinePolicy) linearizes the Euler map (dt = 0.1) along s̄ (eq. 3.44; along this
// reference the Jacobians are those of the upright state) with terminal weight the DARE solution,
// for Q = I and Q = 10 I; a third run with Q = 10 I also feeds the reference's defects
// c_t = f(s̄_t, ū_t) − s̄_{t+1} forward (eq. 3.28, folded into the policy's nominal input), which
// the plain design ignores. Prints the RMS tracking error of each state and the path of the CSV
// file it writes, cartpole_tracking.csv.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/tracking.hpp"
#include "ctrl/model/discretize.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/cartpole.hpp"

namespace {
using S = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 1>;
using M4 = ctrl::Matrix<double, 4, 4>;

const double kA = 10.0, kT = 10.0, kDt = 0.1, kTf = 30.0;

S reference(double t) {
  const double w = 2.0 * M_PI / kT;
  return S(kA * std::sin(w * t), M_PI, kA * w * std::cos(w * t), 0.0);
}
}  // namespace

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : ".";
  const ctrl::models::CartPole plant;
  const auto euler = ctrl::discretize(plant, kDt, ctrl::Integrator::Euler);
  const int N = static_cast<int>(std::lround(kTf / kDt));
  std::vector<S, Eigen::aligned_allocator<S>> s_bar;
  std::vector<U, Eigen::aligned_allocator<U>> u_bar(static_cast<std::size_t>(N), U::Zero());
  for (int k = 0; k <= N; ++k)
    s_bar.push_back(reference(k * kDt));
  const auto upright = ctrl::linearize(euler, S(0.0, M_PI, 0.0, 0.0), U::Zero().eval());
  const ctrl::Matrix<double, 1, 1> R = ctrl::Matrix<double, 1, 1>::Identity();

  struct Case {
    const char* name;
    double q;
    bool defects;
  };
  const Case cases[] = {{"Q=I", 1.0, false}, {"Q=10I", 10.0, false}, {"Q=10I+defects", 10.0, true}};
  std::vector<ctrl::Trajectory<double, 4, 1>> runs;
  const S s0(0.0, M_PI, 0.0, 0.0);
  std::printf(
      "RMS tracking error over %.0f s    x [m]    theta [rad]  xdot [m/s]  thetadot [rad/s]\n",
      kTf);
  for (const Case& c : cases) {
    const M4 Q = c.q * M4::Identity();
    const auto Pf = ctrl::dare(upright.A, upright.B, Q, R);
    if (!Pf.ok()) {
      std::printf("dare failed: %s\n", Pf.message());
      return 1;
    }
    ctrl::TrackingOptions<double> options;
    options.account_for_defects = c.defects;
    const auto policy = ctrl::tracking_lqr(euler, s_bar, u_bar, kDt, Q, R, Pf.value(), options);
    if (!policy.ok()) {
      std::printf("tracking design failed: %s\n", policy.message());
      return 1;
    }
    const auto sim = ctrl::simulate(plant, policy.value(), s0, kTf, kDt, 20);
    if (!sim.ok()) {
      std::printf("simulation failed: %s\n", sim.message());
      return 1;
    }
    S sq = S::Zero();
    for (std::size_t k = 0; k < sim->t.size(); ++k)
      sq += (sim->x[k] - reference(sim->t[k])).cwiseAbs2();
    const S rms = (sq / double(sim->t.size())).cwiseSqrt();
    std::printf("%-16s                 %8.3f %12.4f %11.3f %12.4f\n", c.name, rms(0), rms(1),
                rms(2), rms(3));
    runs.push_back(sim.value());
  }
  const std::string csv_path = out_dir + "/cartpole_tracking.csv";
  std::ofstream csv(csv_path);
  csv << "t,x_ref,theta_ref,xdot_ref,thetadot_ref";
  for (const char* tag : {"q1", "q10", "q10ff"})
    for (const char* v : {"x", "theta", "xdot", "thetadot", "u"})
      csv << ',' << v << '_' << tag;
  csv << '\n';
  for (std::size_t k = 0; k < runs[0].t.size(); ++k) {
    const S r = reference(runs[0].t[k]);
    csv << runs[0].t[k] << ',' << r(0) << ',' << r(1) << ',' << r(2) << ',' << r(3);
    for (const auto& run : runs) {
      const double u = k < run.u.size() ? run.u[k](0) : run.u.back()(0);
      csv << ',' << run.x[k](0) << ',' << run.x[k](1) << ',' << run.x[k](2) << ',' << run.x[k](3)
          << ',' << u;
    }
    csv << '\n';
  }
  if (!csv) {
    std::printf("could not write %s\n", csv_path.c_str());
    return 1;
  }
  std::printf("wrote %s\n", csv_path.c_str());
  return 0;
}
