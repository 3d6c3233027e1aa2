// LinearMpc at sizes beyond Eigen's fixed-size limit, with Eigen's default settings: the
// double integrator with N = 200 and a 12-state, 4-input quadrotor with N = 50, as fixed-size
// controllers and as one controller with every size Dynamic. Their plans are checked against
// cvxopt's optimal inputs of the uncondensed QP (tests/data/make_mpc_large_reference.py) and
// against the KKT conditions of the condensed QP built here with plain Eigen products; the
// closed-loop steps allocate nothing, and the fixed and Dynamic controllers give the same plans
// with the same iteration counts. The third problem of the file (the float test's) is checked
// here in double.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>
#include <vector>

#include "support/allocation_counter.hpp"
#include "support/mpc_large_reference.hpp"
#include "support/qp_kkt.hpp"

using ctrl::MpcStart;
using ctrl::Status;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const double inf = std::numeric_limits<double>::infinity();

// Both fixed-size controllers have 200 QP variables: H alone is 200 × 200 (320 KB) and C is
// 402 × 200 or 612 × 200, above Eigen's 128 KB fixed-size limit, so these two compile only
// because such members live on the heap.
using DoubleIntegratorMpc = ctrl::LinearMpc<double, 2, 1, 200>;
using QuadrotorMpc = ctrl::LinearMpc<double, 12, 4, 50>;
using DynamicMpc = ctrl::LinearMpc<double, ctrl::Dynamic, ctrl::Dynamic, ctrl::Dynamic>;

using ctrl_test::Reference;

const std::vector<Reference>& references() {
  static const std::vector<Reference> refs = ctrl_test::read_references();
  return refs;
}

template <class Mpc>
typename Mpc::Problem make_problem(const Reference& r) {
  typename Mpc::Problem p(r.nx, r.nu, r.horizon);
  p.A = r.A, p.B = r.B, p.Q = r.Q, p.R = r.R, p.Qf = r.Qf;
  p.u_min = r.u_min, p.u_max = r.u_max, p.x_min = r.x_min, p.x_max = r.x_max;
  return p;
}

// The condensed QP of LinearMpc for x_0, built independently: X = Φ x_0 + Γ U stacks
// x_1 … x_N; ½UᵀHU + gᵀU with H = 2(ΓᵀQ̄Γ + R̄), g = 2ΓᵀQ̄Φx_0 is 2J up to a constant; its rows
// are the state box for k = 1 … N, then the terminal box (infinite here), then the bounds on U.
struct CondensedQp {
  MatrixXd H, C;
  VectorXd g, l, u, zl, zu;
};

// Every product of the test goes through this one function (one Eigen product instantiation
// for the whole file, which keeps its compile small).
MatrixXd times(const MatrixXd& a, const MatrixXd& b) {
  return a * b;
}

CondensedQp condense(const Reference& r) {
  const Index nx = r.nx, nu = r.nu, N = r.horizon;
  std::vector<MatrixXd> power(static_cast<std::size_t>(N + 1));  // A^0 … A^N
  power[0] = MatrixXd::Identity(nx, nx);
  for (std::size_t k = 1; k <= static_cast<std::size_t>(N); ++k)
    power[k] = times(r.A, power[k - 1]);
  MatrixXd Phi(N * nx, nx), Gamma = MatrixXd::Zero(N * nx, N * nu);
  for (Index k = 0; k < N; ++k) {  // x_{k+1} = A^{k+1} x_0 + Σ_{j≤k} A^{k−j} B u_j
    Phi.middleRows(k * nx, nx) = power[static_cast<std::size_t>(k + 1)];
    for (Index j = 0; j <= k; ++j)
      Gamma.block(k * nx, j * nu, nx, nu) = times(power[static_cast<std::size_t>(k - j)], r.B);
  }
  MatrixXd Qbar = MatrixXd::Zero(N * nx, N * nx), Rbar = MatrixXd::Zero(N * nu, N * nu);
  for (Index k = 0; k < N; ++k) {
    Qbar.block(k * nx, k * nx, nx, nx) = k + 1 < N ? r.Q : r.Qf;
    Rbar.block(k * nu, k * nu, nu, nu) = r.R;
  }
  const MatrixXd Gamma_t = Gamma.transpose(), weighted = times(Gamma_t, Qbar);
  const MatrixXd free = times(Phi, r.x0);  // x_1 … x_N with U = 0
  CondensedQp qp;
  qp.H = 2 * (times(weighted, Gamma) + Rbar);
  qp.g = 2 * times(weighted, free);
  qp.C.resize((N + 1) * nx, N * nu);
  qp.C << Gamma, Gamma.bottomRows(nx);
  qp.l.resize((N + 1) * nx), qp.u.resize((N + 1) * nx);
  qp.l << r.x_min.replicate(N, 1) - free, VectorXd::Constant(nx, -inf);
  qp.u << r.x_max.replicate(N, 1) - free, VectorXd::Constant(nx, inf);
  qp.zl = r.u_min.replicate(N, 1), qp.zu = r.u_max.replicate(N, 1);
  return qp;
}

