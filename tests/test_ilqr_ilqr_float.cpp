// Ilqr in single precision: the pendulum swing-up of test_ilqr_ilqr_pendulum.cpp solved with
// float reaches the optimum at float's precision and reports it as convergence. The optimal
// costs, with and without input bounds, come from scipy by single shooting
// (tests/data/ilqr_pendulum_reference.txt, from make_ilqr_pendulum_reference.py).
//
// What float reaches: the solve stops when the expected reduction falls below the rounding
// error of J, 2(N + 1)ε|J| (IlqrOptions::rounding_tolerance), so its cost lies within that of
// the float optimum, and the float rollout of J carries another (N + 1)ε|J|; with a factor for
// the model's own rounding the float cost agrees with the optimal cost to 4(N + 1)ε_float
// relative (2.9e-5 at N = 60; measured 2.7e-7).

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/ilqr.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>
#include <limits>
#include <string>

#include "support/test_data.hpp"

using namespace ctrl;

namespace {

constexpr int N = 60;

// The swing-up from rest at θ = 2.8 rad from upright, RK4 over 0.05 s steps, in float.
struct SwingUp {
  using X = Vector<float, 2>;
  DiscreteModel<models::Pendulum, float> f = discretize(models::Pendulum{}, 0.05f, Integrator::RK4);
  QuadraticCost<float, 2, 1> cost{X(1, 0.1f).asDiagonal().toDenseMatrix(),
                                  Matrix<float, 1, 1>::Constant(0.05f),
                                  100 * Matrix<float, 2, 2>::Identity(), X::Zero()};
  X x0 = X(2.8f, 0);
};

// The optimal cost without bounds (false) or with |u| ≤ 4 (true), from the reference file.
double optimal_cost(bool bounded) {
  for (const auto& row : ctrl_test::read_rows("ilqr_pendulum_reference.txt"))
    if (row.size() == 2 && row[0] == (bounded ? 1 : 0)) return row[1];
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

TEST_CASE("float iLQR converges on the pendulum swing-up to the optimum") {
  const double optimum = optimal_cost(false);
  REQUIRE(std::isfinite(optimum));
  SwingUp s;
  Ilqr<float, 2, 1> solver(N);
  const auto r = solver.solve(s.f, s.cost, s.x0);
  INFO(r.message());
  REQUIRE(r.ok());
  INFO("float cost " << r->cost << " after " << r->iterations << " iterations ("
                     << to_string(r->converged_by) << "), optimal cost " << optimum);
  const double tolerance = 4.0 * (N + 1) * std::numeric_limits<float>::epsilon();
  CHECK(std::abs(static_cast<double>(r->cost) - optimum) <= tolerance * optimum);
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
        IlqrOptions<float> options;
        options.second_order = ddp;
        options.regularization = regularization;
        if (regularization == Regularization::State) options.mu_initial = 1;
        SwingUp s;
        Ilqr<float, 2, 1> solver(N, options);
        if (bounded)
          REQUIRE(solver.set_input_bounds(Vector<float, 1>(-4.0f), Vector<float, 1>(4.0f)).ok());
        const double optimum = optimal_cost(bounded);
        REQUIRE(std::isfinite(optimum));
        const auto r = solver.solve(s.f, s.cost, s.x0);
        INFO(r.message());
        REQUIRE(r.ok());
        CHECK(std::abs(static_cast<double>(r->cost) - optimum) <= tolerance * optimum);
      }
}

TEST_CASE("With the rounding test off, float finds no decrease near the optimum") {
  SwingUp s;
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
