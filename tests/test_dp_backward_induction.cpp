#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "ctrl/dp/backward_induction.hpp"
#include "ctrl/dp/mdp.hpp"
#include "ctrl/dp/policy.hpp"

using ctrl::FiniteMdp;
using ctrl::Index;
using ctrl::Status;

namespace {

// Three states, two actions, stochastic, discounted, state 2 terminal with cost 5.
FiniteMdp<double> tiny_stochastic() {
  FiniteMdp<double> mdp(4, 2, 2);
  mdp.set_discount(0.9);
  mdp.set_successor(0, 0, 0, 1, 0.6);
  mdp.set_successor(0, 0, 1, 3, 0.4);
  mdp.set_deterministic(0, 1, 0);
  mdp.set_successor(1, 0, 0, 2, 0.5);
  mdp.set_successor(1, 0, 1, 0, 0.5);
  mdp.set_successor(1, 1, 0, 3, 0.8);
  mdp.set_successor(1, 1, 1, 1, 0.2);
  mdp.set_deterministic(3, 0, 2);
  mdp.set_successor(3, 1, 0, 0, 0.3);
  mdp.set_successor(3, 1, 1, 3, 0.7);
  const double g[4][2] = {{1.0, 0.2}, {2.0, 0.5}, {0.0, 0.0}, {4.0, 0.1}};
  for (Index x = 0; x < 4; ++x)
    for (Index u = 0; u < 2; ++u)
      mdp.set_cost(x, u, g[x][u]);
  mdp.set_terminal(2);
  const double h[4] = {3.0, 6.0, 5.0, 9.0};
  for (Index x = 0; x < 4; ++x)
    mdp.set_terminal_cost(x, h[x]);
  return mdp;
}

// Expected cost from x0 of the Markov policy `actions` (one table per stage), by pushing the
// state distribution forward: the independent evaluation the recursion is checked against.
double forward_cost(const FiniteMdp<double>& mdp, const std::vector<std::vector<Index>>& actions,
                    Index x0) {
  const Index n = mdp.num_states();
  std::vector<double> d(static_cast<std::size_t>(n), 0.0);
  d[static_cast<std::size_t>(x0)] = 1.0;
  double total = 0.0;
  double discount = 1.0;
  for (const auto& stage : actions) {
    std::vector<double> next(static_cast<std::size_t>(n), 0.0);
    for (Index x = 0; x < n; ++x) {
      const double mass = d[static_cast<std::size_t>(x)];
      if (mass == 0.0) continue;
      if (mdp.is_terminal(x)) {  // stopped: pays h once, leaves the process
        total += discount * mass * mdp.terminal_cost(x);
        continue;
      }
      const Index u = stage[static_cast<std::size_t>(x)];
      total += discount * mass * mdp.cost(x, u);
      for (Index k = 0; k < mdp.num_successors(); ++k)
        next[static_cast<std::size_t>(mdp.successor(x, u, k))] += mass * mdp.probability(x, u, k);
    }
    d = next;
    discount *= mdp.discount();
  }
  for (Index x = 0; x < n; ++x)
    total += discount * d[static_cast<std::size_t>(x)] * mdp.terminal_cost(x);
  return total;
}

// Decodes number `code` into H stage tables of n actions each, base A.
std::vector<std::vector<Index>> decode(long code, Index horizon, Index n, Index a) {
  std::vector<std::vector<Index>> actions(static_cast<std::size_t>(horizon),
                                          std::vector<Index>(static_cast<std::size_t>(n)));
  for (auto& stage : actions)
    for (auto& u : stage) {
      u = static_cast<Index>(code % a);
      code /= a;
    }
  return actions;
}

}  // namespace

TEST_CASE("backward induction equals brute-force enumeration of all Markov policies",
          "[dp][backward_induction]") {
  const FiniteMdp<double> mdp = tiny_stochastic();
  REQUIRE(mdp.validate().ok());
  const Index n = mdp.num_states();
  for (Index horizon = 1; horizon <= 3; ++horizon) {
    const auto solved = ctrl::backward_induction(mdp, horizon);
    REQUIRE(solved.ok());
    REQUIRE(solved->cost_to_go.cols() == horizon + 1);
    long combinations = 1;
    for (Index i = 0; i < horizon * n; ++i)
      combinations *= 2;
    for (Index x0 = 0; x0 < n; ++x0) {
      double best = std::numeric_limits<double>::infinity();
      for (long code = 0; code < combinations; ++code)
        best = std::min(best, forward_cost(mdp, decode(code, horizon, n, 2), x0));
      CHECK(solved->cost_to_go(x0, 0) == Approx(best).epsilon(1e-13));
      // The returned policy attains it.
      std::vector<std::vector<Index>> tables(static_cast<std::size_t>(horizon));
      for (Index t = 0; t < horizon; ++t)
        for (Index x = 0; x < n; ++x)
          tables[static_cast<std::size_t>(t)].push_back(solved->policy(t, x));
      CHECK(forward_cost(mdp, tables, x0) == Approx(best).epsilon(1e-13));
    }
    // Terminal state and last column.
    CHECK(solved->cost_to_go(2, 0) == 5.0);
    CHECK(solved->cost_to_go(1, horizon) == 6.0);
  }
}

