// The affine policy u = clamp(ū_i − K_i (x − x̄_i)) and its checks.
#include <catch2/catch.hpp>
#include <limits>

#include "ctrl/lqr/affine_policy.hpp"
#include "support/allocation_counter.hpp"

namespace {
using Policy = ctrl::AffinePolicy<double, 2, 1>;

Policy::States states(int n) {
  Policy::States x;
  for (int i = 0; i < n; ++i)
    x.emplace_back(0.1 * i, -0.2 * i);
  return x;
}
Policy::Inputs inputs(int n) {
  Policy::Inputs u;
  for (int i = 0; i < n; ++i)
    u.emplace_back(Policy::InputVector::Constant(1.0 + i));
  return u;
}
Policy::Gains gains(int n) {
  Policy::Gains K;
  for (int i = 0; i < n; ++i)
    K.emplace_back(Policy::GainMatrix(2.0 + i, -1.0));
  return K;
}
}  // namespace

TEST_CASE("AffinePolicy evaluates u_bar_i - K_i (x - x_bar_i) at the stage of t", "[lqr]") {
  auto made = Policy::create(states(4), inputs(3), gains(3), 0.5);
  REQUIRE(made.ok());
  const Policy& pi = made.value();
  CHECK(pi.horizon() == 3);
  const Policy::StateVector x(1.0, 2.0);
  for (int i = 0; i < 3; ++i) {
    // By hand: ū_i = 1 + i, K_i = [2 + i, -1], x̄_i = (0.1 i, -0.2 i).
    const double expected = (1.0 + i) - ((2.0 + i) * (1.0 - 0.1 * i) - 1.0 * (2.0 + 0.2 * i));
    CHECK(pi(0.5 * i + 0.25, x)(0) == Approx(expected).epsilon(1e-15));
    CHECK(pi(0.5 * i, x)(0) == Approx(expected).epsilon(1e-15));
  }
  // Before the start the first law applies; after the horizon the last one is held.
  CHECK(pi(-1.0, x)(0) == pi(0.0, x)(0));
  CHECK(pi(10.0, x)(0) == pi(1.0, x)(0));
  CHECK(pi.nominal_input(1)(0) == 2.0);
  CHECK(pi.gain(2)(0) == 4.0);
  CHECK(pi.nominal_state(2)(1) == Approx(-0.4));
}

TEST_CASE("AffinePolicy clamps to its input bounds", "[lqr]") {
  auto made = Policy::create(states(2), inputs(2), gains(2), 0.1, Policy::InputVector(-0.5),
                             Policy::InputVector(0.75));
  REQUIRE(made.ok());
  CHECK(made.value()(0.0, Policy::StateVector(-10, 0))(0) == 0.75);
  CHECK(made.value()(0.0, Policy::StateVector(10, 0))(0) == -0.5);
  // Inside the bounds: u = 1 - 2 * 0.2.
  CHECK(made.value()(0.0, Policy::StateVector(0.2, 0))(0) == Approx(0.6));
}

TEST_CASE("AffinePolicy::create rejects inconsistent or non-finite data", "[lqr]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(Policy::create({}, {}, {}, 0.1).status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(3), inputs(3), gains(2), 0.1).status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(5), inputs(3), gains(3), 0.1).status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(3), inputs(3), gains(3), 0.0).status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(3), inputs(3), gains(3), nan).status() == ctrl::Status::InvalidInput);
  auto bad = gains(3);
  bad[1](0) = nan;
  CHECK(Policy::create(states(3), inputs(3), bad, 0.1).status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(3), inputs(3), gains(3), 0.1, Policy::InputVector(1),
                       Policy::InputVector(0))
            .status() == ctrl::Status::InvalidInput);
  CHECK(Policy::create(states(3), inputs(3), gains(3), 0.1, Policy::InputVector(nan),
                       Policy::InputVector(0))
            .status() == ctrl::Status::InvalidInput);

  using Dyn = ctrl::AffinePolicy<double, ctrl::Dynamic, ctrl::Dynamic>;
  Dyn::States x(2, Eigen::VectorXd::Zero(2));
  Dyn::Inputs u(2, Eigen::VectorXd::Zero(1));
  Dyn::Gains K(2, Eigen::MatrixXd::Zero(1, 2));
  CHECK(Dyn::create(x, u, K, 0.1).ok());
  K[1] = Eigen::MatrixXd::Zero(2, 2);
  const auto wrong = Dyn::create(x, u, K, 0.1);
  CHECK(wrong.status() == ctrl::Status::InvalidInput);
}

TEST_CASE("AffinePolicy evaluation allocates nothing with fixed sizes", "[lqr]") {
  auto made = Policy::create(states(50), inputs(50), gains(50), 0.02);
  REQUIRE(made.ok());
  const Policy& pi = made.value();
  const Policy::StateVector x(0.3, -0.1);
  double sum = 0;
  const long allocations = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 200; ++k)
      sum += pi(0.01 * k, x)(0);
  });
  CHECK(allocations == 0);
  CHECK(std::isfinite(sum));
}
