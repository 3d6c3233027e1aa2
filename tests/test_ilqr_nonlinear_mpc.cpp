// NonlinearMpc on the double integrator (exact zero-order-hold map, dt = 0.1, N = 40) from rest
// at p = 0 to the goal p = 1 with |u| <= 2 and the speed limit v <= v_max as a stage state
// constraint: the first converged step against a plain Ilqr solve when the limit is out of
// reach; closed loops under simulate in the converged and real-time-iteration modes with the
// limit binding; the fall-back; no allocation per step; the time budget. One controller type
// (one constraint) for the whole file, so that it compiles one solver.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/nonlinear_mpc.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/double_integrator.hpp>
#include <limits>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

constexpr int N = 40;
constexpr double dt = 0.1;
using X = Vector<double, 2>;
using U = Vector<double, 1>;
using Mpc = NonlinearMpc<double, 2, 1, 1>;
using Cost = QuadraticCost<double, 2, 1>;

// The exact discretization of p'' = u under a zero-order hold, with its Jacobians.
struct DoubleIntegratorMap {
  static constexpr int nx = 2;
  static constexpr int nu = 1;
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    Vector<T, 2> next;
    next(0) = x(0) + dt * x(1) + 0.5 * dt * dt * u(0);
    next(1) = x(1) + dt * u(0);
    return next;
  }
  void jacobians(const X&, const U&, Matrix<double, 2, 2>& A, Matrix<double, 2, 1>& B) const {
    A << 1, dt, 0, 1;
    B << 0.5 * dt * dt, dt;
  }
};

// v − v_max ≤ 0 at stage t < tight_from and v − v_tight ≤ 0 from there on (t is the problem's
// absolute stage); NaN everywhere when `poison` is set (a forced failure).
struct SpeedLimit {
  double v_max = 0.5;
  Index tight_from = std::numeric_limits<Index>::max();
  double v_tight = 0.5;
  bool poison = false;
  template <class T>
  Vector<T, 1> inequality(Index t, const Vector<T, 2>& x, const Vector<T, 1>&) const {
    Vector<T, 1> c;
    c(0) = poison ? T(std::numeric_limits<double>::quiet_NaN())
                  : T(x(1) - (t < tight_from ? v_max : v_tight));
    return c;
  }
};

// A constraint whose value is its stage index (for the adapter's test).
struct StageConstraint {
  template <class T>
  Vector<T, 1> inequality(Index t, const Vector<T, 2>&, const Vector<T, 1>&) const {
    return Vector<T, 1>::Constant(T(static_cast<double>(t)));
  }
};

const DoubleIntegratorMap map;
const X x0(0.0, 0.0);
const X goal(1.0, 0.0);
const U u_max = U::Constant(2.0);

Cost make_cost() {
  const Matrix<double, 2, 2> Q = Vector<double, 2>(10.0, 1.0).asDiagonal();
  const Matrix<double, 1, 1> R = Matrix<double, 1, 1>::Constant(0.1);
  const Matrix<double, 2, 2> Qf = 100.0 * Matrix<double, 2, 2>::Identity();
  return Cost(Q, R, Qf, goal, U::Zero());
}

Mpc make_mpc(NonlinearMpcMode mode, Index log_capacity = 0, double penalty = 1.0) {
  NonlinearMpcOptions<double> options;
  options.solver.penalty_initial = penalty;
  options.mode = mode;
  options.log_capacity = log_capacity;
  Mpc mpc(N, dt, options);
  REQUIRE(mpc.set_input_bounds(-u_max, u_max).ok());
  return mpc;
}

}  // namespace

TEST_CASE("the first converged step without active constraints is a plain Ilqr solve") {
  const Cost cost = make_cost();
  SpeedLimit far;
  far.v_max = 100.0;  // never reached: every augmented-Lagrangian term is zero
  Mpc mpc = make_mpc(NonlinearMpcMode::Converged);
  const Outcome step = mpc.step(map, cost, far, 0.0, x0);
  REQUIRE(step.ok());

  Ilqr<double, 2, 1> plain(N);
  REQUIRE(plain.set_input_bounds(-u_max, u_max).ok());
  const auto r = plain.solve(map, cost, x0);
  REQUIRE(r.ok());
  CHECK(mpc.u0()(0) == plain.u_bar(0)(0));
  CHECK(mpc.K() == plain.policy_gain(0));
  CHECK(mpc.x0() == x0);
  CHECK(mpc.statistics().outer_iterations == 1);
  CHECK(mpc.statistics().iterations == r->iterations);
  CHECK(mpc.statistics().cost == r->cost);
  CHECK(mpc.statistics().violation == 0.0);
  CHECK_FALSE(mpc.statistics().fallback);
  // feedback() is the plan's affine law about x0.
  const X dx(0.01, -0.02);
  CHECK(mpc.feedback(x0 + dx)(0) ==
        Approx((mpc.u0() - mpc.K() * dx).cwiseMax(-u_max).cwiseMin(u_max)(0)));
}

