// Figure 3.1 as a program: open-loop plan against closed-loop policy in a windy gridworld.
//
// Both are planned on the calm grid by value iteration (section 3.3.1): the closed-loop policy
// is the greedy policy u = π(x), with an action for every cell; the open-loop plan replays the
// actions along the optimal path from the start. Both then run on the calm grid and on a grid
// where an upward wind blows over four columns. Writes gridworld_wind_grid.csv (cells, values,
// policy) and gridworld_wind_paths.csv (the four paths) into argv[1].

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "ctrl/dp/gridworld.hpp"
#include "ctrl/dp/policy.hpp"
#include "ctrl/dp/rollout.hpp"
#include "ctrl/dp/value_iteration.hpp"

namespace {

using ctrl::Cell;
using ctrl::Gridworld;
using ctrl::Index;

constexpr Index kWidth = 12;
constexpr Index kHeight = 8;
constexpr Cell kStart{0, 2};
constexpr Cell kGoal{11, 2};

Gridworld make_grid() {
  Gridworld grid(kWidth, kHeight);
  for (Index y = 0; y <= 1; ++y)
    grid.set_obstacle({2, y});  // a low wall near the start
  for (Index y = 5; y <= 7; ++y)
    grid.set_obstacle({9, y});  // a wall hanging from the top
  grid.set_obstacle({10, 5});
  for (Index x = 3; x <= 6; ++x)
    for (Index y = 0; y < kHeight; ++y)
      grid.set_wind({x, y}, 0, 1);  // one cell up, always
  grid.set_goal(kGoal);
  return grid;
}

struct Run {
  const char* name;
  const char* label;
  ctrl::Rollout path;
};

// Two panels side by side: the calm runs on the left, the windy ones on the right. 'o' marks
// the open-loop path, 'c' the closed-loop one, '+' both; '^' a windy cell off the paths.
void draw(const Gridworld& grid, const Run runs[4]) {
  auto panel_char = [&](Cell c, const Run& open, const Run& closed, bool windy) {
    if (grid.is_obstacle(c)) return '#';
    if (c == kGoal) return 'G';
    if (c == kStart) return 'S';
    auto on = [&](const Run& r) {
      for (Index s : r.path.states)
        if (grid.cell_of(s) == c) return true;
      return false;
    };
    const bool o = on(open);
    const bool k = on(closed);
    if (o && k) return '+';
    if (o) return 'o';
    if (k) return 'c';
    return (windy && grid.wind_probability(c) > 0.0) ? '^' : '.';
  };
  std::printf("  %-*s   %s\n", static_cast<int>(2 * kWidth), "no wind", "upward wind (^)");
  for (Index y = kHeight - 1; y >= 0; --y) {
    std::printf("  ");
    for (Index x = 0; x < kWidth; ++x)
      std::printf("%c ", panel_char({x, y}, runs[0], runs[1], false));
    std::printf("   ");
    for (Index x = 0; x < kWidth; ++x)
      std::printf("%c ", panel_char({x, y}, runs[2], runs[3], true));
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : ".";
  const Gridworld grid = make_grid();
  const auto calm = grid.to_mdp(false);
  const auto windy = grid.to_mdp(true);
  if (!calm || !windy) {
    std::fprintf(stderr, "gridworld: %s%s\n", calm.message(), windy.message());
    return 1;
  }

  // Plan on the calm grid: the value is the number of steps to the goal.
  const auto plan = ctrl::value_iteration(*calm);
  if (!plan) {
    std::fprintf(stderr, "value iteration: %s\n", plan.message());
    return 1;
  }
  const Index start = grid.state_of(kStart);
  auto no_draw = [] { return 0.0; };  // both grids are deterministic
  const auto nominal = ctrl::rollout(*calm, plan->policy, start, 100, no_draw);
  if (!nominal || !nominal->reached_terminal) {
    std::fprintf(stderr, "the nominal path does not reach the goal\n");
    return 1;
  }
  const ctrl::OpenLoopSequence open_loop(
      Eigen::Map<const ctrl::IndexVector>(nominal->actions.data(), nominal->steps()));
  const Index closed_loop_limit = 4 * kWidth * kHeight;

  Run runs[4] = {
      {"open_loop_calm", "open loop,   no wind", {}},
      {"closed_loop_calm", "closed loop, no wind", {}},
      {"open_loop_wind", "open loop,   wind   ", {}},
      {"closed_loop_wind", "closed loop, wind   ", {}},
  };
  runs[0].path = ctrl::rollout(*calm, open_loop, start, open_loop.size(), no_draw).value();
  runs[1].path = ctrl::rollout(*calm, plan->policy, start, closed_loop_limit, no_draw).value();
  runs[2].path = ctrl::rollout(*windy, open_loop, start, open_loop.size(), no_draw).value();
  runs[3].path = ctrl::rollout(*windy, plan->policy, start, closed_loop_limit, no_draw).value();

  std::printf(
      "Gridworld %lldx%lld, start (%lld,%lld), goal (%lld,%lld); plan: value iteration on "
      "the calm grid, %lld sweeps, shortest path %lld steps\n",
      static_cast<long long>(kWidth), static_cast<long long>(kHeight),
      static_cast<long long>(kStart.x), static_cast<long long>(kStart.y),
      static_cast<long long>(kGoal.x), static_cast<long long>(kGoal.y),
      static_cast<long long>(plan->iterations), static_cast<long long>(nominal->steps()));
  for (const Run& r : runs) {
    const Cell end = grid.cell_of(r.path.states.back());
    std::printf("  %s: %-12s after %2lld steps, ends at (%lld,%lld)\n", r.label,
                r.path.reached_terminal ? "reached goal" : "MISSED goal",
                static_cast<long long>(r.path.steps()), static_cast<long long>(end.x),
                static_cast<long long>(end.y));
  }
  draw(grid, runs);

  std::ofstream cells(out_dir + "/gridworld_wind_grid.csv");
  cells << "x,y,obstacle,wind_dy,start,goal,steps_to_goal,action\n";
  for (Index y = 0; y < kHeight; ++y) {
    for (Index x = 0; x < kWidth; ++x) {
      const Cell c{x, y};
      const Index s = grid.state_of(c);
      const Index wind = grid.wind_probability(c) > 0.0 ? grid.wind_shift(c).y : 0;
      cells << x << ',' << y << ',' << (s < 0 ? 1 : 0) << ',' << wind << ','
            << (c == kStart ? 1 : 0) << ',' << (c == kGoal ? 1 : 0) << ',';
      if (s < 0)
        cells << "nan,-1\n";
      else
        cells << plan->value(s) << ',' << (c == kGoal ? -1 : plan->policy(0, s)) << '\n';
    }
  }
  std::ofstream paths(out_dir + "/gridworld_wind_paths.csv");
  paths << "run,step,x,y,reached_goal\n";
  for (const Run& r : runs) {
    for (std::size_t k = 0; k < r.path.states.size(); ++k) {
      const Cell c = grid.cell_of(r.path.states[k]);
      paths << r.name << ',' << k << ',' << c.x << ',' << c.y << ','
            << (r.path.reached_terminal ? 1 : 0) << '\n';
    }
  }
  if (!cells || !paths) {
    std::fprintf(stderr, "could not write the CSV files into %s\n", out_dir.c_str());
    return 1;
  }
  std::printf("wrote %s/gridworld_wind_grid.csv and %s/gridworld_wind_paths.csv\n", out_dir.c_str(),
              out_dir.c_str());
  return 0;
}
