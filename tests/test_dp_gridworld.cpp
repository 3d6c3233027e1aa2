#include <catch2/catch.hpp>
#include <random>
#include <string>

#include "ctrl/dp/gridworld.hpp"
#include "ctrl/dp/policy.hpp"
#include "ctrl/dp/rollout.hpp"
#include "ctrl/dp/value_iteration.hpp"
#include "support/allocation_counter.hpp"

using ctrl::Cell;
using ctrl::Gridworld;
using ctrl::Index;
using ctrl::Moves;
using ctrl::Status;

TEST_CASE("moves are blocked by walls and obstacles", "[dp][gridworld]") {
  Gridworld grid(4, 3, Moves::Eight);
  REQUIRE(grid.set_obstacle({1, 1}).ok());
  CHECK(grid.num_states() == 11);
  CHECK(grid.num_actions() == 8);
  CHECK(grid.state_of({1, 1}) == -1);
  CHECK(grid.state_of({5, 0}) == -1);
  CHECK(grid.state_of({2, 1}) == 5);  // row 0 holds states 0..3, (0, 1) is 4, (1, 1) blocked
  CHECK(grid.cell_of(5) == Cell{2, 1});
  CHECK(grid.move({0, 0}, 0) == Cell{0, 1});  // up
  CHECK(grid.move({0, 0}, 3) == Cell{0, 0});  // left, into the wall
  CHECK(grid.move({0, 0}, 4) == Cell{0, 0});  // up-right, into the obstacle
  CHECK(grid.move({2, 2}, 5) == Cell{3, 1});  // down-right
  CHECK(grid.move({3, 2}, 1) == Cell{3, 2});
  for (Index s = 0; s < grid.num_states(); ++s)
    CHECK(grid.state_of(grid.cell_of(s)) == s);
}

TEST_CASE("wind shifts cell by cell and stops at obstacles", "[dp][gridworld]") {
  Gridworld grid(5, 6);
  grid.set_obstacle({2, 4});
  REQUIRE(grid.set_wind({2, 0}, 0, 3).ok());
  REQUIRE(grid.set_wind({3, 0}, -1, 2, 0.25).ok());
  CHECK(grid.blow({2, 0}, {2, 0}) == Cell{2, 3});
  CHECK(grid.blow({2, 2}, {2, 0}) == Cell{2, 3});  // stopped under the obstacle at (2, 4)
  CHECK(grid.blow({0, 4}, {2, 0}) == Cell{0, 5});  // stopped by the top wall
  CHECK(grid.blow({3, 1}, {3, 0}) == Cell{2, 3});  // one cell diagonally, then one straight up
  CHECK(grid.blow({3, 2}, {3, 0}) == Cell{2, 3});  // diagonal, then blocked by (2, 4)
  CHECK(grid.blow({3, 1}, {0, 0}) == Cell{3, 1});  // no wind there
  CHECK(grid.wind_probability({3, 0}) == 0.25);
  CHECK(grid.wind_shift({3, 0}) == Cell{-1, 2});
  CHECK(grid.wind_shift({0, 0}) == Cell{0, 0});
  CHECK(grid.wind_shift({9, 0}) == Cell{0, 0});
  CHECK(grid.wind_probability({0, 0}) == 0.0);
}

TEST_CASE("the gridworld MDP has the grid's transitions", "[dp][gridworld]") {
  Gridworld grid(5, 4);
  grid.set_goal({4, 3});
  grid.set_wind({1, 0}, 0, 2, 1.0);
  grid.set_wind({2, 0}, 0, 1, 0.4);
  const auto calm = grid.to_mdp(false);
  REQUIRE(calm.ok());
  CHECK(calm->num_successors() == 1);
  const auto windy = grid.to_mdp(true, 0.9);
  REQUIRE(windy.ok());
  REQUIRE(windy->num_successors() == 2);
  CHECK(windy->discount() == 0.9);
  const Index s = grid.state_of({1, 0});
  // Right from (1, 0): calm lands on (2, 0); the sure wind of (1, 0) lifts it to (2, 2).
  CHECK(calm->successor(s, 1, 0) == grid.state_of({2, 0}));
  CHECK(windy->successor(s, 1, 0) == grid.state_of({2, 2}));
  CHECK(windy->probability(s, 1, 0) == 1.0);
  CHECK(windy->probability(s, 1, 1) == 0.0);
  const Index r = grid.state_of({2, 0});
  CHECK(windy->successor(r, 1, 0) == grid.state_of({3, 1}));
  CHECK(windy->probability(r, 1, 0) == Approx(0.4));
  CHECK(windy->successor(r, 1, 1) == grid.state_of({3, 0}));
  CHECK(windy->probability(r, 1, 1) == Approx(0.6));
  CHECK(windy->is_terminal(grid.state_of({4, 3})));
  CHECK(windy->cost(r, 2) == 1.0);
  CHECK(windy->validate().ok());
}

