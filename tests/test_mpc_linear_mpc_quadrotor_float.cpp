// LinearMpc<float, 12, 4, 9> on a quadrotor about hover whose condensed Hessian has
// κ(H) = 1.33e5 (the third problem of tests/data/make_mpc_large_reference.py: R = 0.001 I,
// N = 9, Qf the DARE solution, input bounds active). float's input-check tolerance 1e-4 would
// call that H singular; the QP's definiteness_tolerance 16ε accepts κ(H) up to 5.2e5.
//
// What float reaches: the first plan within 2.9e-5 of cvxopt's double optimum (the bound,
// 4 κ(H) ε_float = 0.063 of the unit input scale, is what a fixed active set's conditioning
// allows); a closed loop whose steps all succeed without allocating.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "support/mpc_large_reference.hpp"

namespace {

using Mpc = ctrl::LinearMpc<float, 12, 4, 9>;

// κ(H) printed by make_mpc_large_reference.py for this problem.
constexpr double kappa = 1.33e5;
constexpr double eps = std::numeric_limits<float>::epsilon();

Mpc::Problem float_problem(const ctrl_test::Reference& r) {
  Mpc::Problem p;
  p.A = r.A.cast<float>(), p.B = r.B.cast<float>(), p.Q = r.Q.cast<float>();
  p.R = r.R.cast<float>(), p.Qf = r.Qf.cast<float>();
  p.u_min = r.u_min.cast<float>(), p.u_max = r.u_max.cast<float>();
  p.x_min = r.x_min.cast<float>(), p.x_max = r.x_max.cast<float>();
  return p;
}

const ctrl_test::Reference& hover() {
  static const std::vector<ctrl_test::Reference> refs = ctrl_test::read_references();
  REQUIRE(refs.size() == 3);
  REQUIRE(refs[2].nx == 12);
  REQUIRE(refs[2].horizon == 9);
  return refs[2];
}

}  // namespace

TEST_CASE("the QP's definiteness tolerance is max(1e-10, 16 eps) for each scalar") {
  CHECK(ctrl::QpOptions<double>{}.definiteness_tolerance == 1e-10);
  CHECK(ctrl::QpOptions<float>{}.definiteness_tolerance ==
        16 * std::numeric_limits<float>::epsilon());
}

TEST_CASE("a float quadrotor MPC with κ(H) = 1.3e5 sets up and matches cvxopt's plan") {
  const ctrl_test::Reference& r = hover();
  Mpc mpc;
  const ctrl::Outcome set = mpc.setup(float_problem(r));
  INFO(ctrl::to_string(set.status()) << " " << set.message());
  REQUIRE(set.ok());
  const Mpc::StateVector x0 = r.x0.cast<float>();
  REQUIRE(mpc.solve(x0).ok());
  const double gap = (mpc.plan().inputs.cast<double>() - r.inputs).cwiseAbs().maxCoeff();
  INFO("max |u_float − u_cvxopt| = " << gap);
  CHECK(gap <= 4 * kappa * eps);
  CHECK(r.active > 0);  // input bounds bind in the optimal plan

  // The input checks' tolerance (κ up to 1e4) rejects the same H.
  Mpc strict;
  strict.qp().options().definiteness_tolerance = ctrl::default_check_tolerance<float>();
  CHECK(strict.setup(float_problem(r)).status() == ctrl::Status::NotConvex);
}

TEST_CASE("the float quadrotor closed loop succeeds at every step without allocating") {
  const ctrl_test::Reference& r = hover();
  Mpc mpc;
  const Mpc::Problem p = float_problem(r);
  REQUIRE(mpc.setup(p).ok());
  mpc.set_start(ctrl::MpcStart::Shifted);
  Mpc::StateVector x = r.x0.cast<float>();
  long allocations = 0;
  bool all_ok = true;
  for (int t = 0; t < 250; ++t) {
    ctrl::Outcome step;
    allocations += ctrl_test::count_allocations([&] { step = mpc.solve(x); });
    all_ok = all_ok && step.ok() && !mpc.plan().fallback;
    const Mpc::InputVector u = mpc.plan().u0();
    CHECK(u.cwiseAbs().maxCoeff() <= 0.5f);
    x = p.A * x + p.B * u;
  }
  CHECK(all_ok);
  CHECK(allocations == 0);
  INFO("final state " << x.transpose());
  CHECK(x.cwiseAbs().maxCoeff() < 0.05f);
}
