#pragma once
/// \file
/// The 2-D gridworld of Figure 3.1: a W × H grid with obstacles, one goal, moves in four or
/// eight directions and a wind field that pushes the robot, deterministically or with a
/// probability. It builds the `FiniteMdp` whose states are the free cells, whose stage cost is
/// one per step and whose goal is terminal with cost zero, so the value of a state is the
/// (expected) number of steps to the goal.

#include <utility>
#include <vector>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/dp/mdp.hpp"

namespace ctrl {

/// A grid cell: column x (0 at the left) and row y (0 at the bottom).
struct Cell {
  Index x = 0;  ///< column, 0 at the left
  Index y = 0;  ///< row, 0 at the bottom
};

/// Same column and row.
inline bool operator==(Cell a, Cell b) {
  return a.x == b.x && a.y == b.y;
}
/// Different column or row.
inline bool operator!=(Cell a, Cell b) {
  return !(a == b);
}

/// Move sets: the four axis directions, or those plus the four diagonals.
enum class Moves { Four = 4, Eight = 8 };

/// Gridworld with obstacles, a goal and wind. Actions: 0 up, 1 right, 2 down, 3 left, and with
/// `Moves::Eight` also 4 up-right, 5 down-right, 6 down-left, 7 up-left. A move into a wall or an
/// obstacle leaves the robot where it is. After the move, the wind of the cell the step started
/// in shifts the robot by (dx, dy) cells, one diagonal-or-straight cell at a time, stopping at
/// the first wall or obstacle; with probability 1 − p (p the wind's probability) it does not
/// blow. Storage is allocated at construction.
class Gridworld {
 public:
  /// A `width` × `height` grid of free cells, without goal or wind (a non-positive size gives an
  /// empty grid, which `to_mdp` rejects).
  Gridworld(Index width, Index height, Moves moves = Moves::Four)
      : width_(width > 0 && height > 0 ? width : 0),
        height_(width > 0 && height > 0 ? height : 0),
        moves_(moves),
        blocked_(static_cast<std::size_t>(width_ * height_), false),
        wind_(static_cast<std::size_t>(width_ * height_)),
        state_index_(static_cast<std::size_t>(width_ * height_), -1),
        cells_(static_cast<std::size_t>(width_ * height_)) {
    renumber();
  }

  /// Number of columns.
  Index width() const noexcept { return width_; }
  /// Number of rows.
  Index height() const noexcept { return height_; }
  /// Number of actions: 4 or 8 (see `Moves`).
  Index num_actions() const noexcept { return static_cast<Index>(moves_); }
  /// Free cells, the states of the MDP.
  Index num_states() const noexcept { return free_; }

  /// Cell offset of action a (see the class comment). Precondition: 0 ≤ a < 8.
  static Cell action_offset(Index a) {
    constexpr Index dx[8] = {0, 1, 0, -1, 1, 1, -1, -1};
    constexpr Index dy[8] = {1, 0, -1, 0, 1, -1, -1, 1};
    return {dx[a], dy[a]};
  }

  /// Inside the grid.
  bool contains(Cell c) const { return c.x >= 0 && c.x < width_ && c.y >= 0 && c.y < height_; }
  /// Inside the grid and not an obstacle.
  bool is_free(Cell c) const { return contains(c) && !blocked_[at(c)]; }
  /// Inside the grid and an obstacle.
  bool is_obstacle(Cell c) const { return contains(c) && blocked_[at(c)]; }

  /// Makes c an obstacle (or frees it). `InvalidInput` outside the grid or on the goal.
  Outcome set_obstacle(Cell c, bool obstacle = true) {
    if (!contains(c)) return {Status::InvalidInput, "the cell is outside the grid"};
    if (obstacle && has_goal_ && c == goal_)
      return {Status::InvalidInput, "the goal cannot be an obstacle"};
    blocked_[at(c)] = obstacle;
    renumber();
    return {};
  }

  /// Sets the goal. `InvalidInput` outside the grid or on an obstacle.
  Outcome set_goal(Cell c) {
    if (!is_free(c)) return {Status::InvalidInput, "the goal must be a free cell"};
    goal_ = c;
    has_goal_ = true;
    return {};
  }

  /// Whether a goal was set.
  bool has_goal() const noexcept { return has_goal_; }
  /// The goal cell (meaningful when `has_goal()`).
  Cell goal() const noexcept { return goal_; }

  /// Wind in cell c: a shift of (dx, dy) cells that happens with probability p.
  /// `InvalidInput` outside the grid or for p outside [0, 1].
  Outcome set_wind(Cell c, Index dx, Index dy, double p = 1.0) {
    if (!contains(c)) return {Status::InvalidInput, "the cell is outside the grid"};
    if (!(p >= 0.0 && p <= 1.0))
      return {Status::InvalidInput, "the wind probability must lie in [0, 1]"};
    wind_[at(c)] = Wind{dx, dy, p};
    return {};
  }

