// RiccatiMpc (interior point on the Riccati recursion) on exercise 4's double integrator.
#include <ctrl/mpc/riccati_mpc.hpp>

double probe(const Eigen::Vector2d& x) {
  using Mpc = ctrl::RiccatiMpc<double, 2, 1, 10>;
  Mpc::Problem p;
  p.A << 1, 1, 0, 1;
  p.B << 0, 1;
  p.R << 10;
  p.u_min << -1;
  p.u_max << 1;
  Mpc mpc;
  if (!mpc.setup(p).ok()) return 0;
  mpc.solve(x);
  return mpc.plan().u0()(0);
}
