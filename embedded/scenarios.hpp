#pragma once
/// \file
/// The closed loops that the firmware runs in float and the host reference runs in double, from
/// the same source: a PID position loop, an LQR design and its closed loop, the exercise-4
/// linear MPC, and the iLQR pendulum swing-up. Each scenario writes its results to a sink
/// (`sink.value(key, index, v)`, `sink.count(key, index, n)`) and runs every controller step
/// through `meter.measure(key, f)`, which on the firmware counts instructions and stack and on
/// the host only calls f; `meter.setup_done()` marks the end of construction and setup (after
/// it the firmware's heap, where it has one, refuses every allocation). A scenario returns 0, or 1
/// when a controller reports a failure status.

#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/lqr/lqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <ctrl/pid/pid.hpp>

namespace ctrl_embedded {

/// Steps of the PID loop (10 s at 100 Hz).
constexpr int pid_steps = 1000;
/// Every how many steps the PID loop reports its output.
constexpr int pid_report_every = 50;

/// A PID position loop on a mass-spring-damper ẍ = −x − 0.5ẋ + u (explicit Euler, dt = 0.01 s)
/// from rest to the setpoint 1, with a filtered derivative on the measurement and an output
/// limit of ±1.5 that the first second saturates (clamping anti-windup at work).
template <typename Scalar, class Sink, class Meter>
int pid_scenario(const Sink& sink, Meter& meter) {
  ctrl::PidParams<Scalar> params;
  params.kp = Scalar(4);
  params.ki = Scalar(2);
  params.kd = Scalar(1);
  params.tf = Scalar(0.02);
  params.u_min = Scalar(-1.5);
  params.u_max = Scalar(1.5);
  auto created = ctrl::Pid<Scalar>::create(params);
  if (!created.ok()) return 1;
  ctrl::Pid<Scalar>& pid = created.value();
  meter.setup_done();
  const Scalar dt = Scalar(0.01);
  const Scalar setpoint = Scalar(1);
  Scalar position = 0, velocity = 0;
  for (int k = 0; k < pid_steps; ++k) {
    ctrl::Result<Scalar> u(Scalar(0));
    meter.measure("pid.update", [&] { u = pid.update(setpoint, position, dt); });
    if (!u.ok()) return 1;
    if (k % pid_report_every == 0) sink.value("pid.u", k, *u);
    const Scalar acceleration = -position - Scalar(0.5) * velocity + *u;
    position += dt * velocity;
    velocity += dt * acceleration;
  }
  sink.value("pid.x", 0, position);
  sink.value("pid.x", 1, velocity);
  return 0;
}

/// The double integrator of exercise 4: A = [1 1; 0 1], B = [0; 1].
template <typename Scalar>
void double_integrator(ctrl::Matrix<Scalar, 2, 2>& A, ctrl::Matrix<Scalar, 2, 1>& B) {
  A << Scalar(1), Scalar(1), Scalar(0), Scalar(1);
  B << Scalar(0), Scalar(1);
}

/// Steps of the LQR and MPC closed loops.
constexpr int closed_loop_steps = 20;

/// The initial state of exercise 4.
template <typename Scalar>
ctrl::Vector<Scalar, 2> exercise_x0() {
  return ctrl::Vector<Scalar, 2>(Scalar(-5.5), Scalar(3));
}

/// `dlqr` on the double integrator with Q = I, R = 10 (the exercise-4 weights), computed in the
/// scenario's scalar (on the device for the firmware), then u = −Kx from exercise 4's x0.
template <typename Scalar, class Sink, class Meter>
int lqr_scenario(const Sink& sink, Meter& meter) {
  ctrl::Matrix<Scalar, 2, 2> A;
  ctrl::Matrix<Scalar, 2, 1> B;
  double_integrator(A, B);
  const ctrl::Matrix<Scalar, 2, 2> Q = ctrl::Matrix<Scalar, 2, 2>::Identity();
  const ctrl::Matrix<Scalar, 1, 1> R = ctrl::Matrix<Scalar, 1, 1>::Constant(Scalar(10));
  ctrl::Matrix<Scalar, 1, 2> K = ctrl::Matrix<Scalar, 1, 2>::Zero();
  ctrl::Matrix<Scalar, 2, 2> P = ctrl::Matrix<Scalar, 2, 2>::Zero();
  bool designed = false;
  meter.measure("lqr.design", [&] {
    const auto design = ctrl::dlqr(A, B, Q, R);
    designed = design.ok();
    K = design->K;
    P = design->P;
  });
  if (!designed) return 1;
  meter.setup_done();
  for (int i = 0; i < 2; ++i)
    sink.value("lqr.K", i, K(0, i));
  for (int i = 0; i < 4; ++i)
    sink.value("lqr.P", i, P(i / 2, i % 2));
  ctrl::Vector<Scalar, 2> x = exercise_x0<Scalar>();
  for (int k = 0; k < closed_loop_steps; ++k) {
    ctrl::Matrix<Scalar, 1, 1> u;
    meter.measure("lqr.step", [&] { u.noalias() = -K * x; });
    sink.value("lqr.u", k, u(0));
    x = A * x + B * u;
  }
  sink.value("lqr.x", 0, x(0));
  sink.value("lqr.x", 1, x(1));
  return 0;
}

/// The controller of exercise 4: horizon 3, terminal weight Qf = Q.
template <typename Scalar>
using ExerciseMpc = ctrl::LinearMpc<Scalar, 2, 1, 3>;

/// Exercise 4: the double integrator, Q = I, R = 10, |u| ≤ 1, −6 ≤ x_1 ≤ 1, |x_2| ≤ 5, N = 3,
/// Qf = Q, no terminal constraint, from x0 = (−5.5, 3) for 20 steps (the case of
/// tests/test_mpc_linear_mpc_exercise.cpp). Reports u_t, the final state and the book's cost
/// Σ xᵀx + 10u².
template <typename Scalar, class Sink, class Meter>
int mpc_scenario(ExerciseMpc<Scalar>& mpc, const Sink& sink, Meter& meter) {
  typename ExerciseMpc<Scalar>::Problem p;
  double_integrator(p.A, p.B);
  p.Q.setIdentity();
  p.R << Scalar(10);
  p.Qf.setIdentity();
  p.u_min << Scalar(-1);
  p.u_max << Scalar(1);
  p.x_min << Scalar(-6), Scalar(-5);
  p.x_max << Scalar(1), Scalar(5);
  if (!mpc.setup(p).ok()) return 1;
  meter.setup_done();
  ctrl::Vector<Scalar, 2> x = exercise_x0<Scalar>();
  Scalar cost = 0;
  for (int k = 0; k < closed_loop_steps; ++k) {
    bool solved = false;
    meter.measure("mpc.step", [&] { solved = mpc.solve(x).ok(); });
    if (!solved) return 1;
    const Scalar u = mpc.plan().u0()(0);
    sink.value("mpc.u", k, u);
    cost += x.squaredNorm() + Scalar(10) * u * u;
    x = p.A * x + p.B * u;
  }
  sink.value("mpc.x", 0, x(0));
  sink.value("mpc.x", 1, x(1));
  sink.value("mpc.cost", 0, cost);
  return 0;
}

/// Stages of the swing-up.
constexpr int swing_up_horizon = 60;

/// The pendulum swing-up of tests/test_ilqr_ilqr_pendulum.cpp: Example 3.3.1's pendulum, RK4
/// over 0.05 s, from rest at θ = 2.8 rad from upright to upright in 60 steps, stage cost
/// ½(θ² + 0.1θ̇² + 0.05u²), terminal cost 50|x|².
template <typename Scalar>
struct SwingUp {
  using X = ctrl::Vector<Scalar, 2>;
  /// The discrete map.
  ctrl::DiscreteModel<ctrl::models::Pendulum, Scalar> f =
      ctrl::discretize(ctrl::models::Pendulum{}, Scalar(0.05), ctrl::Integrator::RK4);
  /// The cost.
  ctrl::QuadraticCost<Scalar, 2, 1> cost{X(Scalar(1), Scalar(0.1)).asDiagonal().toDenseMatrix(),
                                         ctrl::Matrix<Scalar, 1, 1>::Constant(Scalar(0.05)),
                                         Scalar(100) * ctrl::Matrix<Scalar, 2, 2>::Identity(),
                                         X::Zero()};
  /// The initial state.
  X x0 = X(Scalar(2.8), Scalar(0));
};

/// One iLQR solve of the swing-up from u ≡ 0 with the default options. Reports the cost, the
/// iterations, u_0..u_59 and x_N.
template <typename Scalar, class Sink, class Meter>
int ilqr_scenario(ctrl::Ilqr<Scalar, 2, 1>& solver, const Sink& sink, Meter& meter) {
  const SwingUp<Scalar> problem;
  meter.setup_done();
  bool solved = false;
  meter.measure("ilqr.solve",
                [&] { solved = solver.solve(problem.f, problem.cost, problem.x0).ok(); });
  if (!solved) return 1;
  sink.value("ilqr.cost", 0, solver.summary().cost);
  sink.count("ilqr.iterations", 0, static_cast<long>(solver.summary().iterations));
  for (int t = 0; t < swing_up_horizon; ++t)
    sink.value("ilqr.u", t, solver.u_bar(t)(0));
  sink.value("ilqr.x", 0, solver.x_bar(swing_up_horizon)(0));
  sink.value("ilqr.x", 1, solver.x_bar(swing_up_horizon)(1));
  return 0;
}

}  // namespace ctrl_embedded