TEST_CASE("on a deterministic problem backward induction equals the best action sequence",
          "[dp][backward_induction]") {
  // A ring of 5 states: action 0 steps forward (cost 1), action 1 stays (cost 0.3 · state);
  // ending anywhere but state 0 costs h(x) = 2x.
  FiniteMdp<double> mdp(5, 2, 1);
  for (Index x = 0; x < 5; ++x) {
    mdp.set_deterministic(x, 0, (x + 1) % 5);
    mdp.set_cost(x, 0, 1.0);
    mdp.set_deterministic(x, 1, x);
    mdp.set_cost(x, 1, 0.3 * static_cast<double>(x));
    mdp.set_terminal_cost(x, 2.0 * static_cast<double>(x));
  }
  const Index horizon = 6;
  const auto solved = ctrl::backward_induction(mdp, horizon);
  REQUIRE(solved.ok());
  for (Index x0 = 0; x0 < 5; ++x0) {
    double best = std::numeric_limits<double>::infinity();
    for (long code = 0; code < (1L << horizon); ++code) {
      Index x = x0;
      double cost = 0.0;
      for (Index t = 0; t < horizon; ++t) {
        const Index u = (code >> t) & 1;
        cost += mdp.cost(x, u);
        x = mdp.successor(x, u, 0);
      }
      best = std::min(best, cost + mdp.terminal_cost(x));
    }
    CHECK(solved->cost_to_go(x0, 0) == Approx(best).epsilon(1e-14));
  }
  // From state 4 with one stage left, stepping to 0 (1 + 0) beats staying (1.2 + 8). The
  // policy is time-varying: in state 3 at the last stage stepping (1 + 8) loses to staying
  // (0.9 + 6), while with six stages left the walk 3 → 4 → 0 (cost 2) beats staying (11.4).
  CHECK(solved->policy(horizon - 1, 4) == 0);
  CHECK(solved->policy(horizon - 1, 3) == 1);
  CHECK(solved->policy(0, 3) == 0);
  // Stages outside [0, H) clamp to the ends.
  CHECK(solved->policy(horizon + 3, 3) == solved->policy(horizon - 1, 3));
  CHECK(solved->policy(-2, 3) == solved->policy(0, 3));
}

TEST_CASE("backward induction rejects bad input", "[dp][backward_induction]") {
  const FiniteMdp<double> mdp = tiny_stochastic();
  CHECK(ctrl::backward_induction(mdp, 0).status() == Status::InvalidInput);
  FiniteMdp<double> bad = tiny_stochastic();
  bad.set_successor(0, 0, 0, 1, -0.6);
  CHECK(ctrl::backward_induction(bad, 2).status() == Status::InvalidInput);
}

TEST_CASE("a cost-to-go that overflows is NumericalFailure, not a NaN Ok (fuzz finding)",
          "[dp][backward_induction]") {
  // States 0 and 1 loop on themselves at costs +DBL_MAX and -DBL_MAX; state 2 goes to either
  // with probability 1/2, so its backup meets inf - inf at the second stage from the end.
  constexpr double big = std::numeric_limits<double>::max();
  FiniteMdp<double> mdp(3, 1, 2);
  REQUIRE(mdp.set_deterministic(0, 0, 0).ok());
  REQUIRE(mdp.set_deterministic(1, 0, 1).ok());
  REQUIRE(mdp.set_successor(2, 0, 0, 0, 0.5).ok());
  REQUIRE(mdp.set_successor(2, 0, 1, 1, 0.5).ok());
  REQUIRE(mdp.set_cost(0, 0, big).ok());
  REQUIRE(mdp.set_cost(1, 0, -big).ok());
  REQUIRE(mdp.set_discount(1.0).ok());
  const auto r = ctrl::backward_induction(mdp, 3);
  CHECK(r.status() == Status::NumericalFailure);
  CHECK(r.value().cost_to_go.allFinite() == false);  // the failing stage is returned as it was
  // One stage is still representable: V_0 = (big, -big, 0).
  const auto one = ctrl::backward_induction(mdp, 1);
  REQUIRE(one.ok());
  CHECK(one.value().cost_to_go(0, 0) == big);
  CHECK(one.value().cost_to_go(1, 0) == -big);
  CHECK(one.value().cost_to_go(2, 0) == 0.0);
}
