// TimeVaryingMpc in single precision: the drifting oscillator with an affine push of
// test_mpc_time_varying_mpc.cpp on a receding horizon (shift_stages and a new last stage at every
// step), with its input bound and a velocity bound active, solved in float against the double
// TimeVaryingMpc in closed loop; the float steps (condensing, factoring, solving, shifting)
// allocate nothing; a negative R and an unreachable state bound give double's statuses.
//
// What float reaches (the bound of test_mpc_linear_mpc_float.cpp): a QP with a fixed active set
// moves its solution by at most about κ(H) ε relative to its size under relative perturbations ε
// of its data, κ(H) the condition number of the step's condensed Hessian H = 2(ΓᵀQ̄Γ + R̄), which
// changes with the stages; with 16 roundings per entry and the errors of k earlier steps carried
// by a contracting closed loop, the applied inputs agree with double's to 16 (k + 1) κ(H) ε_float,
// the data's scale being 1. Measured (R = 0.02, κ(H) up to 134, 60 steps): the inputs agree to
// 0.20 κ(H) ε (3.2e-6), the final states to 1.7e-8; the float plans meet the velocity bound to
// 1.9e-7, inside the float QP's acceptance (primal_tolerance = 64 ε along a row normal).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/linalg/symmetric_eigenvalues.hpp>
#include <ctrl/mpc/time_varying_mpc.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "test_mpc_time_varying_plant.hpp"

namespace {

constexpr int N = 8;
constexpr int steps = 60;

template <typename Scalar>
using Tv = ctrl::TimeVaryingMpc<Scalar, 2, 1, N>;

// The plant of test_mpc_time_varying_plant.hpp.
using ctrl_test::time_varying_stage;

// The same weights at every stage: Q = diag(1.5, 0.5), R = 0.02 (a tenth of the double test's,
// for a less well-conditioned H), Qf = 5 I, zero references.
const Eigen::Matrix2d Q = Eigen::Vector2d(1.5, 0.5).asDiagonal();
constexpr double R = 0.02, Qf = 5;

// Stage `model` of the plant as stage k of the horizon of mpc, in mpc's scalar.
template <typename Scalar>
ctrl::Outcome set_stage(Tv<Scalar>& mpc, int k, int model) {
  const auto s = time_varying_stage(model);
  using M = ctrl::Matrix<Scalar, 2, 2>;
  using V = ctrl::Vector<Scalar, 2>;
  using U = ctrl::Matrix<Scalar, 1, 1>;
  return mpc.set_stage(k, M(s.A.cast<Scalar>()), V(s.B.cast<Scalar>()), V(s.c.cast<Scalar>()),
                       M(Q.cast<Scalar>()), U::Constant(Scalar(R)), V::Zero(), U::Zero());
}

template <typename Scalar>
void set_up(Tv<Scalar>& mpc) {
  typename Tv<Scalar>::Problem p;
  p.u_min << Scalar(-0.5);
  p.u_max << Scalar(0.5);
  p.x_min << Scalar(-2), Scalar(-0.3);
  p.x_max << Scalar(2), Scalar(1);
  REQUIRE(mpc.setup(p).ok());
  for (int k = 0; k < N; ++k)
    REQUIRE(set_stage(mpc, k, k).ok());
  REQUIRE(mpc.set_terminal(Scalar(Qf) * ctrl::Matrix<Scalar, 2, 2>::Identity(),
                           ctrl::Vector<Scalar, 2>::Zero())
              .ok());
}

// κ(H) of the condensed Hessian H = 2(ΓᵀQ̄Γ + R I) of the horizon of stages first … first + N − 1,
// Γ built column by column as the response of x_1 … x_N to a unit input by simulating the double
// stages (independent of the controller's condensing), and the largest norm of a row of Γ.
struct Condensed {
  double kappa = 0, row_norm = 0;
};
Condensed condensed(int first) {
  Eigen::MatrixXd gamma(2 * N, N), weighted(2 * N, N);
  for (int j = 0; j < N; ++j) {
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    for (int k = 0; k < N; ++k) {
      const auto s = time_varying_stage(first + k);
      x = s.A * x + s.B * (k == j ? 1.0 : 0.0);  // the affine terms cancel in a difference
      gamma.block(2 * k, j, 2, 1) = x;
      weighted.block(2 * k, j, 2, 1) = (k + 1 < N ? Q : Qf * Eigen::Matrix2d::Identity()) * x;
    }
  }
  Eigen::MatrixXd H = 2 * gamma.transpose() * weighted;
  H.diagonal().array() += 2 * R;
  const auto lambda = ctrl::symmetric_eigenvalues(H);
  REQUIRE(lambda.ok());
  return {lambda->maxCoeff() / lambda->minCoeff(), gamma.rowwise().norm().maxCoeff()};
}

}  // namespace