TEST_CASE("the stage-offset adapters call the user's cost and constraints at absolute stages") {
  struct StageCost {
    double stage(Index t, const X&, const U&) const { return static_cast<double>(t); }
    double terminal(const X&) const { return -1.0; }
  };
  const StageCost c;
  const StageOffsetCost<StageCost> window(c, 7);
  CHECK(window.stage(3, x0, U::Zero()) == 10.0);
  CHECK(window.terminal(x0) == -1.0);
  const StageConstraint k;
  const StageOffsetConstraints<StageConstraint> shifted(k, 5);
  const U u = U::Zero();
  CHECK(shifted.inequality(2, x0, u)(0) == 7.0);
}

TEST_CASE("converged NMPC under simulate respects a binding speed limit and reaches the goal") {
  const Cost cost = make_cost();
  const SpeedLimit limit;  // v <= 0.5
  // The limit binds: the unconstrained optimum from x0 moves faster than 0.5.
  {
    Ilqr<double, 2, 1> plain(N);
    REQUIRE(plain.set_input_bounds(-u_max, u_max).ok());
    REQUIRE(plain.solve(map, cost, x0).ok());
    double v_top = 0;
    for (const auto& x : plain.states())
      v_top = std::max(v_top, x(1));
    CHECK(v_top > 0.7);
  }
  Mpc mpc = make_mpc(NonlinearMpcMode::Converged, 80);
  const auto traj =
      simulate(models::DoubleIntegrator{}, mpc.policy(map, cost, limit), x0, 8.0, dt, 4);
  REQUIRE(traj.ok());
  double v_top = 0;
  for (const auto& x : traj->x)
    v_top = std::max(v_top, x(1));
  CHECK(v_top <= 0.5 + 1e-6);
  CHECK(v_top > 0.5 - 1e-3);  // it rides the limit
  CHECK((traj->x.back() - goal).norm() < 1e-3);
  REQUIRE(mpc.log().size() == 80);
  Index ok = 0;
  for (std::size_t k = 0; k < mpc.log().size(); ++k) {
    const auto& s = mpc.log()[k];
    CHECK(s.stage == static_cast<Index>(k));
    CHECK_FALSE(s.fallback);
    if (s.status == Status::Ok) {
      ++ok;
      CHECK(s.violation <= mpc.options().solver.constraint_tolerance);
    }
  }
  CHECK(ok == 80);  // every converged step passed the solver's certificate
  for (const auto& u : traj->u)
    CHECK(std::abs(u(0)) <= u_max(0));
}

TEST_CASE("the constraints see absolute stages: a limit that tightens at stage 10 holds from 1 s") {
  const Cost cost = make_cost();
  SpeedLimit limit;
  limit.tight_from = 10;
  limit.v_tight = 0.3;
  Mpc mpc = make_mpc(NonlinearMpcMode::Converged);
  const auto traj =
      simulate(models::DoubleIntegrator{}, mpc.policy(map, cost, limit), x0, 8.0, dt, 4);
  REQUIRE(traj.ok());
  double v_early = 0;
  double v_late = 0;
  for (std::size_t k = 0; k < traj->x.size(); ++k)
    (k < 10 ? v_early : v_late) = std::max(k < 10 ? v_early : v_late, traj->x[k](1));
  CHECK(v_early > 0.3 + 1e-3);  // faster than the late limit before stage 10
  CHECK(v_late <= 0.3 + 1e-6);  // a window counted from each step would never tighten
  CHECK((traj->x.back() - goal).norm() < 1e-3);
  CHECK(mpc.statistics().stage == 79);
}

