// The affine-quadratic Riccati recursion (eqs. 3.27–3.31) against the same problem stacked as one
// equality-constrained QP and solved through its KKT system, against rolling its policy forward,
// and its hooks, failure statuses and allocation behaviour.
//
// The fixed-size tests share one size (2 states, 2 inputs); the modification-hook test (3 states,
// 2 inputs) and the failure statuses (2 states, 1 input) have run-time sizes. Every solve passes
// its stages through one functor type, and the hook tests pass one modification and one gain-step
// type whose behaviour is chosen at run time: each distinct argument type of `solve` compiles the
// recursion once more.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/riccati_recursion.hpp"
#include "support/allocation_counter.hpp"
#include "support/lqr_reference.hpp"

namespace {

using ctrl_test::mul;
using ctrl_test::tr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

template <int Nx, int Nu>
using Stage = ctrl::AffineQuadraticStage<double, Nx, Nu>;
template <int Nx, int Nu>
using Stages = std::vector<Stage<Nx, Nu>, Eigen::aligned_allocator<Stage<Nx, Nu>>>;

template <int Nx, int Nu>
struct Problem {
  Stages<Nx, Nu> stages;
  ctrl::Matrix<double, Nx, Nx> Qf;
  ctrl::Vector<double, Nx> qf;
  double alpha_f = 0;
};

using DynamicProblem = Problem<ctrl::Dynamic, ctrl::Dynamic>;

// A random convex problem: the joint stage weight [[Q, S], [Sᵀ, R]] is LLᵀ plus a margin on u.
DynamicProblem random_dynamic_problem(std::mt19937& rng, int horizon, int nx, int nu) {
  std::normal_distribution<double> normal(0.0, 1.0);
  auto rnd = [&](Eigen::Index r, Eigen::Index c) {
    MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j)
        m(i, j) = normal(rng);
    return m;
  };
  DynamicProblem pb;
  for (int t = 0; t < horizon; ++t) {
    Stage<ctrl::Dynamic, ctrl::Dynamic> s;
    s.A = 0.5 * rnd(nx, nx);
    s.B = rnd(nx, nu);
    s.c = rnd(nx, 1);
    const MatrixXd L = rnd(nx + nu, nx + nu);
    MatrixXd W = mul(L, tr(L)) / double(nx + nu);
    W.bottomRightCorner(nu, nu) += MatrixXd::Identity(nu, nu);
    s.Q = W.topLeftCorner(nx, nx);
    s.S = W.topRightCorner(nx, nu);
    s.R = W.bottomRightCorner(nu, nu);
    s.q = rnd(nx, 1);
    s.r = rnd(nu, 1);
    s.alpha = normal(rng);
    pb.stages.push_back(s);
  }
  const MatrixXd L = rnd(nx, nx);
  pb.Qf = mul(L, tr(L));
  pb.qf = rnd(nx, 1);
  pb.alpha_f = normal(rng);
  return pb;
}

// The same problem with other (fixed or run-time) sizes.
template <int Nx, int Nu, int Mx, int Mu>
Problem<Nx, Nu> convert(const Problem<Mx, Mu>& from) {
  Problem<Nx, Nu> to;
  for (const auto& s : from.stages) {
    Stage<Nx, Nu> d;
    d.A = s.A, d.B = s.B, d.c = s.c, d.Q = s.Q, d.R = s.R, d.S = s.S, d.q = s.q, d.r = s.r;
    d.alpha = s.alpha;
    to.stages.push_back(d);
  }
  to.Qf = from.Qf, to.qf = from.qf, to.alpha_f = from.alpha_f;
  return to;
}

// A random problem with 2 states and 2 inputs, the fixed size of this file's tests: with as many
// states as inputs every matrix of the recursion has one type and every vector another, which
// makes the fixed size much cheaper to compile; run-time sizes test other shapes.
Problem<2, 2> random_problem(std::mt19937& rng, int horizon) {
  return convert<2, 2>(random_dynamic_problem(rng, horizon, 2, 2));
}