// x_{t+1} = A x_t + B u_t of the closed loops.
VectorXd next_state(const Reference& r, const VectorXd& x, const VectorXd& u) {
  return times(r.A, x) + times(r.B, u);
}

// What a controller gave: the plan of its first step from x_0 and that step's QP solution, or a
// closed loop's plans. The templates below only run the controller and copy its answers out;
// every check is in the non-template code after them, compiled once for all three controllers.
struct FirstStep {
  bool setup_ok = false;
  Status status = Status::InvalidInput;
  MatrixXd inputs;
  double cost = 0;
  VectorXd z, y, w;
};

template <class Mpc>
FirstStep first_step(const Reference& r) {
  FirstStep out;
  Mpc mpc;
  out.setup_ok = mpc.setup(make_problem<Mpc>(r)).ok();
  const typename Mpc::StateVector x0 = r.x0;
  out.status = mpc.solve(x0).status();
  out.inputs = mpc.plan().inputs, out.cost = mpc.plan().cost;
  out.z = mpc.qp().z(), out.y = mpc.qp().y(), out.w = mpc.qp().w();
  return out;
}

// A closed loop of `steps` steps from x_0 with the start given: every plan, and the allocations
// of the steps themselves (the counter runs around solve() only).
struct Loop {
  bool setup_ok = false;
  bool all_ok = true;
  long allocations = 0;
  std::vector<MatrixXd> inputs;
  std::vector<Index> iterations;
};

template <class Mpc>
Loop closed_loop(const Reference& r, MpcStart start, int steps) {
  Loop loop;
  Mpc mpc;
  loop.setup_ok = mpc.setup(make_problem<Mpc>(r)).ok();
  mpc.set_start(start);
  typename Mpc::StateVector x = r.x0;
  for (int t = 0; t < steps; ++t) {
    ctrl::Outcome step;
    loop.allocations += ctrl_test::count_allocations([&] { step = mpc.solve(x); });
    loop.all_ok = loop.all_ok && step.ok() && !mpc.plan().fallback;
    loop.inputs.push_back(mpc.plan().inputs);
    loop.iterations.push_back(mpc.plan().iterations);
    x = next_state(r, x, mpc.plan().u0());
  }
  return loop;
}

// The checks of a first step against the reference.
void check_first_step(const Reference& r, const FirstStep& step) {
  INFO("nx = " << r.nx << ", nu = " << r.nu << ", N = " << r.horizon);
  REQUIRE(step.setup_ok);
  REQUIRE(step.status == Status::Ok);
  REQUIRE(step.inputs.rows() == r.nu);
  REQUIRE(step.inputs.cols() == r.horizon);
  // cvxopt's inputs agree with the polished solution of their active set to ~3e-10 (printed by
  // the script, which refuses anything above 1e-8); 1e-6 leaves room for the conditioning of
  // the condensed QP (a 200-stage H) on ctrl's side without hiding a wrong plan, whose inputs
  // differ by O(0.1) or more.
  const double du = (step.inputs - r.inputs).cwiseAbs().maxCoeff();
  CHECK(du <= 1e-6);
  // cvxopt's J is accurate to its duality gap (~1e-12) plus multipliers times the input error.
  CHECK(step.cost == Approx(r.cost).epsilon(1e-9));

  const CondensedQp qp = condense(r);
  REQUIRE(step.z.size() == qp.H.rows());
  REQUIRE(step.y.size() == qp.C.rows());
  REQUIRE(step.w.size() == qp.H.rows());
  const ctrl_test::KktResiduals kkt =
      ctrl_test::kkt_residuals(qp.H, qp.g, qp.C, qp.l, qp.u, qp.zl, qp.zu, step.z, step.y, step.w);
  INFO("max |u − u_cvxopt| = " << du << ", KKT: stationarity " << kkt.stationarity << ", primal "
                               << kkt.primal << ", dual sign " << kkt.dual_sign
                               << ", complementarity " << kkt.complementarity);
  CHECK(kkt.worst() <= 1e-9);
  // Some input bound is active (a multiplier and the input at its bound), so a wrong bound or a
  // wrong sign in C would show.
  Index active_inputs = 0;
  for (Index j = 0; j < step.z.size(); ++j)
    if (step.w(j) != 0 && std::min(step.z(j) - qp.zl(j), qp.zu(j) - step.z(j)) <= 1e-9)
      ++active_inputs;
  CHECK(active_inputs > 0);
  CHECK(r.active > 0);
}

