// Ilqr on the RK4-discretized cart-pole toward upright.
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/cartpole.hpp>

double probe() {
  const auto f = ctrl::discretize(ctrl::models::CartPole{}, 0.1);
  ctrl::Ilqr<double, 4, 1> solver(50);
  const ctrl::Vector<double, 4> goal(0, 3.14159, 0, 0);
  const ctrl::QuadraticCost<double, 4, 1> cost(Eigen::Matrix4d::Identity(),
                                               Eigen::Matrix<double, 1, 1>::Identity(),
                                               100 * Eigen::Matrix4d::Identity(), goal);
  return solver.solve(f, cost, ctrl::Vector<double, 4>::Zero()).value().cost;
}
