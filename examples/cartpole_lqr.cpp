// Exercise 2, parts 1–3: LQR balancing of the cart-pole (mp = 2, mc = 10, l = 1, g = 9.81).
// The Euler-discretized dynamics (dt = 0.1) are linearized at the upright state s̄ = (0, π, 0, 0),
// ū = 0; P and K come from iterating the Riccati recursion from P = 0 until
// max|P_k − P_{k−1}| < 1e-4 and from dare, with Q = I₄, R = 1. The nonlinear continuous
// cart-pole is then simulated under u = −K(s − s̄) sampled at 10 Hz from s = (0, 3π/4, 0, 0).
// Writes cartpole_lqr.csv and prints its path.

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/finite_horizon.hpp"
#include "ctrl/model/discretize.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/cartpole.hpp"

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : ".";
  using S = ctrl::Vector<double, 4>;
  using U = ctrl::Vector<double, 1>;
  const ctrl::models::CartPole plant;
  const double dt = 0.1;
  const auto euler = ctrl::discretize(plant, dt, ctrl::Integrator::Euler);
  const S s_bar(0.0, M_PI, 0.0, 0.0);
  const U u_bar = U::Zero();
  const auto lin = ctrl::linearize(euler, s_bar, u_bar);

  // Part 1's closed form: A = I + dt f_s, B = dt f_u at the upright state.
  const auto& p = plant.params;
  ctrl::Matrix<double, 4, 4> fs = ctrl::Matrix<double, 4, 4>::Zero();
  fs(0, 2) = fs(1, 3) = 1.0;
  fs(2, 1) = p.mp * p.g / p.mc;
  fs(3, 1) = (p.mc + p.mp) * p.g / (p.mc * p.l);
  ctrl::Matrix<double, 4, 1> fu(0.0, 0.0, 1.0 / p.mc, 1.0 / (p.mc * p.l));
  const ctrl::Matrix<double, 4, 4> A_closed = ctrl::Matrix<double, 4, 4>::Identity() + dt * fs;
  const ctrl::Matrix<double, 4, 1> B_closed = dt * fu;
  std::printf("linearization vs part 1's closed form: max error A %.1e, B %.1e\n",
              (lin.A - A_closed).cwiseAbs().maxCoeff(), (lin.B - B_closed).cwiseAbs().maxCoeff());

  const ctrl::Matrix<double, 4, 4> Q = ctrl::Matrix<double, 4, 4>::Identity();
  const ctrl::Matrix<double, 1, 1> R = ctrl::Matrix<double, 1, 1>::Identity();
  const auto iterated =
      ctrl::iterate_riccati(lin.A, lin.B, Q, R, ctrl::Matrix<double, 4, 4>::Zero(), 1e-4);
  const auto exact = ctrl::dare(lin.A, lin.B, Q, R);
  if (!iterated.ok() || !exact.ok()) {
    std::printf("design failed: %s / %s\n", iterated.message(), exact.message());
    return 1;
  }
  const auto& Ki = iterated->K;
  const ctrl::Matrix<double, 4, 4>& Pd = exact.value();
  const ctrl::Matrix<double, 1, 4> Kd =
      (R + lin.B.transpose() * Pd * lin.B).inverse() * lin.B.transpose() * Pd * lin.A;  // (3.23)
  std::printf(
      "Riccati iteration from P = 0 (%ld iterations, tol 1e-4): K = [%.2f, %.2f, %.2f, %.2f]\n",
      static_cast<long>(iterated->iterations), Ki(0), Ki(1), Ki(2), Ki(3));
  std::printf("dare:                                            K = [%.2f, %.2f, %.2f, %.2f]\n",
              Kd(0), Kd(1), Kd(2), Kd(3));
  std::printf(
      "max |K_iter - K_dare| = %.1e, max |P_iter - P_dare| = %.1e (u = -K s~; the "
      "exercise's u = K s~ has the opposite sign)\n",
      (Ki - Kd).cwiseAbs().maxCoeff(), (iterated->P - Pd).cwiseAbs().maxCoeff());

  const S s0(0.0, 3.0 * M_PI / 4.0, 0.0, 0.0);
  const auto policy = [&](double, const S& s) -> U { return -Kd * (s - s_bar); };
  const auto sim = ctrl::simulate(plant, policy, s0, 30.0, dt, 20);
  if (!sim.ok()) {
    std::printf("simulation failed: %s\n", sim.message());
    return 1;
  }
  const std::string csv_path = out_dir + "/cartpole_lqr.csv";
  std::ofstream csv(csv_path);
  csv << "t,x,theta,xdot,thetadot,u\n";
  const auto& tr = sim.value();
  double peak_u = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double u = k < tr.u.size() ? tr.u[k](0) : tr.u.back()(0);
    peak_u = std::max(peak_u, std::abs(u));
    csv << tr.t[k] << ',' << tr.x[k](0) << ',' << tr.x[k](1) << ',' << tr.x[k](2) << ','
        << tr.x[k](3) << ',' << u << '\n';
  }
  const S e = tr.x.back() - s_bar;
  std::printf(
      "from s0 = (0, 3pi/4, 0, 0) at 10 Hz: s(30) - s_bar = (%.1e, %.1e, %.1e, %.1e), "
      "peak |u| = %.1f N\n",
      e(0), e(1), e(2), e(3), peak_u);
  if (!csv) {
    std::printf("could not write %s\n", csv_path.c_str());
    return 1;
  }
  std::printf("wrote %s\n", csv_path.c_str());
  return 0;
}
