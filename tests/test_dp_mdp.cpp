#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "ctrl/dp/bellman.hpp"
#include "ctrl/dp/mdp.hpp"

using ctrl::FiniteMdp;
using ctrl::Index;
using ctrl::Status;

namespace {
// Two states, two actions, two slots: a small stochastic problem that validates.
FiniteMdp<double> two_state_problem() {
  FiniteMdp<double> mdp(2, 2, 2);
  mdp.set_discount(0.9);
  mdp.set_successor(0, 0, 0, 0, 0.25);
  mdp.set_successor(0, 0, 1, 1, 0.75);
  mdp.set_deterministic(0, 1, 0);
  mdp.set_deterministic(1, 0, 1);
  mdp.set_successor(1, 1, 0, 0, 0.5);
  mdp.set_successor(1, 1, 1, 1, 0.5);
  mdp.set_cost(0, 0, 2.0);
  mdp.set_cost(0, 1, 1.0);
  mdp.set_cost(1, 0, 3.0);
  mdp.set_cost(1, 1, 0.5);
  return mdp;
}
}  // namespace

TEST_CASE("a constructed problem validates and stores what was set", "[dp][mdp]") {
  const FiniteMdp<double> mdp = two_state_problem();
  REQUIRE(mdp.validate().ok());
  CHECK(mdp.num_states() == 2);
  CHECK(mdp.num_actions() == 2);
  CHECK(mdp.num_successors() == 2);
  CHECK(mdp.successor(0, 0, 1) == 1);
  CHECK(mdp.probability(0, 0, 1) == 0.75);
  CHECK(mdp.probability(0, 1, 1) == 0.0);
  CHECK(mdp.cost(1, 1) == 0.5);
  // A fresh problem: every pair stays put with probability one at zero cost.
  const FiniteMdp<float> fresh(3, 2, 2);
  REQUIRE(fresh.validate().ok());
  CHECK(fresh.successor(2, 1, 0) == 2);
  CHECK(fresh.probability(2, 1, 0) == 1.0f);
  CHECK(fresh.probability(2, 1, 1) == 0.0f);
}

TEST_CASE("q_value is the stage cost plus the discounted expected value", "[dp][mdp]") {
  const FiniteMdp<double> mdp = two_state_problem();
  Eigen::Vector2d v(10.0, 20.0);
  // Worked by hand: 2 + 0.9 (0.25·10 + 0.75·20) = 17.75; 0.5 + 0.9 (0.5·10 + 0.5·20) = 14.
  CHECK(mdp.q_value(0, 0, v) == Approx(17.75));
  CHECK(mdp.q_value(1, 1, v) == Approx(14.0));
  double best = 0;
  // State 0: Q = 17.75 (u=0) against 1 + 9 = 10 (u=1).
  CHECK(ctrl::bellman_min(mdp, 0, v, best) == 1);
  CHECK(best == Approx(10.0));
}

TEST_CASE("setters out of range are refused with a message naming the index", "[dp][mdp]") {
  FiniteMdp<double> mdp(2, 2, 1);
  auto refused = [](const ctrl::Outcome& r, const char* name) {
    CHECK(r.status() == Status::InvalidInput);
    CHECK(std::string(r.message()).rfind(name, 0) == 0);
  };
  refused(mdp.set_cost(2, 0, 1.0), "x ");
  refused(mdp.set_cost(0, -1, 1.0), "u ");
  refused(mdp.set_successor(0, 0, 1, 0, 1.0), "k ");
  refused(mdp.set_deterministic(-1, 0, 0), "x ");
  refused(mdp.set_terminal(5), "x ");
  refused(mdp.set_terminal_cost(2, 0.0), "x ");
  refused(mdp.set_discount(0.0), "gamma ");
  CHECK(mdp.set_cost(1, 1, 2.0).ok());
  CHECK(mdp.cost(1, 1) == 2.0);
  // Nothing was changed by the refused calls.
  CHECK(mdp.cost(0, 0) == 0.0);
  CHECK(mdp.discount() == 1.0);
  CHECK(mdp.validate().ok());
}

TEST_CASE("validate reports every kind of bad problem", "[dp][mdp]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto expect_invalid = [](const FiniteMdp<double>& mdp) {
    const ctrl::Outcome r = mdp.validate();
    CHECK(r.status() == Status::InvalidInput);
    CHECK(std::string(r.message()).size() > 0);
  };
  SECTION("no states") {
    expect_invalid(FiniteMdp<double>());
  }
  SECTION("zero actions make an empty problem") {
    expect_invalid(FiniteMdp<double>(3, 0, 1));
  }
  SECTION("row does not sum to one") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_successor(0, 0, 1, 1, 0.7);
    expect_invalid(mdp);
  }
  SECTION("row sums to one up to rounding passes") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_successor(0, 0, 0, 0, 0.1);
    mdp.set_successor(0, 0, 1, 1, 0.9 + 1e-13);
    CHECK(mdp.validate().ok());
  }
  SECTION("negative probability, even with the right sum") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_successor(0, 0, 0, 0, -0.25);
    mdp.set_successor(0, 0, 1, 1, 1.25);
    expect_invalid(mdp);
  }
  SECTION("NaN probability") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_successor(1, 1, 0, 0, nan);
    expect_invalid(mdp);
  }
  SECTION("successor out of range") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_deterministic(1, 0, 2);
    expect_invalid(mdp);
  }
  SECTION("non-finite stage cost") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_cost(1, 0, inf);
    expect_invalid(mdp);
  }
  SECTION("non-finite terminal cost") {
    FiniteMdp<double> mdp = two_state_problem();
    mdp.set_terminal_cost(0, nan);
    expect_invalid(mdp);
  }
  SECTION("discount outside (0, 1] is refused by the setter, the problem stays valid") {
    FiniteMdp<double> mdp = two_state_problem();
    const double before = mdp.discount();
    CHECK(mdp.set_discount(0.0).status() == Status::InvalidInput);
    CHECK(mdp.set_discount(1.5).status() == Status::InvalidInput);
    CHECK(mdp.set_discount(nan).status() == Status::InvalidInput);
    CHECK(mdp.discount() == before);
    CHECK(mdp.validate().ok());
    CHECK(mdp.set_discount(1.0).ok());
    CHECK(mdp.validate().ok());
  }
}

TEST_CASE("the Bellman residual is zero at a fixed point and NaN for NaN values", "[dp][mdp]") {
  // One action, γ = 0.5, state 0 → state 1 (cost 1), state 1 terminal with h = 4:
  // V = (1 + 0.5·4, 4) = (3, 4) exactly.
  FiniteMdp<double> mdp(2, 1, 1);
  mdp.set_discount(0.5);
  mdp.set_deterministic(0, 0, 1);
  mdp.set_cost(0, 0, 1.0);
  mdp.set_terminal(1);
  mdp.set_terminal_cost(1, 4.0);
  CHECK(ctrl::bellman_residual(mdp, Eigen::Vector2d(3.0, 4.0)) == 0.0);
  CHECK(ctrl::bellman_residual(mdp, Eigen::Vector2d(2.0, 4.0)) == Approx(1.0));
  CHECK(std::isnan(
      ctrl::bellman_residual(mdp, Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 4.0))));
}
