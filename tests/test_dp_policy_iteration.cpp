#include <catch2/catch.hpp>
#include <limits>
#include <string>

#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/gridworld.hpp"
#include "ctrl/dp/policy_iteration.hpp"
#include "ctrl/dp/value_iteration.hpp"

using ctrl::Cell;
using ctrl::Gridworld;
using ctrl::Index;
using ctrl::Moves;
using ctrl::Status;

namespace {

// 10 × 7 grid, a wall with a gap, and wind that blows down over four columns with probability
// p: a stochastic shortest-path problem.
Gridworld windy_grid(Moves moves, double p) {
  Gridworld grid(10, 7, moves);
  for (Index y = 0; y <= 4; ++y)
    grid.set_obstacle({5, y});
  grid.set_goal({8, 1});
  for (Index x = 1; x <= 4; ++x)
    for (Index y = 0; y < 7; ++y)
      grid.set_wind({x, y}, 0, -1, p);
  return grid;
}

// Every action that keeps the robot in place from its cell when no wind blows: an improper
// policy under γ = 1 that never reaches the goal.
ctrl::StationaryPolicy stay_put(const Gridworld& grid) {
  ctrl::StationaryPolicy pi(grid.num_states());
  for (Index s = 0; s < grid.num_states(); ++s)
    pi.actions()(s) = 2;  // down, into the floor
  return pi;
}

}  // namespace

TEST_CASE("policy iteration equals value iteration on a discounted stochastic grid",
          "[dp][policy_iteration]") {
  for (const Moves moves : {Moves::Four, Moves::Eight}) {
    const auto mdp = windy_grid(moves, 0.3).to_mdp(true, 0.95);
    REQUIRE(mdp.ok());
    ctrl::DpOptions<double> options;
    options.tolerance = 1e-12;
    const auto vi = ctrl::value_iteration(*mdp, options);
    const auto pi = ctrl::policy_iteration(*mdp, options);
    REQUIRE(vi.ok());
    REQUIRE(pi.ok());
    CHECK((vi->value - pi->value).cwiseAbs().maxCoeff() < 1e-10);
    // Policy iteration's value is the exact value of its policy, so its Bellman residual is
    // at rounding level.
    CHECK(ctrl::bellman_residual(*mdp, pi->value) < 1e-11);
    // Both policies are greedy for the same values: their actions reach the same Q.
    for (Index s = 0; s < mdp->num_states(); ++s) {
      CHECK(mdp->q_value(s, pi->policy(0, s), vi->value) ==
            Approx(mdp->q_value(s, vi->policy(0, s), vi->value)).margin(1e-9));
    }
  }
}

TEST_CASE("policy iteration with γ = 1 from a proper policy equals value iteration",
          "[dp][policy_iteration]") {
  const Gridworld grid = windy_grid(Moves::Four, 0.5);
  // A proper start: the shortest-path policy of the calm grid still reaches the goal with
  // probability one when the wind blows half of the time.
  const auto calm = ctrl::value_iteration(*grid.to_mdp(false));
  REQUIRE(calm.ok());
  const auto mdp = grid.to_mdp(true);
  REQUIRE(mdp.ok());
  ctrl::DpOptions<double> options;
  options.tolerance = 1e-12;
  const auto pi = ctrl::policy_iteration(*mdp, options, calm->policy);
  const auto vi = ctrl::value_iteration(*mdp, options);
  REQUIRE(pi.ok());
  REQUIRE(vi.ok());
  CHECK((vi->value - pi->value).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(pi->iterations >= 2);  // the wind changes the best policy
  // The wind changes the values (the calm ones are step counts).
  CHECK((pi->value - calm->value).cwiseAbs().maxCoeff() > 0.5);
}

TEST_CASE("policy iteration reports its failures", "[dp][policy_iteration]") {
  const Gridworld grid = windy_grid(Moves::Four, 0.5);
  SECTION("an improper policy under γ = 1 has a singular evaluation") {
    const auto mdp = grid.to_mdp(false);
    const auto r = ctrl::policy_iteration(*mdp, {}, stay_put(grid));
    CHECK(r.status() == Status::NumericalFailure);
    CHECK(std::string(r.message()).find("singular") != std::string::npos);
    // No policy was evaluated: the value handed back is the terminal costs h, finite.
    CHECK(r->value.allFinite());
    CHECK((r->value - mdp->terminal_costs()).cwiseAbs().maxCoeff() == 0.0);
    // The default start (greedy for h, so action 0 everywhere) is improper too here.
    CHECK(ctrl::policy_iteration(*mdp).status() == Status::NumericalFailure);
  }
  SECTION("the same improper start is fine once discounted") {
    const auto mdp = grid.to_mdp(true, 0.9);
    const auto r = ctrl::policy_iteration(*mdp, {}, stay_put(grid));
    REQUIRE(r.ok());
    const auto vi = ctrl::value_iteration(*mdp);
    CHECK((vi->value - r->value).cwiseAbs().maxCoeff() < 1e-8);
  }
  SECTION("an iteration cap") {
    const auto mdp = grid.to_mdp(true, 0.9);
    ctrl::DpOptions<double> options;
    options.max_iterations = 1;
    const auto r = ctrl::policy_iteration(*mdp, options, stay_put(grid));
    CHECK(r.status() == Status::MaxIterations);
    CHECK(r->iterations == 1);
  }
  SECTION("bad initial policies, options and problems") {
    const auto mdp = grid.to_mdp(true, 0.9);
    CHECK(ctrl::policy_iteration(*mdp, {}, ctrl::StationaryPolicy(3)).status() ==
          Status::InvalidInput);
    ctrl::StationaryPolicy out_of_range(grid.num_states());
    out_of_range.actions()(4) = 4;
    CHECK(ctrl::policy_iteration(*mdp, {}, out_of_range).status() == Status::InvalidInput);
    ctrl::DpOptions<double> options;
    options.tolerance = -1.0;
    CHECK(ctrl::policy_iteration(*mdp, options).status() == Status::InvalidInput);
    ctrl::FiniteMdp<double> bad(2, 1, 1);
    bad.set_cost(1, 0, std::numeric_limits<double>::quiet_NaN());
    CHECK(ctrl::policy_iteration(bad).status() == Status::InvalidInput);
  }
}
