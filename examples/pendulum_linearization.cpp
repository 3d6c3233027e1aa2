// Example 3.3.1: linearize the inverted pendulum at upright, show the unstable eigenvalue, and
// simulate the uncontrolled fall from a small tilt next to the linear model's prediction.
//
// Usage: pendulum_linearization [output_dir]   (writes pendulum_linearization.csv)

#include <cmath>
#include <cstdio>
#include <ctrl/linalg/eigenvalues.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/linearize.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/pendulum.hpp>
#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const ctrl::models::Pendulum pendulum;  // m = l = 1, g = 9.81
  const ctrl::Vector<double, 2> upright = ctrl::Vector<double, 2>::Zero();
  const ctrl::Vector<double, 1> no_torque = ctrl::Vector<double, 1>::Zero();

  const auto lin = ctrl::linearize(pendulum, upright, no_torque);
  const Eigen::Vector2cd eig = ctrl::eigenvalues(lin.A).value();
  std::printf("Inverted pendulum linearized at upright (Example 3.3.1), AutoDiff:\n");
  std::printf("  A = [%6.3f %6.3f; %6.3f %6.3f]   (g/l = %.2f)\n", lin.A(0, 0), lin.A(0, 1),
              lin.A(1, 0), lin.A(1, 1), pendulum.params.g / pendulum.params.l);
  std::printf("  B = [%6.3f; %6.3f]                 (1/(m l^2) = %.2f)\n", lin.B(0), lin.B(1),
              1.0 / (pendulum.params.m * pendulum.params.l * pendulum.params.l));
  for (int i = 0; i < 2; ++i)
    std::printf("  eigenvalue %d: %+.4f%s\n", i + 1, eig(i).real(),
                eig(i).real() > 0 ? "  unstable" : "  stable");

  // Uncontrolled fall from 2 degrees, nonlinear plant against the linear prediction.
  const double dt = 0.01;
  const double t_final = 2.0;
  const ctrl::Vector<double, 2> x0(2.0 * M_PI / 180.0, 0.0);
  auto no_control = [](double, const ctrl::Vector<double, 2>&) {
    return ctrl::Vector<double, 1>::Zero().eval();
  };
  const auto run = ctrl::simulate(pendulum, no_control, x0, t_final, dt, 4);
  const auto zoh = ctrl::discretize_zoh(lin.A, lin.B, dt);
  if (!run.ok() || !zoh.ok()) {
    std::fprintf(stderr, "simulation failed: %s%s\n", run.message(), zoh.message());
    return 1;
  }
  const std::string path = dir + "/pendulum_linearization.csv";
  std::ofstream csv(path);
  csv << "t,theta,theta_dot,theta_linear,theta_dot_linear\n";
  ctrl::Vector<double, 2> x_lin = x0;
  double t_diverge = -1.0;
  const auto& traj = run.value();
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    csv << traj.t[k] << ',' << traj.x[k](0) << ',' << traj.x[k](1) << ',' << x_lin(0) << ','
        << x_lin(1) << '\n';
    if (t_diverge < 0 && std::abs(x_lin(0) - traj.x[k](0)) > 0.1 * std::abs(traj.x[k](0)))
      t_diverge = traj.t[k];
    x_lin = zoh.value().A * x_lin;
  }
  std::printf("Uncontrolled fall from %.1f deg: theta = %.1f deg after %.1f s;\n",
              x0(0) * 180.0 / M_PI, traj.x.back()(0) * 180.0 / M_PI, t_final);
  std::printf("  the linear model stays within 10%% of it until t = %.2f s.\n", t_diverge);
  std::printf("  wrote %s\n", path.c_str());
  return 0;
}
