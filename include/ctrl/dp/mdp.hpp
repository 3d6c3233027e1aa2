#pragma once
/// \file
/// A finite Markov decision problem (section 3.3.1): states 0..S−1, actions 0..A−1, for every
/// state–action pair up to K successor states with their probabilities, a stage cost g(x, u),
/// a discount factor γ and a terminal cost h(x). Deterministic dynamics are the special case
/// of one successor with probability one. Terminal states end the process: their value is
/// h(x) at every stage, and no action is taken there. Storage is allocated once, at
/// construction.

#include <Eigen/Core>
#include <cmath>

#include "ctrl/core/status.hpp"
#include "ctrl/core/tolerance.hpp"
#include "ctrl/core/types.hpp"

namespace ctrl {

/// Finite Markov decision problem with S states, A actions and K successor slots per
/// state–action pair, for the Bellman equation of section 3.3.1:
///   V(x) = min_u [ g(x, u) + γ Σ_k p_k(x, u) V(x'_k(x, u)) ]   (non-terminal x),
///   V(x) = h(x)                                                 (terminal x).
///
/// A freshly constructed problem has, for every pair, a single successor (the state itself)
/// with probability one, zero stage and terminal costs, discount 1 and no terminal state.
/// Setters check that their indices are in range and return `InvalidInput` naming the wrong one
/// (nothing is changed then); values (probabilities, costs, successor states) are checked by
/// `validate()`, which checks the whole problem and which every solver calls first.
template <typename Scalar = double>
class FiniteMdp {
 public:
  using ScalarVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;  ///< one scalar per state
  using ScalarMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;  ///< scalar table
  using IndexMatrix = Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>;    ///< index table

  /// An empty problem (no states); `validate()` reports it as `InvalidInput`.
  FiniteMdp() = default;

  /// A problem with `num_states` states, `num_actions` actions and `num_successors` successor
  /// slots per pair (all counts at least 1, otherwise the problem is empty and invalid).
  FiniteMdp(Index num_states, Index num_actions, Index num_successors = 1) {
    if (num_states < 1 || num_actions < 1 || num_successors < 1) return;
    states_ = num_states;
    actions_ = num_actions;
    slots_ = num_successors;
    next_.resize(slots_, states_ * actions_);
    prob_.setZero(slots_, states_ * actions_);
    for (Index x = 0; x < states_; ++x) {
      for (Index u = 0; u < actions_; ++u) {
        next_.col(pair(x, u)).setConstant(x);
        prob_(0, pair(x, u)) = Scalar(1);
      }
    }
    cost_.setZero(actions_, states_);
    terminal_cost_.setZero(states_);
    terminal_.setZero(states_);
  }

  /// Number of states (S).
  Index num_states() const noexcept { return states_; }
  /// Number of actions (A).
  Index num_actions() const noexcept { return actions_; }
  /// Successor slots per state–action pair (K).
  Index num_successors() const noexcept { return slots_; }

  /// Sets successor slot k of pair (x, u) to state `next` with probability p. InvalidInput
  /// (nothing changed) when x, u or k is out of range; `next` and p are checked by `validate()`.
  Outcome set_successor(Index x, Index u, Index k, Index next, Scalar p) {
    if (const Outcome r = check_pair(x, u); !r) return r;
    if (k < 0 || k >= slots_)
      return {Status::InvalidInput, "k must be a successor slot in [0, num_successors())"};
    next_(k, pair(x, u)) = next;
    prob_(k, pair(x, u)) = p;
    return {};
  }

  /// Makes pair (x, u) deterministic: slot 0 goes to `next` with probability one, every
  /// other slot gets probability zero. InvalidInput (nothing changed) when x or u is out of
  /// range; `next` is checked by `validate()`.
  Outcome set_deterministic(Index x, Index u, Index next) {
    if (const Outcome r = check_pair(x, u); !r) return r;
    next_.col(pair(x, u)).setConstant(next);
    prob_.col(pair(x, u)).setZero();
    prob_(0, pair(x, u)) = Scalar(1);
    return {};
  }

  /// Sets the stage cost g(x, u). InvalidInput (nothing changed) when x or u is out of range;
  /// g is checked by `validate()`.
  Outcome set_cost(Index x, Index u, Scalar g) {
    if (const Outcome r = check_pair(x, u); !r) return r;
    cost_(u, x) = g;
    return {};
  }

  /// Sets the terminal cost h(x): the value of a terminal state, and the cost-to-go at the
  /// end of a finite horizon. InvalidInput (nothing changed) when x is out of range; h is
  /// checked by `validate()`.
  Outcome set_terminal_cost(Index x, Scalar h) {
    if (const Outcome r = check_state(x); !r) return r;
    terminal_cost_(x) = h;
    return {};
  }

