// tracking_lqr along a nominal of the RK4-discretized cart-pole.
#include <ctrl/lqr/tracking.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/cartpole.hpp>
#include <vector>

double probe(const std::vector<ctrl::Vector<double, 4>>& xs,
             const std::vector<ctrl::Vector<double, 1>>& us) {
  const auto f = ctrl::discretize(ctrl::models::CartPole{}, 0.1);
  const auto policy = ctrl::tracking_lqr(f, xs, us, 0.1, Eigen::Matrix4d::Identity().eval(),
                                         Eigen::Matrix<double, 1, 1>::Identity().eval(),
                                         Eigen::Matrix4d::Identity().eval());
  return policy.value()(0.0, xs[0])(0);
}