TEST_CASE("float TimeVaryingMpc on a receding horizon follows the double closed loop") {
  Tv<double> reference;
  Tv<float> mpc;
  set_up(reference);
  set_up(mpc);
  const double eps = std::numeric_limits<float>::epsilon();
  const double tolerance_f = 64 * eps;  // the float QP's documented primal_tolerance
  Eigen::Vector2d x(0.5, 0);            // the scale max(1, ‖x0‖∞) of the data is 1
  Eigen::Vector2f xf = x.cast<float>();
  double worst = 0, kappa_max = 0, worst_excess = 0;
  bool input_active = false, velocity_active = false;
  long allocations = 0;
  for (int t = 0; t < steps; ++t) {
    // The horizon of step t holds the model's stages t … t + N − 1.
    const Condensed qp = condensed(t);
    kappa_max = std::max(kappa_max, qp.kappa);
    ctrl::Outcome out;
    bool moved = false;
    allocations += ctrl_test::count_allocations([&] {
      out = mpc.solve(xf);
      mpc.shift_stages();
      moved = set_stage(mpc, N - 1, t + N).ok();
    });
    INFO("step " << t << ": " << out.message());
    REQUIRE(out.ok());
    REQUIRE(moved);
    REQUIRE(reference.solve(x).ok());
    const auto& plan = reference.plan();
    const double u = plan.u0()(0), uf = mpc.plan().u0()(0);
    input_active = input_active || std::abs(u) >= 0.5 - 1e-9;
    velocity_active = velocity_active || plan.states.row(1).minCoeff() <= -0.3 + 1e-9;
    // The applied inputs agree to the κ(H) ε bound of the file comment, with this step's κ(H).
    CHECK(std::abs(uf - u) <= 16.0 * (t + 1) * qp.kappa * eps);
    worst = std::max(worst, std::abs(uf - u) / (qp.kappa * eps));
    // The float plan meets its boxes to the float QP's acceptance, primal_tolerance along the
    // unit normal of a row (times the row's norm, a row of Γ for a state), and, for the states,
    // the rounding of their float re-prediction over the N stages (N ε, the states below 1).
    CHECK(mpc.plan().inputs.cwiseAbs().maxCoeff() <= 0.5 + tolerance_f * 0.5);
    CHECK(mpc.plan().states.row(1).tail(N).minCoeff() >=
          -0.3 - tolerance_f * std::max(1.0, qp.row_norm) - N * eps);
    worst_excess =
        std::max(worst_excess, -0.3 - double(mpc.plan().states.row(1).tail(N).minCoeff()));
    reference.shift_stages();
    REQUIRE(set_stage(reference, N - 1, t + N).ok());
    // The plant is the model's stage t.
    const auto now = time_varying_stage(t);
    x = now.A * x + now.B * u + now.c;
    xf = now.A.cast<float>() * xf + now.B.cast<float>() * mpc.plan().u0() + now.c.cast<float>();
  }
  INFO("κ(H) up to " << kappa_max << ", worst |u_float − u_double| = " << worst
                     << " κ(H) ε, worst velocity below its bound " << worst_excess);
  CHECK(allocations == 0);
  CHECK(input_active);     // the case exercises the input bound
  CHECK(velocity_active);  // and a state row
  CHECK((xf.cast<double>() - x).cwiseAbs().maxCoeff() <= 16.0 * steps * kappa_max * eps);
  CHECK(x.norm() < 0.1);  // regulated against the drift and the push
}

TEST_CASE("float TimeVaryingMpc failures are those of double") {
  Tv<float> mpc;
  set_up(mpc);
  // A negative R at one stage makes the condensed Hessian indefinite: NotConvex, and the
  // fall-back holds the reference input (zero).
  const auto s = time_varying_stage(3);
  using U = ctrl::Matrix<float, 1, 1>;
  REQUIRE(mpc.set_stage(3, s.A.cast<float>(), s.B.cast<float>(), s.c.cast<float>(), Q.cast<float>(),
                        U::Constant(-5.0f), Eigen::Vector2f::Zero(), U::Zero())
              .ok());
  CHECK(mpc.solve(Eigen::Vector2f(0.5f, 0)).status() == ctrl::Status::NotConvex);
  CHECK(mpc.plan().fallback);
  CHECK(mpc.plan().inputs.isZero(0));
  REQUIRE(set_stage(mpc, 3, 3).ok());
  CHECK(mpc.solve(Eigen::Vector2f(0.5f, 0)).ok());
  // From x₂ = −2, far below x₂ ≥ −0.3, and |u| ≤ 0.5 cannot lift x₂ above −0.3 in one step:
  // Infeasible, and the fall-back plan.
  CHECK(mpc.solve(Eigen::Vector2f(0, -2)).status() == ctrl::Status::Infeasible);
  CHECK(mpc.plan().fallback);
}
