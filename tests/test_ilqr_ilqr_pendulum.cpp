#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

constexpr int N = 60;
using Solver = Ilqr<double, 2, 1>;
using X = Vector<double, 2>;
using U = Vector<double, 1>;

// Swing-up of the pendulum of Example 3.3.1 from near hanging (θ = 2.8 rad from upright) to
// upright, RK4 over 0.05 s steps.
const auto pendulum = discretize(models::Pendulum{}, 0.05, Integrator::RK4);
const X x0(2.8, 0.0);

QuadraticCost<double, 2, 1> swing_up_cost() {
  return QuadraticCost<double, 2, 1>(X(1.0, 0.1).asDiagonal().toDenseMatrix(),
                                     Matrix<double, 1, 1>::Constant(0.05),
                                     100 * Matrix<double, 2, 2>::Identity(), X::Zero());
}

// J(U) by rolling out the discrete map.
double rollout_cost(const QuadraticCost<double, 2, 1>& cost, const Solver::Inputs& u) {
  X x = x0;
  double J = 0;
  for (int t = 0; t < N; ++t) {
    J += cost.stage(t, x, u[t]);
    x = pendulum(x, u[t]);
  }
  return J + cost.terminal(x);
}

}  // namespace

TEST_CASE("iLQR and DDP reach the same optimum of the pendulum swing-up") {
  const auto cost = swing_up_cost();
  IlqrOptions<double> options;
  options.cost_tolerance = 1e-13;
  Solver ilqr(N, options);
  options.second_order = true;
  Solver ddp(N, options);
  const auto a = ilqr.solve(pendulum, cost, x0);
  const auto b = ddp.solve(pendulum, cost, x0);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  INFO("iLQR " << a->iterations << " iterations, DDP " << b->iterations);
  CHECK(a->cost == Approx(b->cost).epsilon(1e-9));
  double du = 0;
  for (int t = 0; t < N; ++t)
    du = std::max(du, std::abs(ilqr.u_bar(t)(0) - ddp.u_bar(t)(0)));
  CHECK(du < 1e-4);
  CHECK(std::abs(ilqr.x_bar(N)(0)) < 0.05);  // upright at the end

  // The cost never increases between accepted iterations.
  for (const Solver* s : {&ilqr, &ddp}) {
    double last = std::numeric_limits<double>::infinity();
    for (const auto& e : s->log()) {
      if (!e.accepted) continue;
      CHECK(e.cost <= last);
      last = e.cost;
    }
  }

  // The returned cost is the rollout's, and its gradient with respect to every control (central
  // differences through the rollout) vanishes at the optimum.
  const Solver::Inputs u = ilqr.inputs();
  CHECK(rollout_cost(cost, u) == Approx(a->cost).epsilon(1e-14));
  const Solver::Inputs zero(N, U::Zero());
  double grad_max = 0, grad0_max = 0;
  for (int t = 0; t < N; ++t) {
    const double h = 1e-6;
    Solver::Inputs up = u, um = u, zp = zero, zm = zero;
    up[t](0) += h;
    um[t](0) -= h;
    zp[t](0) += h;
    zm[t](0) -= h;
    grad_max =
        std::max(grad_max, std::abs(rollout_cost(cost, up) - rollout_cost(cost, um)) / (2 * h));
    grad0_max =
        std::max(grad0_max, std::abs(rollout_cost(cost, zp) - rollout_cost(cost, zm)) / (2 * h));
  }
  INFO("gradient at the optimum " << grad_max << ", at the guess " << grad0_max);
  CHECK(grad_max < 1e-5);
  CHECK(grad_max < 1e-6 * grad0_max);

  // Both regularization placements find the same optimum.
  options.second_order = false;
  options.regularization = Regularization::State;
  options.mu_initial = 1.0;
  Solver state_reg(N, options);
  const auto c = state_reg.solve(pendulum, cost, x0);
  REQUIRE(c.ok());
  CHECK(c->cost == Approx(a->cost).epsilon(1e-9));
}

