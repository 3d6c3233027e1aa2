#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/gridworld.hpp"
#include "ctrl/dp/value_iteration.hpp"
#include "support/allocation_counter.hpp"

using ctrl::Cell;
using ctrl::Gridworld;
using ctrl::Index;
using ctrl::Moves;
using ctrl::Status;

namespace {

// A 9 × 6 grid with an L-shaped wall, so shortest paths bend around it.
Gridworld walled_grid(Moves moves) {
  Gridworld grid(9, 6, moves);
  for (Index y = 0; y <= 4; ++y)
    grid.set_obstacle({4, y});
  for (Index x = 5; x <= 6; ++x)
    grid.set_obstacle({x, 4});
  grid.set_obstacle({1, 2});
  grid.set_goal({6, 1});
  return grid;
}

// Breadth-first search from the goal over free cells, written from scratch on the grid
// geometry (not through the MDP): the number of moves from every cell, −1 if unreachable.
std::vector<Index> bfs_steps(const Gridworld& grid, Moves moves) {
  const Index w = grid.width();
  const Index h = grid.height();
  std::vector<Index> dist(static_cast<std::size_t>(w * h), -1);
  auto id = [w](Index x, Index y) { return static_cast<std::size_t>(y * w + x); };
  std::deque<Cell> queue{grid.goal()};
  dist[id(grid.goal().x, grid.goal().y)] = 0;
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    for (Index dx = -1; dx <= 1; ++dx) {
      for (Index dy = -1; dy <= 1; ++dy) {
        if (dx == 0 && dy == 0) continue;
        if (moves == Moves::Four && dx != 0 && dy != 0) continue;
        const Index nx = c.x + dx;
        const Index ny = c.y + dy;
        if (nx < 0 || nx >= w || ny < 0 || ny >= h) continue;
        if (grid.is_obstacle({nx, ny}) || dist[id(nx, ny)] >= 0) continue;
        dist[id(nx, ny)] = dist[id(c.x, c.y)] + 1;
        queue.push_back({nx, ny});
      }
    }
  }
  return dist;
}

}  // namespace

TEST_CASE("value iteration gives the breadth-first-search distances on a deterministic grid",
          "[dp][value_iteration]") {
  for (const Moves moves : {Moves::Four, Moves::Eight}) {
    const Gridworld grid = walled_grid(moves);
    const auto mdp = grid.to_mdp(false);
    REQUIRE(mdp.ok());
    const auto solved = ctrl::value_iteration(*mdp);
    REQUIRE(solved.ok());
    const std::vector<Index> dist = bfs_steps(grid, moves);
    Index checked = 0;
    for (Index s = 0; s < grid.num_states(); ++s) {
      const Cell c = grid.cell_of(s);
      const Index d = dist[static_cast<std::size_t>(c.y * grid.width() + c.x)];
      REQUIRE(d >= 0);
      CHECK(solved->value(s) == Approx(static_cast<double>(d)).margin(1e-12));
      // The greedy action moves one step closer.
      if (d > 0) {
        const Cell n = grid.move(c, solved->policy(0, s));
        CHECK(dist[static_cast<std::size_t>(n.y * grid.width() + n.x)] == d - 1);
      }
      ++checked;
    }
    CHECK(checked == 9 * 6 - 8);
    // Bellman-Ford on unit costs settles after (longest distance + 1) sweeps, plus the sweep
    // that sees no change.
    Index longest = 0;
    for (Index d : dist)
      longest = std::max(longest, d);
    CHECK(solved->iterations == longest + 1);
  }
}

TEST_CASE("with a discount the values are the geometric sums (1 − γ^d) / (1 − γ)",
          "[dp][value_iteration]") {
  const Gridworld grid = walled_grid(Moves::Four);
  const double gamma = 0.9;
  const auto mdp = grid.to_mdp(false, gamma);
  REQUIRE(mdp.ok());
  ctrl::DpOptions<double> options;
  options.tolerance = 1e-12;
  const auto solved = ctrl::value_iteration(*mdp, options);
  REQUIRE(solved.ok());
  const std::vector<Index> dist = bfs_steps(grid, Moves::Four);
  for (Index s = 0; s < grid.num_states(); ++s) {
    const Cell c = grid.cell_of(s);
    const double d = static_cast<double>(dist[static_cast<std::size_t>(c.y * grid.width() + c.x)]);
    CHECK(solved->value(s) == Approx((1.0 - std::pow(gamma, d)) / (1.0 - gamma)).margin(1e-11));
  }
}

TEST_CASE("the Bellman residual of the returned values is below the tolerance",
          "[dp][value_iteration]") {
  // Random wind with probability 0.4 over three columns: a stochastic problem.
  Gridworld grid = walled_grid(Moves::Eight);
  for (Index x = 0; x <= 3; ++x)
    for (Index y = 0; y < 6; ++y)
      grid.set_wind({x, y}, 0, -1, 0.4);
  for (const double gamma : {0.95, 1.0}) {
    const auto mdp = grid.to_mdp(true, gamma);
    REQUIRE(mdp.ok());
    REQUIRE(mdp->num_successors() == 2);
    for (const double tol : {1e-4, 1e-8, 1e-12}) {
      ctrl::DpOptions<double> options;
      options.tolerance = tol;
      const auto solved = ctrl::value_iteration(*mdp, options);
      REQUIRE(solved.ok());
      const double residual = ctrl::bellman_residual(*mdp, solved->value);
      CHECK(residual <= gamma * tol);
      CHECK(residual >= 0.0);
    }
  }
}