  /// State index of a free cell (row by row from the bottom left), −1 for any other cell.
  Index state_of(Cell c) const { return contains(c) ? state_index_[at(c)] : Index(-1); }
  /// Cell of state s. Precondition: 0 ≤ s < num_states().
  Cell cell_of(Index s) const { return cells_[static_cast<std::size_t>(s)]; }

  /// Where action a takes the robot from c, before any wind. Precondition: 0 ≤ a < num_actions().
  Cell move(Cell c, Index a) const {
    const Cell d = action_offset(a);
    const Cell target{c.x + d.x, c.y + d.y};
    return is_free(target) ? target : c;
  }

  /// Where the wind of cell `from` pushes a robot at c when it blows.
  Cell blow(Cell c, Cell from) const {
    if (!contains(from)) return c;
    const Wind& w = wind_[at(from)];
    Index rx = w.dx;
    Index ry = w.dy;
    while (rx != 0 || ry != 0) {
      const Index sx = rx > 0 ? 1 : (rx < 0 ? -1 : 0);
      const Index sy = ry > 0 ? 1 : (ry < 0 ? -1 : 0);
      const Cell next{c.x + sx, c.y + sy};
      if (!is_free(next)) break;
      c = next;
      rx -= sx;
      ry -= sy;
    }
    return c;
  }

  /// The wind shift (dx, dy) of cell c, (0, 0) where there is none or outside the grid.
  Cell wind_shift(Cell c) const {
    if (!contains(c)) return {0, 0};
    return {wind_[at(c)].dx, wind_[at(c)].dy};
  }

  /// Probability that the wind of cell c blows (0 where there is no wind).
  double wind_probability(Cell c) const {
    if (!contains(c)) return 0.0;
    const Wind& w = wind_[at(c)];
    return (w.dx == 0 && w.dy == 0) ? 0.0 : w.p;
  }

  /// The MDP of this grid, with the wind (`with_wind`) or without, and discount γ. Pairs whose
  /// outcome is random get two successor slots (blown with p, calm with 1 − p).
  ///
  /// Statuses: `InvalidInput` for an empty grid, no goal, or a discount outside (0, 1].
  template <typename Scalar = double>
  Result<FiniteMdp<Scalar>> to_mdp(bool with_wind = true, Scalar discount = Scalar(1)) const {
    if (free_ == 0) return {Status::InvalidInput, "the grid has no free cell"};
    if (!has_goal_) return {Status::InvalidInput, "the grid has no goal"};
    bool random = false;
    for (Index s = 0; s < free_ && with_wind; ++s) {
      const double p = wind_probability(cell_of(s));
      if (p > 0.0 && p < 1.0) random = true;
    }
    FiniteMdp<Scalar> mdp(free_, num_actions(), random ? 2 : 1);
    if (const Outcome r = mdp.set_discount(discount); !r) return {r.status(), r.message()};
    for (Index s = 0; s < free_; ++s) {
      const Cell c = cell_of(s);
      const double p = with_wind ? wind_probability(c) : 0.0;
      for (Index a = 0; a < num_actions(); ++a) {
        mdp.set_cost(s, a, Scalar(1));
        const Cell calm = move(c, a);
        const Cell blown = blow(calm, c);
        if (p >= 1.0) {
          mdp.set_deterministic(s, a, state_of(blown));
        } else if (p <= 0.0) {
          mdp.set_deterministic(s, a, state_of(calm));
        } else {
          mdp.set_successor(s, a, 0, state_of(blown), static_cast<Scalar>(p));
          mdp.set_successor(s, a, 1, state_of(calm), static_cast<Scalar>(1.0 - p));
        }
      }
    }
    const Index g = state_of(goal_);
    mdp.set_terminal(g);
    mdp.set_terminal_cost(g, Scalar(0));
    return Result<FiniteMdp<Scalar>>(std::move(mdp));
  }

 private:
  struct Wind {
    Index dx = 0;
    Index dy = 0;
    double p = 0.0;
  };

  std::size_t at(Cell c) const { return static_cast<std::size_t>(c.y * width_ + c.x); }

  void renumber() {
    free_ = 0;
    for (Index y = 0; y < height_; ++y) {
      for (Index x = 0; x < width_; ++x) {
        const Cell c{x, y};
        if (blocked_[at(c)]) {
          state_index_[at(c)] = -1;
        } else {
          state_index_[at(c)] = free_;
          cells_[static_cast<std::size_t>(free_)] = c;
          ++free_;
        }
      }
    }
  }

  Index width_;
  Index height_;
  Moves moves_;
  std::vector<bool> blocked_;
  std::vector<Wind> wind_;
  std::vector<Index> state_index_;
  std::vector<Cell> cells_;
  Index free_ = 0;
  Cell goal_{};
  bool has_goal_ = false;
};

}  // namespace ctrl