TEST_CASE("Box limits hold at every step and cost at least the unlimited optimum") {
  const auto cost = swing_up_cost();
  Solver free_solver(N);
  const auto unlimited = free_solver.solve(pendulum, cost, x0);
  REQUIRE(unlimited.ok());
  double peak = 0;
  for (const auto& u : free_solver.inputs())
    peak = std::max(peak, std::abs(u(0)));
  REQUIRE(peak > 4.0);  // the limit below is active

  for (const bool ddp : {false, true}) {
    IlqrOptions<double> options;
    options.second_order = ddp;
    Solver limited(N, options);
    REQUIRE(limited.set_input_bounds(U(-4.0), U(4.0)).ok());
    const auto r = limited.solve(pendulum, cost, x0);
    REQUIRE(r.ok());
    int at_bound = 0;
    for (int t = 0; t < N; ++t) {
      CHECK(std::abs(limited.u_bar(t)(0)) <= 4.0);
      if (std::abs(limited.u_bar(t)(0)) == 4.0) {
        ++at_bound;
        CHECK(limited.K(t).norm() == 0.0);  // clamped direction removed from the feedback
      }
    }
    CHECK(at_bound > 0);
    CHECK(r->cost >= unlimited->cost);
    CHECK(rollout_cost(cost, limited.inputs()) == Approx(r->cost).epsilon(1e-14));
    // The policy's feedback is the time-varying LQR along the limited nominal (every row acts,
    // also where the plan rides the bound): the same recursion written out here on the
    // linearization about (x̄, ū), P_N = Qf, K_t = (R + BᵀPB)⁻¹BᵀPA, P_t = Q + AᵀP(A − BK_t).
    Matrix<double, 2, 2> P = 100 * Matrix<double, 2, 2>::Identity();
    double gain_error = 0;
    double saturated_gain = 0;
    for (int t = N - 1; t >= 0; --t) {
      const auto lin = linearize(pendulum, limited.x_bar(t), limited.u_bar(t));
      const Matrix<double, 1, 1> S =
          Matrix<double, 1, 1>::Constant(0.05) + lin.B.transpose() * P * lin.B;
      const Matrix<double, 1, 2> K = (lin.B.transpose() * P * lin.A) / S(0, 0);
      P = X(1.0, 0.1).asDiagonal().toDenseMatrix() + lin.A.transpose() * P * (lin.A - lin.B * K);
      P = 0.5 * (P + P.transpose()).eval();
      gain_error = std::max(gain_error, (limited.policy_gain(t) - K).norm() / K.norm());
      if (std::abs(limited.u_bar(t)(0)) == 4.0)
        saturated_gain = std::max(saturated_gain, limited.policy_gain(t).norm());
    }
    CHECK(gain_error < 1e-9);
    CHECK(saturated_gain > 1.0);
    // The policy respects the limits away from the nominal too, and the time t = 0.05·k
    // (computed in floating point, so sometimes a hair below k·dt) is stage k.
    const auto policy = limited.policy(0.05);
    REQUIRE(policy.ok());
    CHECK(policy->horizon() == N);
    for (int t = 0; t < N; ++t) {
      const X off = limited.x_bar(t) + X(0.5, -2.0);
      CHECK(policy->stage(0.05 * t) == t);
      CHECK((policy->gain(t) - limited.policy_gain(t)).norm() == 0.0);
      CHECK(std::abs((*policy)(0.05 * t, off)(0)) <= 4.0);
      CHECK(((*policy)(0.05 * t, limited.x_bar(t)) - limited.u_bar(t)).norm() == 0.0);
    }
    CHECK(policy->stage(0.05 * N + 1.0) == N - 1);  // the last law is held after the horizon
    CHECK(limited.policy(0.0).status() == Status::InvalidInput);
    CHECK(limited.policy(NAN).status() == Status::InvalidInput);
  }
}

TEST_CASE("DDP and bounded solves allocate nothing with fixed sizes") {
  const auto cost = swing_up_cost();
  IlqrOptions<double> options;
  options.second_order = true;
  Solver solver(N, options);
  REQUIRE(solver.set_input_bounds(U(-4.0), U(4.0)).ok());
  const Solver::Inputs guess(N, U::Zero());
  bool ok = false;
  const long allocations =
      ctrl_test::count_allocations([&] { ok = solver.solve(pendulum, cost, x0, guess).ok(); });
  CHECK(ok);
  CHECK(allocations == 0);
}