  /// Marks x as terminal (absorbing with value h(x)) or not. InvalidInput (nothing changed)
  /// when x is out of range.
  Outcome set_terminal(Index x, bool terminal = true) {
    if (const Outcome r = check_state(x); !r) return r;
    terminal_(x) = terminal ? 1 : 0;
    return {};
  }

  /// Sets the discount factor γ. InvalidInput (nothing changed) unless γ lies in (0, 1].
  Outcome set_discount(Scalar gamma) noexcept {
    if (!(gamma > Scalar(0) && gamma <= Scalar(1)))
      return {Status::InvalidInput, "gamma (the discount factor) must lie in (0, 1]"};
    discount_ = gamma;
    return {};
  }

  /// The discount factor γ.
  Scalar discount() const noexcept { return discount_; }
  /// The stage cost g(x, u). Precondition: x and u in range.
  Scalar cost(Index x, Index u) const { return cost_(u, x); }
  /// The terminal cost h(x). Precondition: x in range.
  Scalar terminal_cost(Index x) const { return terminal_cost_(x); }
  /// Whether x is terminal. Precondition: x in range.
  bool is_terminal(Index x) const { return terminal_(x) != 0; }
  /// Successor state in slot k of pair (x, u).
  Index successor(Index x, Index u, Index k) const { return next_(k, pair(x, u)); }
  /// Probability of slot k of pair (x, u).
  Scalar probability(Index x, Index u, Index k) const { return prob_(k, pair(x, u)); }
  /// The terminal costs h as a vector of length S.
  const ScalarVector& terminal_costs() const noexcept { return terminal_cost_; }

  /// Expected cost of taking u in x and then following the values V:
  /// Q(x, u) = g(x, u) + γ Σ_k p_k V(x'_k), the term minimized in the Bellman equation.
  /// Precondition: a valid problem and V of length S.
  template <typename DerivedV>
  Scalar q_value(Index x, Index u, const Eigen::DenseBase<DerivedV>& V) const {
    const Index j = pair(x, u);
    Scalar expected(0);
    for (Index k = 0; k < slots_; ++k)
      expected += prob_(k, j) * V(next_(k, j));
    return cost_(u, x) + discount_ * expected;
  }

  /// Checks the whole problem. `InvalidInput` with a message for: no states; a discount outside
  /// (0, 1]; a non-finite or negative transition probability; a successor index outside
  /// [0, S); the probabilities of a pair not summing to one (within
  /// `default_check_tolerance<Scalar>()`: 1e-10 for double, 1e-4 for float);
  /// a non-finite stage or terminal cost.
  Outcome validate() const {
    if (states_ < 1) return {Status::InvalidInput, "the problem has no states"};
    if (!(discount_ > Scalar(0) && discount_ <= Scalar(1)))
      return {Status::InvalidInput, "the discount factor must lie in (0, 1]"};
    if (!prob_.allFinite()) return {Status::InvalidInput, "non-finite transition probability"};
    if ((prob_.array() < Scalar(0)).any())
      return {Status::InvalidInput, "negative transition probability"};
    if ((next_.array() < 0).any() || (next_.array() >= states_).any())
      return {Status::InvalidInput, "successor state index out of range"};
    const Scalar tol = default_check_tolerance<Scalar>();
    for (Index j = 0; j < prob_.cols(); ++j) {
      if (std::abs(prob_.col(j).sum() - Scalar(1)) > tol)
        return {Status::InvalidInput,
                "the transition probabilities of a state-action pair do not sum to one"};
    }
    if (!cost_.allFinite()) return {Status::InvalidInput, "non-finite stage cost"};
    if (!terminal_cost_.allFinite()) return {Status::InvalidInput, "non-finite terminal cost"};
    return {};
  }

 private:
  Outcome check_state(Index x) const {
    if (x < 0 || x >= states_)
      return {Status::InvalidInput, "x must be a state in [0, num_states())"};
    return {};
  }
  Outcome check_pair(Index x, Index u) const {
    if (const Outcome r = check_state(x); !r) return r;
    if (u < 0 || u >= actions_)
      return {Status::InvalidInput, "u must be an action in [0, num_actions())"};
    return {};
  }
  Index pair(Index x, Index u) const { return x * actions_ + u; }

  Index states_ = 0;
  Index actions_ = 0;
  Index slots_ = 0;
  IndexMatrix next_;   // K × (S·A): successor of slot k of pair (x, u) in column x·A + u
  ScalarMatrix prob_;  // K × (S·A): its probability
  ScalarMatrix cost_;  // A × S: g(x, u) in column x
  ScalarVector terminal_cost_;  // h
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 1> terminal_;
  Scalar discount_ = Scalar(1);
};

}  // namespace ctrl