TEST_CASE("value iteration reports MaxIterations and its failures", "[dp][value_iteration]") {
  SECTION("an enclosed region cannot reach the goal, so with γ = 1 its values grow forever") {
    Gridworld grid(5, 5);
    grid.set_obstacle({0, 1});
    grid.set_obstacle({1, 1});
    grid.set_obstacle({1, 0});  // (0, 0) is walled in
    grid.set_goal({4, 4});
    const auto mdp = grid.to_mdp(false);
    REQUIRE(mdp.ok());
    ctrl::DpOptions<double> options;
    options.max_iterations = 200;
    const auto solved = ctrl::value_iteration(*mdp, options);
    CHECK(solved.status() == Status::MaxIterations);
    CHECK(solved->iterations == 200);
    // The last iterate: 200 unit costs piled up in the walled-in cell.
    CHECK(solved->value(grid.state_of({0, 0})) == Approx(200.0));
    CHECK(solved->value(grid.state_of({3, 4})) == Approx(1.0));
  }
  SECTION("a cap below the needed sweeps") {
    const auto mdp = walled_grid(Moves::Four).to_mdp(false);
    ctrl::DpOptions<double> options;
    options.max_iterations = 3;
    CHECK(ctrl::value_iteration(*mdp, options).status() == Status::MaxIterations);
  }
  SECTION("overflow to infinity is a NumericalFailure") {
    ctrl::FiniteMdp<double> mdp(1, 1, 1);
    mdp.set_cost(0, 0, 1e308);
    const auto solved = ctrl::value_iteration(mdp);
    CHECK(solved.status() == Status::NumericalFailure);
    CHECK(solved->iterations == 2);
  }
  SECTION("bad options and bad problems") {
    const auto mdp = walled_grid(Moves::Four).to_mdp(false);
    ctrl::DpOptions<double> options;
    options.tolerance = 0.0;
    CHECK(ctrl::value_iteration(*mdp, options).status() == Status::InvalidInput);
    options.tolerance = 1e-9;
    options.max_iterations = 0;
    CHECK(ctrl::value_iteration(*mdp, options).status() == Status::InvalidInput);
    ctrl::FiniteMdp<double> bad(2, 1, 2);
    bad.set_successor(0, 0, 1, 1, 0.5);  // row 0 sums to 1.5
    const auto r = ctrl::value_iteration(bad);
    CHECK(r.status() == Status::InvalidInput);
    CHECK(std::string(r.message()) ==
          "the transition probabilities of a state-action pair do not sum to one");
  }
}

TEST_CASE("a value-iteration sweep allocates nothing", "[dp][value_iteration][alloc]") {
  Gridworld grid = walled_grid(Moves::Eight);
  for (Index x = 0; x <= 3; ++x)
    for (Index y = 0; y < 6; ++y)
      grid.set_wind({x, y}, 0, -2, 0.5);
  const auto mdp = grid.to_mdp(true, 0.97);
  REQUIRE(mdp.ok());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(mdp->num_states());
  Eigen::VectorXd out(mdp->num_states());
  ctrl::IndexVector greedy(mdp->num_states());
  double change = 0;
  const long sweeps = ctrl_test::count_allocations([&] {
    for (int k = 0; k < 20; ++k) {
      change = ctrl::bellman_backup(*mdp, v, out, greedy);
      v.swap(out);
    }
  });
  CHECK(sweeps == 0);
  CHECK(change > 0.0);
  // The whole solver allocates the same amount whatever the number of sweeps it runs.
  ctrl::DpOptions<double> loose;
  loose.tolerance = 1e-2;
  ctrl::DpOptions<double> tight;
  tight.tolerance = 1e-13;
  Index loose_iterations = 0;
  Index tight_iterations = 0;
  const long a = ctrl_test::count_allocations(
      [&] { loose_iterations = ctrl::value_iteration(*mdp, loose)->iterations; });
  const long b = ctrl_test::count_allocations(
      [&] { tight_iterations = ctrl::value_iteration(*mdp, tight)->iterations; });
  CHECK(tight_iterations > loose_iterations + 100);
  CHECK(a == b);
}

TEST_CASE("value iteration works in single precision", "[dp][value_iteration]") {
  const auto mdp = walled_grid(Moves::Four).to_mdp<float>(false, 1.0f);
  REQUIRE(mdp.ok());
  ctrl::DpOptions<float> options;
  options.tolerance = 1e-5f;
  const auto solved = ctrl::value_iteration(*mdp, options);
  REQUIRE(solved.ok());
  const auto dmdp = walled_grid(Moves::Four).to_mdp(false);
  const auto dsolved = ctrl::value_iteration(*dmdp);
  CHECK((solved->value.cast<double>() - dsolved->value).cwiseAbs().maxCoeff() < 1e-5);
  // The default tolerance is reachable in float (100 ε) and unchanged in double (1e-10).
  CHECK(ctrl::DpOptions<float>{}.tolerance == 100 * std::numeric_limits<float>::epsilon());
  CHECK(ctrl::DpOptions<double>{}.tolerance == 1e-10);
  const auto by_default = ctrl::value_iteration(*mdp);
  REQUIRE(by_default.ok());
  CHECK((by_default->value.cast<double>() - dsolved->value).cwiseAbs().maxCoeff() < 1e-4);
}