TEST_CASE("real-time-iteration NMPC runs one iteration per step and converges in closed loop") {
  const Cost cost = make_cost();
  const SpeedLimit limit;
  Mpc mpc = make_mpc(NonlinearMpcMode::RealTimeIteration, 100);
  const auto traj =
      simulate(models::DoubleIntegrator{}, mpc.policy(map, cost, limit), x0, 10.0, dt, 4);
  REQUIRE(traj.ok());
  double v_top = 0;
  for (const auto& x : traj->x)
    v_top = std::max(v_top, x(1));
  CHECK(v_top <= 0.5 + 1e-6);
  CHECK((traj->x.back() - goal).norm() < 1e-3);
  REQUIRE(mpc.log().size() == 100);
  CHECK(mpc.log().front().status == Status::Ok);  // the converged first step
  for (std::size_t k = 1; k < mpc.log().size(); ++k) {
    const auto& s = mpc.log()[k];
    CHECK(s.outer_iterations == 1);
    CHECK(s.iterations <= 1);
    CHECK_FALSE(s.fallback);
    CHECK((s.status == Status::Ok || s.status == Status::MaxIterations));
  }
  CHECK(mpc.solver().inner().options().max_iterations == 1);
  CHECK(mpc.solver().options().max_outer_iterations == 1);
  CHECK_FALSE(mpc.solver().inner().options().refresh_gains);
}

TEST_CASE("a converged step before the loop leaves every step of the loop one iteration") {
  // The initialization a real-time loop runs before it starts: one step at t0, converged; the
  // loop's first step at the same t0 shifts nothing and runs the one iteration.
  const Cost cost = make_cost();
  const SpeedLimit limit;
  Mpc mpc = make_mpc(NonlinearMpcMode::RealTimeIteration, 3);
  REQUIRE(mpc.step(map, cost, limit, 0.0, x0).ok());
  const U planned = mpc.u0();
  const ctrl::Outcome first = mpc.step(map, cost, limit, 0.0, x0);
  CHECK((first.ok() || first.status() == Status::MaxIterations));
  REQUIRE(mpc.log().size() == 2);
  CHECK(mpc.log()[0].outer_iterations > 1);
  CHECK(mpc.log()[1].outer_iterations == 1);
  CHECK(mpc.log()[1].iterations <= 1);
  CHECK(mpc.log()[1].stage == 0);
  CHECK((mpc.u0() - planned).norm() <= 1e-6 * std::max(1.0, planned.norm()));
}

TEST_CASE("a failed step falls back to the previous plan's input, clamped, never NaN") {
  const Cost cost = make_cost();
  SpeedLimit limit;
  Mpc mpc = make_mpc(NonlinearMpcMode::Converged);
  REQUIRE(mpc.step(map, cost, limit, 0.0, x0).ok());
  const U planned_next = mpc.solver().inputs()[1];
  const X nan_state(std::numeric_limits<double>::quiet_NaN(), 0.0);

  SECTION("a NaN state") {
    const Outcome step = mpc.step(map, cost, limit, dt, nan_state);
    CHECK(step.status() == Status::InvalidInput);
    CHECK(std::string(step.message()) == "x is not finite");
    CHECK(mpc.statistics().fallback);
    CHECK(mpc.statistics().stage == 1);
    CHECK(mpc.u0() == planned_next);
    CHECK(mpc.K().allFinite());
    CHECK(mpc.feedback(nan_state) == mpc.u0());
  }
  SECTION("a NaN state under tighter bounds") {
    const U tight = U::Constant(0.25 * std::abs(planned_next(0)));
    REQUIRE(mpc.set_input_bounds(-tight, tight).ok());
    mpc.step(map, cost, limit, dt, nan_state);
    CHECK(mpc.statistics().fallback);
    CHECK(std::abs(mpc.u0()(0)) == tight(0));
  }
  SECTION("a NaN time") {
    const Outcome step = mpc.step(map, cost, limit, std::nan(""), x0);
    CHECK(step.status() == Status::InvalidInput);
    CHECK(mpc.statistics().fallback);
    CHECK(mpc.u0().allFinite());
  }
  SECTION("a constraint that fails the solve") {
    limit.poison = true;
    const X x1 = map(x0, mpc.u0());
    const Outcome step = mpc.step(map, cost, limit, dt, x1);
    CHECK(step.status() == Status::NumericalFailure);
    CHECK(mpc.statistics().fallback);
    CHECK(mpc.u0() == planned_next);
    CHECK(mpc.u0().allFinite());
    CHECK(mpc.K().allFinite());
    // The next good step plans again.
    limit.poison = false;
    CHECK(mpc.step(map, cost, limit, 2 * dt, map(x1, mpc.u0())).ok());
    CHECK_FALSE(mpc.statistics().fallback);
  }
  SECTION("under simulate, every input is finite") {
    limit.poison = true;
    const auto traj =
        simulate(models::DoubleIntegrator{}, mpc.policy(map, cost, limit), x0, 1.0, dt, 4);
    REQUIRE(traj.ok());
    for (const auto& u : traj->u)
      CHECK(u.allFinite());
    CHECK(mpc.statistics().fallback);
  }
}