// The fixed-size and the Dynamic controller's closed loops for one start: no allocation in a
// step, the same plans (to rounding) and iteration counts; and the plans of the cold start when
// `cold` is given.
void check_loops(const Loop& fixed, const Loop& dynamic, const Loop* cold) {
  REQUIRE(fixed.setup_ok);
  REQUIRE(dynamic.setup_ok);
  CHECK(fixed.all_ok);
  CHECK(dynamic.all_ok);
  CHECK(fixed.allocations == 0);
  CHECK(dynamic.allocations == 0);
  REQUIRE(fixed.inputs.size() == dynamic.inputs.size());
  for (std::size_t t = 0; t < fixed.inputs.size(); ++t) {
    INFO("step " << t);
    const MatrixXd& a = fixed.inputs[t];
    CHECK((a - dynamic.inputs[t]).norm() <= 1e-12 * a.norm());
    CHECK(fixed.iterations[t] == dynamic.iterations[t]);
    if (cold != nullptr) CHECK((a - cold->inputs[t]).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

template <class Fixed>
void check_closed_loops(const Reference& r) {
  INFO("nx = " << r.nx << ", nu = " << r.nu << ", N = " << r.horizon);
  const int steps = 10;
  const Loop cold = closed_loop<Fixed>(r, MpcStart::Cold, steps);
  check_loops(cold, closed_loop<DynamicMpc>(r, MpcStart::Cold, steps), nullptr);
  for (const MpcStart start : {MpcStart::Warm, MpcStart::Shifted}) {
    INFO((start == MpcStart::Warm ? "warm" : "shifted"));
    check_loops(closed_loop<Fixed>(r, start, steps), closed_loop<DynamicMpc>(r, start, steps),
                &cold);
  }
}

}  // namespace

TEST_CASE("the reference data has the three problems") {
  REQUIRE(references().size() == 3);
  CHECK(references()[0].nx == 2);
  CHECK(references()[0].horizon == 200);
  CHECK(references()[1].nx == 12);
  CHECK(references()[1].nu == 4);
  CHECK(references()[1].horizon == 50);
  CHECK(references()[2].nx == 12);
  CHECK(references()[2].horizon == 9);
}

TEST_CASE("a 200-stage double integrator matches cvxopt and its KKT conditions") {
  REQUIRE(references().size() >= 2);
  check_first_step(references()[0], first_step<DoubleIntegratorMpc>(references()[0]));
  check_first_step(references()[0], first_step<DynamicMpc>(references()[0]));
}

TEST_CASE("a 12-state quadrotor over 50 stages matches cvxopt and its KKT conditions") {
  REQUIRE(references().size() >= 2);
  check_first_step(references()[1], first_step<QuadrotorMpc>(references()[1]));
  check_first_step(references()[1], first_step<DynamicMpc>(references()[1]));
  // The float test's problem (test_mpc_linear_mpc_quadrotor_float.cpp), in double.
  REQUIRE(references().size() == 3);
  check_first_step(references()[2], first_step<DynamicMpc>(references()[2]));
}

TEST_CASE("large closed-loop steps allocate nothing, fixed and Dynamic alike") {
  REQUIRE(references().size() >= 2);
  check_closed_loops<DoubleIntegratorMpc>(references()[0]);
  check_closed_loops<QuadrotorMpc>(references()[1]);
}

TEST_CASE("one Dynamic controller takes problems of different sizes in turn") {
  // The same object set up for the quadrotor after the double integrator (and back) resizes its
  // storage and gives cvxopt's plan each time.
  REQUIRE(references().size() >= 2);
  DynamicMpc mpc;
  for (const std::size_t i : {std::size_t(0), std::size_t(1), std::size_t(0)}) {
    const Reference& r = references()[i];
    REQUIRE(mpc.setup(make_problem<DynamicMpc>(r)).ok());
    REQUIRE(mpc.solve(r.x0).ok());
    CHECK((mpc.plan().inputs - r.inputs).cwiseAbs().maxCoeff() <= 1e-6);
  }
}
