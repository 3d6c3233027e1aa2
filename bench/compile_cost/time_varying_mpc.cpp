// TimeVaryingMpc on a double integrator whose input gain varies along a 10-stage horizon.
#include <ctrl/mpc/time_varying_mpc.hpp>

double probe(const Eigen::Vector2d& x) {
  using Mpc = ctrl::TimeVaryingMpc<double, 2, 1, 10>;
  Mpc::Problem p;
  p.u_min << -1;
  p.u_max << 1;
  Mpc mpc;
  if (!mpc.setup(p).ok()) return 0;
  Eigen::Matrix2d A;
  A << 1, 0.1, 0, 1;
  for (int k = 0; k < 10; ++k)
    mpc.set_stage(k, A, Eigen::Vector2d(0, 0.1 + 0.01 * k), Eigen::Vector2d::Zero(),
                  Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(0.1),
                  Eigen::Vector2d::Zero(), Eigen::Matrix<double, 1, 1>(0.0));
  mpc.solve(x);
  return mpc.plan().u0()(0);
}