TEST_CASE("an NMPC step allocates nothing") {
  const Cost cost = make_cost();
  SpeedLimit limit;
  for (const NonlinearMpcMode mode :
       {NonlinearMpcMode::Converged, NonlinearMpcMode::RealTimeIteration}) {
    Mpc mpc = make_mpc(mode, 20);
    X x = x0;
    const long allocations = ctrl_test::count_allocations([&] {
      for (Index k = 0; k < 10; ++k) {
        mpc.step(map, cost, limit, static_cast<double>(k) * dt, x);
        x = map(x, mpc.u0());
      }
      limit.poison = true;  // the fall-back path too
      mpc.step(map, cost, limit, 10 * dt, x);
      limit.poison = false;
      mpc.step(map, cost, limit, 11 * dt, X(std::nan(""), 0.0));
    });
    CHECK(allocations == 0);
    CHECK(mpc.log().size() == 12);
  }
}

TEST_CASE("set_guess checks its argument, reset starts over") {
  const Cost cost = make_cost();
  const SpeedLimit limit;
  Mpc mpc = make_mpc(NonlinearMpcMode::Converged, 4);
  CHECK(mpc.set_guess(Mpc::Inputs(N - 1, U::Zero())).status() == Status::InvalidInput);
  CHECK(mpc.set_guess(Mpc::Inputs(N, U(std::nan("")))).status() == Status::InvalidInput);
  REQUIRE(mpc.set_guess(Mpc::Inputs(N, U::Constant(0.1))).ok());
  REQUIRE(mpc.step(map, cost, limit, 0.0, x0).ok());
  const U first = mpc.u0();
  REQUIRE(mpc.step(map, cost, limit, dt, map(x0, first)).ok());
  CHECK(mpc.statistics().step == 1);
  CHECK(mpc.log().size() == 2);
  mpc.reset();
  CHECK(mpc.log().empty());
  REQUIRE(mpc.step(map, cost, limit, 0.0, x0).ok());
  CHECK(mpc.statistics().step == 0);
  CHECK(mpc.statistics().stage == 0);
  CHECK(mpc.u0()(0) == Approx(first(0)).margin(1e-6));  // the same optimum again
}

TEST_CASE("the time budget stops a converged step") {
  const Cost cost = make_cost();
  const SpeedLimit limit;
  NonlinearMpcOptions<double> options;
  options.solver.time_limit = 1e-9;  // spent by the first outer iteration
  Mpc mpc(N, dt, options);
  REQUIRE(mpc.set_input_bounds(-u_max, u_max).ok());
  const Outcome step = mpc.step(map, cost, limit, 0.0, x0);
  CHECK(step.status() == Status::TimeLimit);
  CHECK(mpc.statistics().status == Status::TimeLimit);
  CHECK(mpc.statistics().outer_iterations == 1);
  CHECK(mpc.statistics().time > 1e-9);
  CHECK_FALSE(mpc.statistics().fallback);  // the plan of the one outer iteration is applied
  CHECK(mpc.u0().allFinite());
  CHECK(mpc.u0() == mpc.solver().inputs()[0]);

  NonlinearMpcOptions<double> bad;
  bad.solver.time_limit = -1.0;
  Mpc invalid(N, dt, bad);
  const Outcome rejected = invalid.step(map, cost, limit, 0.0, x0);
  CHECK(rejected.status() == Status::InvalidInput);
  CHECK(std::string(rejected.message()) == "options.time_limit must be finite and >= 0");
  CHECK(invalid.statistics().fallback);
  CHECK(invalid.u0() == U::Zero());
}
