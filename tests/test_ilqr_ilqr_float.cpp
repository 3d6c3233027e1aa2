// Ilqr in single precision: the pendulum swing-up of test_ilqr_ilqr_pendulum.cpp solved with
// float reaches the double optimum at float's precision and reports it as convergence.
//
// What float reaches: the solve stops when the expected reduction falls below the rounding
// error of J, 2(N + 1)ε|J| (IlqrOptions::rounding_tolerance), so its cost lies within that of
// the float optimum, and the float rollout of J carries another (N + 1)ε|J|; with a factor for
// the model's own rounding the float cost agrees with the double cost to 4(N + 1)ε_float
// relative (2.9e-5 at N = 60; measured 2.7e-7).

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>
#include <limits>
#include <string>

using namespace ctrl;

namespace {

constexpr int N = 60;

// The swing-up from rest at θ = 2.8 rad from upright, RK4 over 0.05 s steps, in scalar T.
template <typename T>
struct SwingUp {
  using X = Vector<T, 2>;
  DiscreteModel<models::Pendulum, T> f = discretize(models::Pendulum{}, T(0.05), Integrator::RK4);
  QuadraticCost<T, 2, 1> cost{X(T(1), T(0.1)).asDiagonal().toDenseMatrix(),
                              Matrix<T, 1, 1>::Constant(T(0.05)),
                              T(100) * Matrix<T, 2, 2>::Identity(), X::Zero()};
  X x0 = X(T(2.8), T(0));
};

}  // namespace

TEST_CASE("float iLQR converges on the pendulum swing-up to the double optimum") {
  SwingUp<double> d;
  Ilqr<double, 2, 1> reference(N);
  const auto exact = reference.solve(d.f, d.cost, d.x0);
  REQUIRE(exact.ok());

  SwingUp<float> s;
  Ilqr<float, 2, 1> solver(N);
  const auto r = solver.solve(s.f, s.cost, s.x0);
  INFO(r.message());
  REQUIRE(r.ok());
  INFO("float cost " << r->cost << " after " << r->iterations << " iterations ("
                     << to_string(r->converged_by) << "), double cost " << exact->cost);
  const double tolerance = 4.0 * (N + 1) * std::numeric_limits<float>::epsilon();
  CHECK(std::abs(static_cast<double>(r->cost) - exact->cost) <= tolerance * exact->cost);
  CHECK(std::abs(solver.x_bar(N)(0)) < 0.05f);  // upright at the end
  CHECK(std::abs(solver.x_bar(N)(1)) < 0.05f);
  // The reported cost is the float rollout's, and the stored states follow the float model.
  float J = 0;
  Vector<float, 2> x = s.x0;
  for (int t = 0; t < N; ++t) {
    CHECK((x - solver.x_bar(t)).cwiseAbs().maxCoeff() == 0.0f);
    J += s.cost.stage(t, x, solver.u_bar(t));
    x = s.f(x, solver.u_bar(t));
  }
  J += s.cost.terminal(x);
  CHECK(J == r->cost);
}

TEST_CASE("float iLQR and DDP, either regularization, with and without bounds") {
  const double tolerance = 4.0 * (N + 1) * std::numeric_limits<float>::epsilon();
  for (const bool ddp : {false, true})
    for (const Regularization regularization : {Regularization::Control, Regularization::State})
      for (const bool bounded : {false, true}) {
        INFO("DDP " << ddp << ", state regularization " << (regularization == Regularization::State)
                    << ", bounds " << bounded);
        IlqrOptions<double> d_options;
        IlqrOptions<float> f_options;
        d_options.second_order = f_options.second_order = ddp;
        d_options.regularization = f_options.regularization = regularization;
        if (regularization == Regularization::State)
          d_options.mu_initial = f_options.mu_initial = 1;
        SwingUp<double> d;
        SwingUp<float> s;
        Ilqr<double, 2, 1> reference(N, d_options);
        Ilqr<float, 2, 1> solver(N, f_options);
        if (bounded) {
          REQUIRE(reference.set_input_bounds(Vector<double, 1>(-4.0), Vector<double, 1>(4.0)).ok());
          REQUIRE(solver.set_input_bounds(Vector<float, 1>(-4.0f), Vector<float, 1>(4.0f)).ok());
        }
        const auto exact = reference.solve(d.f, d.cost, d.x0);
        REQUIRE(exact.ok());
        const auto r = solver.solve(s.f, s.cost, s.x0);
        INFO(r.message());
        REQUIRE(r.ok());
        CHECK(std::abs(static_cast<double>(r->cost) - exact->cost) <= tolerance * exact->cost);
      }
}

TEST_CASE("With the rounding test off, float finds no decrease near the optimum") {
  SwingUp<float> s;
  IlqrOptions<float> options;
  options.rounding_tolerance = 0;
  Ilqr<float, 2, 1> solver(N, options);
  const auto r = solver.solve(s.f, s.cost, s.x0);
  CHECK(r.status() == Status::NumericalFailure);
  CHECK(r->converged_by == ConvergenceTest::None);

  options.rounding_tolerance = std::numeric_limits<float>::quiet_NaN();
  CHECK(solver.set_options(options).status() == Status::InvalidInput);
  CHECK(std::string(solver.solve(s.f, s.cost, s.x0).message()) ==
        "options.rounding_tolerance must be finite and >= 0");
}