TEST_CASE("A goal with its holding input: the optimum holds the pendulum at an angle") {
  // Held at θ* = 0.5 rad from upright the pendulum needs the torque that cancels gravity,
  // m l² θ̈ = m g l sin θ* + u = 0, so u* = −m g l sin θ* (m = l = 1, g = 9.81).
  const double theta = 0.5;
  const X goal(theta, 0.0);
  const U u_hold(-9.81 * std::sin(theta));
  REQUIRE((pendulum(goal, u_hold) - goal).norm() < 1e-14);  // an equilibrium of the map too
  const Matrix<double, 2, 2> Q = X(1.0, 0.1).asDiagonal().toDenseMatrix();
  const Matrix<double, 1, 1> R = Matrix<double, 1, 1>::Constant(0.05);
  const Matrix<double, 2, 2> Qf = 100 * Matrix<double, 2, 2>::Identity();
  const QuadraticCost<double, 2, 1> held(Q, R, Qf, goal, u_hold);
  const QuadraticCost<double, 2, 1> zero_input(Q, R, Qf, goal);

  // Started at the goal, the optimum is to hold it: u_t = u* at every stage, zero cost.
  Solver solver(N);
  const auto r = solver.solve(pendulum, held, goal, Solver::Inputs(N, U::Zero()));
  REQUIRE(r.ok());
  double du = 0, dx = 0;
  for (int t = 0; t < N; ++t)
    du = std::max(du, std::abs(solver.u_bar(t)(0) - u_hold(0)));
  for (int t = 0; t <= N; ++t)
    dx = std::max(dx, (solver.x_bar(t) - goal).norm());
  CHECK(du < 1e-7);
  CHECK(dx < 1e-7);
  CHECK(r->cost < 1e-12);

  // With u_ref = 0 the weight R pulls the torque toward zero and the pendulum sags off the
  // goal: the trap the reference input removes.
  Solver sagging(N);
  REQUIRE(sagging.solve(pendulum, zero_input, goal, Solver::Inputs(N, U::Zero())).ok());
  CHECK(std::abs(sagging.u_bar(N / 2)(0) - u_hold(0)) > 1.0);
  CHECK((sagging.x_bar(N / 2) - goal).norm() > 0.1);

  // From elsewhere the plan converges to the goal and ends holding it with u*.
  Solver from_rest(N);
  REQUIRE(from_rest.solve(pendulum, held, X(0.0, 0.0)).ok());
  CHECK((from_rest.x_bar(N) - goal).norm() < 1e-3);
  CHECK(std::abs(from_rest.u_bar(N - 1)(0) - u_hold(0)) < 0.02);
}

TEST_CASE("Without refresh_gains a solve ends after its step, with that iteration's gains") {
  // Three one-iteration solves of the swing-up from u ≡ 0, with and without the input box:
  // `at_guess` runs no iteration (its gains are the backward pass about the guess), `fresh`
  // one iteration with the default refresh, `kept` the same iteration without it. kept's
  // nominal is fresh's bit for bit, and its gains are at_guess's: those of the backward pass
  // about the nominal before the step, also as policy gains under bounds.
  const auto cost = swing_up_cost();
  for (const bool bounded : {false, true}) {
    INFO((bounded ? "bounded" : "unbounded"));
    IlqrOptions<double> none, one, one_kept;
    none.max_iterations = 0;
    one.max_iterations = one_kept.max_iterations = 1;
    one_kept.refresh_gains = false;
    Solver at_guess(N, none), fresh(N, one), kept(N, one_kept);
    for (Solver* s : {&at_guess, &fresh, &kept})
      if (bounded) REQUIRE(s->set_input_bounds(U(-4.0), U(4.0)).ok());
    REQUIRE(at_guess.solve(pendulum, cost, x0).status() == Status::MaxIterations);
    const auto a = fresh.solve(pendulum, cost, x0);
    const auto b = kept.solve(pendulum, cost, x0);
    REQUIRE(a.status() == Status::MaxIterations);
    REQUIRE(b.status() == Status::MaxIterations);
    REQUIRE(b->iterations == 1);
    CHECK(b->cost == a->cost);
    double moved = 0;
    for (int t = 0; t < N; ++t) {
      CHECK(kept.u_bar(t) == fresh.u_bar(t));
      CHECK(kept.K(t) == at_guess.K(t));
      CHECK(kept.policy_gain(t) == kept.K(t));
      moved = std::max(moved, (fresh.K(t) - kept.K(t)).cwiseAbs().maxCoeff());
    }
    CHECK(moved > 1e-6);  // the refreshed gains belong to another nominal
  }
}
