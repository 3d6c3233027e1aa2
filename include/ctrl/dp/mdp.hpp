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
#include "ctrl/core/types.hpp"

namespace ctrl {

/// A column of indices (states or actions), the storage of the discrete policies.
using IndexVector = Eigen::Matrix<Index, Eigen::Dynamic, 1>;

/// Finite Markov decision problem with S states, A actions and K successor slots per
/// state–action pair, for the Bellman equation of section 3.3.1:
///   V(x) = min_u [ g(x, u) + γ Σ_k p_k(x, u) V(x'_k(x, u)) ]   (non-terminal x),
///   V(x) = h(x)                                                 (terminal x).
///
/// A freshly constructed problem has, for every pair, a single successor (the state itself)
/// with probability one, zero stage and terminal costs, discount 1 and no terminal state.
/// Setters do not check their arguments beyond what is needed to stay in bounds (an out-of-range
/// state, action or slot is ignored and reported by the returned `false`); `validate()` checks
/// the whole problem, and every solver calls it first.
template <typename Scalar = double>
class FiniteMdp {
 public:
  using ScalarVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using ScalarMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using IndexMatrix = Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>;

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

  Index num_states() const noexcept { return states_; }
  Index num_actions() const noexcept { return actions_; }
  /// Successor slots per state–action pair (K).
  Index num_successors() const noexcept { return slots_; }

  /// Sets successor slot k of pair (x, u) to state `next` with probability p.
  bool set_successor(Index x, Index u, Index k, Index next, Scalar p) {
    if (!in_range(x, u) || k < 0 || k >= slots_) return false;
    next_(k, pair(x, u)) = next;
    prob_(k, pair(x, u)) = p;
    return true;
  }

  /// Makes pair (x, u) deterministic: slot 0 goes to `next` with probability one, every
  /// other slot gets probability zero.
  bool set_deterministic(Index x, Index u, Index next) {
    if (!in_range(x, u)) return false;
    next_.col(pair(x, u)).setConstant(next);
    prob_.col(pair(x, u)).setZero();
    prob_(0, pair(x, u)) = Scalar(1);
    return true;
  }

  /// Sets the stage cost g(x, u).
  bool set_cost(Index x, Index u, Scalar g) {
    if (!in_range(x, u)) return false;
    cost_(u, x) = g;
    return true;
  }

  /// Sets the terminal cost h(x): the value of a terminal state, and the cost-to-go at the
  /// end of a finite horizon.
  bool set_terminal_cost(Index x, Scalar h) {
    if (x < 0 || x >= states_) return false;
    terminal_cost_(x) = h;
    return true;
  }

  /// Marks x as terminal (absorbing with value h(x)) or not.
  bool set_terminal(Index x, bool terminal = true) {
    if (x < 0 || x >= states_) return false;
    terminal_(x) = terminal ? 1 : 0;
    return true;
  }

  /// Sets the discount factor γ, which must lie in (0, 1] (checked by `validate()`).
  void set_discount(Scalar gamma) noexcept { discount_ = gamma; }

  Scalar discount() const noexcept { return discount_; }
  Scalar cost(Index x, Index u) const { return cost_(u, x); }
  Scalar terminal_cost(Index x) const { return terminal_cost_(x); }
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
  /// [0, S); the probabilities of a pair not summing to one (within 1e-9, or 1e-4 for float);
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
    const Scalar tol = sum_tolerance();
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
  static Scalar sum_tolerance() {
    return Eigen::NumTraits<Scalar>::epsilon() >= Scalar(1e-10) ? Scalar(1e-4) : Scalar(1e-9);
  }
  bool in_range(Index x, Index u) const { return x >= 0 && x < states_ && u >= 0 && u < actions_; }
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
