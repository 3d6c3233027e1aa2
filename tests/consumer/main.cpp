// A tiny user program: linearize the pendulum at upright and check the unstable eigenvalue.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <ctrl/model/linearize.hpp>
#include <ctrl/models/pendulum.hpp>

int main() {
  const ctrl::models::Pendulum pendulum;
  const auto lin =
      ctrl::linearize(pendulum, ctrl::Vector<double, 2>::Zero(), ctrl::Vector<double, 1>::Zero());
  const double largest = lin.A.eigenvalues().real().maxCoeff();
  std::printf("consumer: largest eigenvalue at upright %.6f (sqrt(g/l) = %.6f)\n", largest,
              std::sqrt(9.81));
  return std::abs(largest - std::sqrt(9.81)) < 1e-12 ? 0 : 1;
}