TEST_CASE("gridworld setters and to_mdp report bad input", "[dp][gridworld]") {
  Gridworld grid(3, 3);
  CHECK(grid.to_mdp().status() == Status::InvalidInput);  // no goal yet
  CHECK(grid.set_obstacle({3, 0}).status() == Status::InvalidInput);
  CHECK(grid.set_wind({0, -1}, 0, 1).status() == Status::InvalidInput);
  CHECK(grid.set_wind({0, 0}, 0, 1, 1.5).status() == Status::InvalidInput);
  REQUIRE(grid.set_obstacle({1, 1}).ok());
  CHECK(grid.set_goal({1, 1}).status() == Status::InvalidInput);
  CHECK(grid.set_goal({4, 1}).status() == Status::InvalidInput);
  REQUIRE(grid.set_goal({2, 2}).ok());
  CHECK(grid.set_obstacle({2, 2}).status() == Status::InvalidInput);
  CHECK(grid.to_mdp().ok());
  const Gridworld empty(0, 4);
  CHECK(empty.num_states() == 0);
  CHECK(empty.to_mdp().status() == Status::InvalidInput);
}

TEST_CASE("rollouts run a policy u = policy(t, x) on the grid", "[dp][gridworld][rollout]") {
  Gridworld grid(6, 5);
  grid.set_goal({5, 2});
  for (Index y = 0; y < 5; ++y)
    grid.set_wind({2, y}, 0, 1);
  for (Index y = 0; y < 5; ++y)
    grid.set_wind({3, y}, 0, 1);
  const auto calm = grid.to_mdp(false);
  const auto windy = grid.to_mdp(true);
  const auto plan = ctrl::value_iteration(*calm);
  REQUIRE(plan.ok());
  const Index start = grid.state_of({0, 2});
  auto no_draw = [] { return 0.0; };

  const auto nominal = ctrl::rollout(*calm, plan->policy, start, 50, no_draw);
  REQUIRE(nominal.ok());
  CHECK(nominal->reached_terminal);
  CHECK(nominal->steps() == 5);  // the shortest path, straight right
  CHECK(nominal->states.size() == 6u);

  ctrl::OpenLoopSequence open_loop(
      Eigen::Map<const ctrl::IndexVector>(nominal->actions.data(), nominal->steps()));
  const auto open_calm = ctrl::rollout(*calm, open_loop, start, open_loop.size(), no_draw);
  CHECK(open_calm->reached_terminal);
  CHECK(open_calm->states == nominal->states);
  // In the wind the replayed plan is pushed up two rows and misses the goal.
  const auto open_windy = ctrl::rollout(*windy, open_loop, start, open_loop.size(), no_draw);
  REQUIRE(open_windy.ok());
  CHECK_FALSE(open_windy->reached_terminal);
  CHECK(grid.cell_of(open_windy->states.back()) == Cell{5, 4});
  // The closed-loop policy, though planned without wind, reacts and still gets there.
  const auto closed_windy = ctrl::rollout(*windy, plan->policy, start, 50, no_draw);
  CHECK(closed_windy->reached_terminal);
  CHECK(closed_windy->steps() == 7);  // 5 steps right, then 2 down to make up for the wind

  // Bad input.
  CHECK(ctrl::rollout(*calm, plan->policy, -1, 5, no_draw).status() == Status::InvalidInput);
  CHECK(ctrl::rollout(*calm, plan->policy, start, -1, no_draw).status() == Status::InvalidInput);
  auto bad_policy = [](Index, Index) { return Index(7); };
  const auto bad = ctrl::rollout(*calm, bad_policy, start, 5, no_draw);
  CHECK(bad.status() == Status::InvalidInput);
  CHECK(bad->states.size() == 1u);
}

TEST_CASE("random wind is sampled with its probability", "[dp][gridworld][rollout]") {
  // A 2 × 2 grid with the goal at the top right and wind blowing up from (0, 0) with
  // probability 0.3.
  Gridworld grid(2, 2);
  grid.set_goal({1, 1});
  grid.set_wind({0, 0}, 0, 1, 0.3);
  const auto mdp = grid.to_mdp(true);
  REQUIRE(mdp.ok());
  const Index start = grid.state_of({0, 0});
  auto always_right = [](Index, Index) { return Index(1); };
  // Right from (0, 0) lands on (1, 0), blown to (1, 1) = goal with probability 0.3.
  std::mt19937 engine(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int hits = 0;
  const int trials = 20000;
  for (int i = 0; i < trials; ++i) {
    const auto path = ctrl::rollout(*mdp, always_right, start, 1, [&] { return uniform(engine); });
    if (path->reached_terminal) ++hits;
  }
  // Binomial(20000, 0.3): standard deviation 65, so ±300 is a 4.6-sigma band.
  CHECK(hits > 6000 - 300);
  CHECK(hits < 6000 + 300);
  // The draw picks the slot: below 0.3 blown, above calm.
  CHECK(ctrl::rollout(*mdp, always_right, start, 1, [] { return 0.29; })->reached_terminal);
  CHECK_FALSE(ctrl::rollout(*mdp, always_right, start, 1, [] { return 0.31; })->reached_terminal);
}

TEST_CASE("evaluating the discrete policies allocates nothing", "[dp][policy][alloc]") {
  ctrl::StationaryPolicy pi(ctrl::IndexVector::LinSpaced(10, 0, 9));
  ctrl::TimeVaryingPolicy tv(4, 10);
  ctrl::OpenLoopSequence seq(ctrl::IndexVector::Constant(3, 2));
  Index sum = 0;
  const long n = ctrl_test::count_allocations([&] {
    for (Index t = 0; t < 5; ++t)
      for (Index x = 0; x < 10; ++x)
        sum += pi(t, x) + tv(t, x) + seq(t, x);
  });
  CHECK(n == 0);
  CHECK(sum == 5 * 45 + 0 + 5 * 10 * 2);
}
