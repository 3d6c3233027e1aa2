// DeltaUMpc tracking a constant output reference (double integrator, horizon 10).
#include <ctrl/mpc/delta_u_mpc.hpp>

double probe(const Eigen::Vector2d& x) {
  using Mpc = ctrl::DeltaUMpc<double, 2, 1, 1, 10>;
  Mpc::Problem p;
  p.A << 1, 0.1, 0, 1;
  p.B << 0, 0.1;
  p.C << 1, 0;
  Mpc mpc;
  if (!mpc.setup(p).ok()) return 0;
  mpc.solve(x, Eigen::Matrix<double, 1, 1>::Zero(), Mpc::Reference::Ones().eval());
  return mpc.plan().u0()(0);
}
