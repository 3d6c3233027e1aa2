// TimeVaryingMpc in single precision: the drifting oscillator with an affine push of
// test_mpc_time_varying_mpc.cpp on a receding horizon (shift_stages and a new last stage at every
// step), with its input bound and a velocity bound active, solved in float against cvxopt's
// closed loop (tests/data/mpc_float_reference.txt, from make_mpc_float_reference.py); the float
// steps (condensing, factoring, solving, shifting) allocate nothing; a negative R and an
// unreachable state bound give double's statuses.
//
// What float reaches (the bound of test_mpc_linear_mpc_float.cpp): a QP with a fixed active set
// moves its solution by at most about κ(H) ε relative to its size under relative perturbations ε
// of its data, κ(H) the condition number of the step's condensed Hessian H = 2(ΓᵀQ̄Γ + R̄), which
// changes with the stages; with 16 roundings per entry and the errors of k earlier steps carried
// by a contracting closed loop, the applied inputs agree with exact ones to 16 (k + 1) κ(H)
// ε_float, the data's scale being 1. Measured (R = 0.02, κ(H) up to 134, 60 steps): the inputs
// agree to 0.20 κ(H) ε (3.2e-6), the final states to 1.7e-8; the float plans meet the velocity
// bound to 1.9e-7, inside the float QP's acceptance (primal_tolerance = 64 ε along a row normal).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/time_varying_mpc.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "support/mpc_float_reference.hpp"
#include "test_mpc_time_varying_plant.hpp"

namespace {

constexpr int N = 8;
constexpr int steps = 60;

using Tv = ctrl::TimeVaryingMpc<float, 2, 1, N>;

// The plant of test_mpc_time_varying_plant.hpp.
using ctrl_test::time_varying_stage;

// The same weights at every stage: Q = diag(1.5, 0.5), R = 0.02 (a tenth of the double test's,
// for a less well-conditioned H), Qf = 5 I, zero references.
const Eigen::Matrix2f Q = Eigen::Vector2f(1.5f, 0.5f).asDiagonal();
constexpr float R = 0.02f, Qf = 5;

// Stage `model` of the plant as stage k of the horizon of mpc, in float, with input weight r.
ctrl::Outcome set_stage(Tv& mpc, int k, int model, float r = R) {
  const auto s = time_varying_stage(model);
  const Eigen::Matrix2f A = s.A.cast<float>();
  const Eigen::Vector2f B = s.B.cast<float>(), c = s.c.cast<float>(),
                        zero = Eigen::Vector2f::Zero();
  const Eigen::Matrix<float, 1, 1> weight(r), u_ref(0.0f);
  return mpc.set_stage(k, A, B, c, Q, weight, zero, u_ref);
}

void set_up(Tv& mpc) {
  Tv::Problem p;
  p.u_min << -0.5f;
  p.u_max << 0.5f;
  p.x_min << -2, -0.3f;
  p.x_max << 2, 1;
  REQUIRE(mpc.setup(p).ok());
  for (int k = 0; k < N; ++k)
    REQUIRE(set_stage(mpc, k, k).ok());
  REQUIRE(mpc.set_terminal(Qf * Eigen::Matrix2f::Identity(), Eigen::Vector2f::Zero()).ok());
}

}  // namespace

TEST_CASE("float TimeVaryingMpc on a receding horizon follows cvxopt's closed loop") {
  const auto reference = ctrl_test::read_mpc_float_reference(ctrl_test::MpcFloatCase::TimeVarying);
  REQUIRE(reference.size() == static_cast<std::size_t>(steps));
  Tv mpc;
  set_up(mpc);
  const double eps = std::numeric_limits<float>::epsilon();
  const double tolerance_f = 64 * eps;  // the float QP's documented primal_tolerance
  Eigen::Vector2d x(0.5, 0);            // the scale max(1, ‖x0‖∞) of the data is 1
  Eigen::Vector2f xf = x.cast<float>();
  double worst = 0, kappa_max = 0, worst_excess = 0;
  bool input_active = false, velocity_active = false;
  long allocations = 0;
  for (int t = 0; t < steps; ++t) {
    // Step t of the reference: the horizon of the model's stages t … t + N − 1.
    const double u = reference[t].u0, kappa = reference[t].kappa;
    kappa_max = std::max(kappa_max, kappa);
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
    const double uf = mpc.plan().u0()(0);
    input_active = input_active || std::abs(u) >= 0.5 - 1e-9;
    velocity_active = velocity_active || reference[t].velocity <= -0.3 + 1e-9;
    // The applied inputs agree to the κ(H) ε bound of the file comment, with this step's κ(H).
    CHECK(std::abs(uf - u) <= 16.0 * (t + 1) * kappa * eps);
    worst = std::max(worst, std::abs(uf - u) / (kappa * eps));
    // The float plan meets its boxes to the float QP's acceptance, primal_tolerance along the
    // unit normal of a row (times the row's norm, a row of Γ for a state), and, for the states,
    // the rounding of their float re-prediction over the N stages (N ε, the states below 1).
    CHECK(mpc.plan().inputs.cwiseAbs().maxCoeff() <= 0.5 + tolerance_f * 0.5);
    CHECK(mpc.plan().states.row(1).tail(N).minCoeff() >=
          -0.3 - tolerance_f * std::max(1.0, reference[t].row_norm) - N * eps);
    worst_excess =
        std::max(worst_excess, -0.3 - double(mpc.plan().states.row(1).tail(N).minCoeff()));
    // The plant is the model's stage t.
    const auto now = time_varying_stage(t);
    x = now.A * x + now.B * u + now.c;
    const Eigen::Matrix2f Af = now.A.cast<float>();
    const Eigen::Vector2f Bf = now.B.cast<float>(), cf = now.c.cast<float>();
    xf = Af * xf + Bf * mpc.plan().u0()(0) + cf;
  }
  INFO("κ(H) up to " << kappa_max << ", worst |u_float − u_cvxopt| = " << worst
                     << " κ(H) ε, worst velocity below its bound " << worst_excess);
  CHECK(allocations == 0);
  CHECK(input_active);     // the case exercises the input bound
  CHECK(velocity_active);  // and a state row
  CHECK((xf.cast<double>() - x).cwiseAbs().maxCoeff() <= 16.0 * steps * kappa_max * eps);
  CHECK(xf.norm() < 0.1);  // regulated against the drift and the push
}

TEST_CASE("float TimeVaryingMpc failures are those of double") {
  Tv mpc;
  set_up(mpc);
  // A negative R at one stage makes the condensed Hessian indefinite: NotConvex, and the
  // fall-back holds the reference input (zero).
  REQUIRE(set_stage(mpc, 3, 3, -5.0f).ok());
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