// The stages of a problem, one functor type for every solve of this file.
template <int Nx, int Nu>
struct StagesOf {
  const Stages<Nx, Nu>* stages;
  const Stage<Nx, Nu>& operator()(Eigen::Index t) const {
    return (*stages)[static_cast<std::size_t>(t)];
  }
};

template <int Nx, int Nu>
StagesOf<Nx, Nu> stages_of(const Problem<Nx, Nu>& pb) {
  return {&pb.stages};
}

// The modification hooks of the tests: none, add D to Huu at every stage, or make hx non-finite
// at one stage.
struct TestModification {
  enum class Mode { None, AddToHuu, PoisonHx } mode = Mode::None;
  MatrixXd D;
  Eigen::Index stage = 0;
  int calls = 0;
  template <int Nx, int Nu>
  void operator()(Eigen::Index t, ctrl::StageHamiltonian<double, Nx, Nu>& H,
                  const ctrl::Matrix<double, Nx, Nx>&, const ctrl::Vector<double, Nx>&) {
    ++calls;
    if (mode == Mode::AddToHuu) H.Huu += D;
    if (mode == Mode::PoisonHx && t == stage) H.hx(0) = std::numeric_limits<double>::quiet_NaN();
  }
};

// The gain steps of the tests: the default step, fixed gains that ignore H, a refusal, or the
// default step with one entry of K overwritten at one stage.
struct TestGainStep {
  enum class Mode { Default, Fixed, Refuse, Overwrite } mode = Mode::Default;
  MatrixXd K;
  VectorXd k;
  Eigen::Index stage = 0;
  double value = 0;
  template <int Nx, int Nu>
  ctrl::Outcome operator()(Eigen::Index t, const ctrl::StageHamiltonian<double, Nx, Nu>& H,
                           ctrl::Matrix<double, Nu, Nx>& gain,
                           ctrl::Vector<double, Nu>& feedforward) const {
    if (mode == Mode::Refuse) return {ctrl::Status::NotConvex, "refused"};
    if (mode == Mode::Fixed) {
      gain = K;
      feedforward = k;
      return {};
    }
    const ctrl::Outcome out = ctrl::CholeskyGainStep{}(t, H, gain, feedforward);
    if (mode == Mode::Overwrite && t == stage) gain(0, 1) = value;
    return out;
  }
};

// ‖a − b‖ ≤ prec · min(‖a‖, ‖b‖), Eigen's isApprox, on run-time sizes.
bool approx(const MatrixXd& a, const MatrixXd& b, double prec) {
  return (a - b).squaredNorm() <= prec * prec * std::min(a.squaredNorm(), b.squaredNorm());
}

// The problem as one QP in w = (x_0, …, x_N, u_0, …, u_{N−1}) with constraints x_0 = x0 and
// x_{t+1} − A_t x_t − B_t u_t = c_t, solved through its KKT system (by the plain Gaussian
// elimination of lqr_reference.hpp). Returns the optimal cost and the optimal w.
std::pair<double, VectorXd> solve_kkt(const DynamicProblem& pb, const VectorXd& x0) {
  const Eigen::Index N = static_cast<Eigen::Index>(pb.stages.size());
  const Eigen::Index n = pb.Qf.rows(), m = pb.stages[0].R.rows();
  const Eigen::Index nw = (N + 1) * n + N * m, nc = (N + 1) * n;
  MatrixXd H = MatrixXd::Zero(nw, nw);
  VectorXd g = VectorXd::Zero(nw);
  MatrixXd E = MatrixXd::Zero(nc, nw);
  VectorXd d = VectorXd::Zero(nc);
  double constant = pb.alpha_f;
  auto xi = [&](Eigen::Index t) { return t * n; };
  auto ui = [&](Eigen::Index t) { return (N + 1) * n + t * m; };
  E.block(0, 0, n, n).setIdentity();
  d.head(n) = x0;
  for (Eigen::Index t = 0; t < N; ++t) {
    const auto& s = pb.stages[static_cast<std::size_t>(t)];
    H.block(xi(t), xi(t), n, n) = s.Q;
    H.block(ui(t), ui(t), m, m) = s.R;
    H.block(xi(t), ui(t), n, m) = s.S;
    H.block(ui(t), xi(t), m, n) = s.S.transpose();
    g.segment(xi(t), n) = s.q;
    g.segment(ui(t), m) = s.r;
    constant += s.alpha;
    const Eigen::Index row = (t + 1) * n;
    E.block(row, xi(t + 1), n, n).setIdentity();
    E.block(row, xi(t), n, n) = -s.A;
    E.block(row, ui(t), n, m) = -s.B;
    d.segment(row, n) = s.c;
  }
  H.block(xi(N), xi(N), n, n) = pb.Qf;
  g.segment(xi(N), n) = pb.qf;
  MatrixXd kkt = MatrixXd::Zero(nw + nc, nw + nc);
  kkt.topLeftCorner(nw, nw) = H;
  kkt.topRightCorner(nw, nc) = E.transpose();
  kkt.bottomLeftCorner(nc, nw) = E;
  VectorXd rhs(nw + nc);
  rhs << -g, d;
  const MatrixXd sol = ctrl_test::solve_dense(kkt, rhs);
  const VectorXd w = sol.col(0).head(nw);
  return {0.5 * w.dot(mul(H, w).col(0)) + g.dot(w) + constant, w};
}

// Applies the recursion's policy u_t = −K_t x_t − k_t (as an AffinePolicy with stages of length
// 0.5) from x0 and sums the stage and terminal costs (eq. 3.27), on run-time-sized copies of the
// data.
template <int Nx, int Nu>
double rollout_cost(const Problem<Nx, Nu>& problem,
                    const ctrl::RiccatiRecursion<double, Nx, Nu>& rec,
                    const ctrl::Vector<double, Nx>& x0) {
  const auto policy = rec.policy(0.5);
  REQUIRE(policy.ok());
  REQUIRE(policy->horizon() == rec.horizon());
  const DynamicProblem pb = convert<ctrl::Dynamic, ctrl::Dynamic>(problem);
  // xᵀMy of column vectors.
  const auto form = [](const MatrixXd& x, const MatrixXd& M, const MatrixXd& y) {
    return mul(tr(x), M, y)(0, 0);
  };
  MatrixXd x = x0;
  double J = 0;
  for (Eigen::Index t = 0; t < rec.horizon(); ++t) {
    const auto& s = pb.stages[static_cast<std::size_t>(t)];
    const MatrixXd u = policy.value()(0.5 * double(t), ctrl::Vector<double, Nx>(x));
    CHECK((u + mul(rec.K(t), x) + rec.k(t)).norm() <= 1e-14 * std::max(1.0, u.norm()));
    J += 0.5 * form(x, s.Q, x) + 0.5 * form(u, s.R, u) + form(x, s.S, u) + s.q.dot(x.col(0)) +
         s.r.dot(u.col(0)) + s.alpha;
    x = mul(s.A, x) + mul(s.B, u) + s.c;
  }
  return J + 0.5 * form(x, pb.Qf, x) + pb.qf.dot(x.col(0)) + pb.alpha_f;
}

double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::abs(b));
}

}  // namespace

TEST_CASE("recursion cost equals the stacked KKT optimum on random problems", "[riccati]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int N = 1 + trial % 8;
    const auto pb = random_problem(rng, N);
    ctrl::RiccatiRecursion<double, 2, 2> rec(N);
    const auto stage = stages_of(pb);
    const auto out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f);
    REQUIRE(out.ok());
    CHECK(rec.failed_stage() == -1);
    const ctrl::Vector<double, 2> x0 = ctrl::Vector<double, 2>::Random();
    const auto [J_kkt, w] = solve_kkt(convert<ctrl::Dynamic, ctrl::Dynamic>(pb), x0);
    CHECK(rel_err(rec.cost_to_go(0, x0), J_kkt) < 1e-9);
    // The first input of the QP's optimum is the policy's first input.
    const VectorXd u0 = rec.policy(1.0).value()(0.0, x0);
    CHECK((u0 - w.segment(2 * (N + 1), 2)).norm() < 1e-8 * std::max(1.0, u0.norm()));
    // beta_0 plus the quadratic and linear terms is the cost of rolling the policy forward.
    CHECK(rel_err(rec.cost_to_go(0, x0), rollout_cost(pb, rec, x0)) < 1e-10);
    CHECK(approx(rec.P(0), rec.P(0).transpose(), 0));
  }
}

TEST_CASE("the cost-to-go update holds for any gains", "[riccati]") {
  // A gain step that ignores H and sets fixed, non-optimal gains: the recursion must then give
  // the cost of that (suboptimal) policy, which rolling it forward measures independently.
  std::mt19937 rng(11);
  const int N = 5;
  const auto pb = random_problem(rng, N);
  TestModification none;
  TestGainStep fixed_gains;
  fixed_gains.mode = TestGainStep::Mode::Fixed;
  fixed_gains.K = ctrl::Matrix<double, 2, 2>::Random();
  fixed_gains.k = ctrl::Vector<double, 2>::Random();
  ctrl::RiccatiRecursion<double, 2, 2> rec(N);
  const auto stage = stages_of(pb);
  REQUIRE(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f, none, fixed_gains).ok());
  const ctrl::Vector<double, 2> x0(0.3, -1.0);
  CHECK(rel_err(rec.cost_to_go(0, x0), rollout_cost(pb, rec, x0)) < 1e-10);
  // And the optimal policy costs less than this one.
  ctrl::RiccatiRecursion<double, 2, 2> opt(N);
  REQUIRE(opt.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
  CHECK(opt.cost_to_go(0, x0) < rec.cost_to_go(0, x0));
}

TEST_CASE("the modification hook acts on H before the gain step", "[riccati]") {
  // Adding D to Huu in the hook is the same as solving with R + D in every stage.
  std::mt19937 rng(3);
  const int N = 4;
  auto pb = random_dynamic_problem(rng, N, 3, 2);
  TestModification add_d;
  add_d.mode = TestModification::Mode::AddToHuu;
  add_d.D = (MatrixXd(2, 2) << 2.0, 0.5, 0.5, 1.0).finished();
  TestGainStep default_gains;
  ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> hooked(N, 3, 2), direct(N, 3, 2);
  const auto stage = stages_of(pb);
  REQUIRE(hooked.solve(stage, pb.Qf, pb.qf, pb.alpha_f, add_d, default_gains).ok());
  CHECK(add_d.calls == N);
  for (auto& s : pb.stages)
    s.R += add_d.D;
  REQUIRE(direct.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
  for (Eigen::Index t = 0; t < N; ++t) {
    CHECK(approx(hooked.K(t), direct.K(t), 1e-12));
    CHECK(approx(hooked.k(t), direct.k(t), 1e-12));
  }
  CHECK(approx(hooked.P(0), direct.P(0), 1e-12));
  CHECK(std::abs(hooked.beta(0) - direct.beta(0)) <
        1e-10 * std::max(1.0, std::abs(direct.beta(0))));
}

TEST_CASE("expected reduction terms are the sums of hu'k and k'Huu k", "[riccati]") {
  // With c = 0, eta_t = alpha_t + beta_{t+1} (eq. 3.29), so beta_t = eta_t − ½hu_tᵀk_t telescopes
  // to beta_0 = Σ alpha_t + alpha_f − ½ Σ huᵀk.
  std::mt19937 rng(5);
  const int N = 6;
  auto pb = random_problem(rng, N);
  double alphas = pb.alpha_f;
  for (auto& s : pb.stages) {
    s.c.setZero();
    alphas += s.alpha;
  }
  ctrl::RiccatiRecursion<double, 2, 2> rec(N);
  const auto stage = stages_of(pb);
  REQUIRE(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
  CHECK(std::abs(rec.beta(0) - (alphas - 0.5 * rec.expected_linear())) < 1e-10);
  // For the default gains k = Huu⁻¹hu, so Σ kᵀHuu k = Σ huᵀk.
  CHECK(std::abs(rec.expected_quadratic() - rec.expected_linear()) <
        1e-10 * std::max(1.0, std::abs(rec.expected_linear())));
  CHECK(rec.expected_linear() > 0);
}

TEST_CASE("fixed-size solve allocates nothing", "[riccati][alloc]") {
  std::mt19937 rng(13);
  const int N = 50;
  const auto pb = random_problem(rng, N);
  ctrl::RiccatiRecursion<double, 2, 2> rec(N);
  const auto stage = stages_of(pb);
  ctrl::Outcome out;
  const long allocations =
      ctrl_test::count_allocations([&] { out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f); });
  CHECK(allocations == 0);
  CHECK(out.ok());
}

TEST_CASE("dynamic sizes give the fixed-size answer", "[riccati][dynamic]") {
  std::mt19937 rng(17);
  const int N = 7;
  const auto pb = random_problem(rng, N);
  auto dyn = convert<ctrl::Dynamic, ctrl::Dynamic>(pb);
  ctrl::RiccatiRecursion<double, 2, 2> fixed(N);
  ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> dynamic(N, 2, 2);
  const auto stage = stages_of(pb);
  REQUIRE(fixed.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
  const auto dstage = stages_of(dyn);
  REQUIRE(dynamic.solve(dstage, dyn.Qf, dyn.qf, dyn.alpha_f).ok());
  for (Eigen::Index t = 0; t < N; ++t) {
    CHECK(approx(fixed.K(t), dynamic.K(t), 1e-13));
    CHECK(approx(fixed.k(t), dynamic.k(t), 1e-13));
  }
  CHECK(approx(fixed.P(0), dynamic.P(0), 1e-13));

  SECTION("a stage of the wrong size is InvalidInput") {
    dyn.stages[2].B = MatrixXd::Zero(3, 3);
    const auto out = dynamic.solve(dstage, dyn.Qf, dyn.qf, dyn.alpha_f);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(dynamic.failed_stage() == 2);
  }
  SECTION("a terminal weight of the wrong size is InvalidInput") {
    const MatrixXd Qf_wrong = MatrixXd::Zero(3, 3);
    const auto out = dynamic.solve(dstage, Qf_wrong, dyn.qf, dyn.alpha_f);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(dynamic.failed_stage() == N);
  }
  SECTION("a recursion built with a negative horizon refuses to solve") {
    ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> bad(-1, 2, 2);
    CHECK(bad.solve(dstage, dyn.Qf, dyn.qf, dyn.alpha_f).status() == ctrl::Status::InvalidInput);
  }
}

TEST_CASE("failure statuses of the recursion", "[riccati][failure]") {
  // A problem with 2 states and 1 input, with run-time sizes.
  std::mt19937 rng(19);
  const int N = 5;
  auto pb = random_dynamic_problem(rng, N, 2, 1);
  ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> rec(N, 2, 1);
  const auto stage = stages_of(pb);
  const double nan = std::numeric_limits<double>::quiet_NaN();

  SECTION("non-finite stage data") {
    pb.stages[3].q(1) = nan;
    const auto out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f);
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(std::string(out.message()).find("non-finite") != std::string::npos);
    CHECK(rec.failed_stage() == 3);
  }
  SECTION("non-finite terminal cost") {
    const auto out = rec.solve(stage, pb.Qf, pb.qf, std::numeric_limits<double>::infinity());
    CHECK(out.status() == ctrl::Status::InvalidInput);
    CHECK(rec.failed_stage() == N);
  }
  SECTION("Huu not positive definite") {
    // At stage 1, R = −(BᵀP_2B) − 1 makes Huu = −1 exactly.
    ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> probe(N, 2, 1);
    REQUIRE(probe.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
    const auto& s1 = pb.stages[1];
    pb.stages[1].R(0, 0) = -mul(tr(s1.B), probe.P(2), s1.B)(0, 0) - 1.0;
    const auto out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f);
    CHECK(out.status() == ctrl::Status::NotConvex);
    CHECK(rec.failed_stage() == 1);
  }
  SECTION("a numerically singular Huu is not taken for definite") {
    ctrl::RiccatiRecursion<double, ctrl::Dynamic, ctrl::Dynamic> probe(N, 2, 1);
    REQUIRE(probe.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
    const auto& s4 = pb.stages[4];
    pb.stages[4].R(0, 0) = -mul(tr(s4.B), probe.P(5), s4.B)(0, 0);
    CHECK(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).status() == ctrl::Status::NotConvex);
    CHECK(rec.failed_stage() == 4);
  }
  SECTION("a hook that makes H non-finite") {
    TestModification poison;
    poison.mode = TestModification::Mode::PoisonHx;
    poison.stage = 2;
    TestGainStep default_gains;
    CHECK(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f, poison, default_gains).status() ==
          ctrl::Status::NumericalFailure);
    CHECK(rec.failed_stage() == 2);
  }
  SECTION("a gain step's failure is passed on") {
    TestModification none;
    TestGainStep refuse;
    refuse.mode = TestGainStep::Mode::Refuse;
    const auto out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f, none, refuse);
    CHECK(out.status() == ctrl::Status::NotConvex);
    CHECK(std::string(out.message()) == "refused");
    CHECK(rec.failed_stage() == N - 1);
  }
  SECTION("non-finite or overflowing gains are named with their stage") {
    for (const Eigen::Index bad : {Eigen::Index(3), Eigen::Index(0)}) {
      for (const double value : {nan, 1e200}) {
        TestModification none;
        TestGainStep gains;
        gains.mode = TestGainStep::Mode::Overwrite;
        gains.stage = bad;
        gains.value = value;
        const auto out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f, none, gains);
        CHECK(out.status() == ctrl::Status::NumericalFailure);
        CHECK(std::string(out.message()) == (std::isnan(value)
                                                 ? "the gain step returned non-finite gains"
                                                 : "the cost-to-go became non-finite"));
        CHECK(rec.failed_stage() == bad);
      }
    }
  }
  SECTION("a failed solve followed by a good one succeeds") {
    pb.stages[0].A(0, 0) = nan;
    CHECK_FALSE(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
    pb.stages[0].A(0, 0) = 0.1;
    CHECK(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
    CHECK(rec.failed_stage() == -1);
  }
}

TEST_CASE("the policy of a recursion needs a successful solve and a valid dt",
          "[riccati][policy]") {
  std::mt19937 rng(11);
  const int N = 4;
  const auto pb = random_problem(rng, N);
  ctrl::RiccatiRecursion<double, 2, 2> rec(N);
  CHECK(rec.policy(0.1).status() == ctrl::Status::InvalidInput);
  const auto stage = stages_of(pb);
  REQUIRE(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
  CHECK(rec.policy(0.0).status() == ctrl::Status::InvalidInput);
  const auto policy = rec.policy(0.1);
  REQUIRE(policy.ok());
  // The nominal input is the feedforward −k_t around x̄ = 0; the last law is held after N.
  CHECK(approx(policy->nominal_input(2), -rec.k(2), 0));
  CHECK(policy->nominal_state(2).norm() == 0);
  CHECK(policy->stage(0.3) == 3);
  CHECK(policy->stage(100.0) == N - 1);
  CHECK(ctrl::RiccatiRecursion<double, 2, 2>().policy(0.1).status() == ctrl::Status::InvalidInput);
}
