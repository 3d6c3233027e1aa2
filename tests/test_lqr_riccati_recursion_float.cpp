// The affine-quadratic Riccati recursion (eqs. 3.27–3.31), time-invariant finite-horizon LQR
// (eqs. 3.19–3.20), its fixed-point iteration towards the DARE (eq. 3.22), LQR tracking of a
// linear map (eq. 3.38) and the continuous finite-horizon LQR (eqs. 3.15–3.16) in single
// precision, all at the fixed size of 2 states and 2 inputs (one RiccatiRecursion<float, 2, 2>
// and one ContinuousFiniteHorizonLqr<float, 2, 2>). Every reference is computed in double from
// the float-rounded data: the stacked KKT optimum of the problem, eqs. 3.19–3.20 written out,
// and the closed form of the scalar Riccati equation.
//
// What float reaches: a backward-stable solve of the stacked problem moves its optimum by about
// κ ε relative, κ the condition number of the reduced Hessian ZᵀHZ (H the stacked cost, Z a basis
// of the dynamics' null space), with a few roundings per entry per stage. The bounds are
// 8 N κ ε_float times the scale of the compared quantity (the inputs: max(1, ‖w*‖∞); the cost:
// the sum of the magnitudes of its terms). Measured on 20 random problems with κ up to 59, the
// largest relative gaps are 3.8e-7 for the inputs and 1.8e-7 for the cost, 3.0e-2 and 3.6e-2 of
// their bounds. Finite-horizon gains and cost-to-go over 30 stages agree to 2.3e-7 relative,
// 3.4e-2 of their bound 8 (N − t) κ(Huu) ε_float; tracking a feasible nominal of the linear map
// gives bitwise the same gains as finite_horizon_lqr. The Riccati iteration stopped at
// 64 ε_float max|P| is within 1.8e-7 relative of the DARE fixed point (0.1 of its bound); asked
// for less than float resolves it reports MaxIterations. The continuous solution by float RK4
// stays within 1.5e-6 of max|P| of the closed form (4.4e-2 of its bound).

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ctrl/lqr/finite_horizon.hpp"
#include "ctrl/lqr/tracking.hpp"
#include "support/allocation_counter.hpp"
#include "support/lqr_reference.hpp"

namespace {

using ctrl_test::inverse2;
using ctrl_test::max_abs;
using ctrl_test::mul;
using ctrl_test::tr;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using M2 = ctrl::Matrix<float, 2, 2>;
using V2 = ctrl::Vector<float, 2>;
using Stage = ctrl::AffineQuadraticStage<float, 2, 2>;
using Stages = std::vector<Stage, Eigen::aligned_allocator<Stage>>;
using Recursion = ctrl::RiccatiRecursion<float, 2, 2>;

constexpr double eps = std::numeric_limits<float>::epsilon();

struct Problem {
  Stages stages;
  M2 Qf;
  V2 qf;
  float alpha_f = 0;
};

// The stages of a problem, one functor type for every solve of this file.
struct StagesOf {
  const Stages* stages;
  const Stage& operator()(Eigen::Index t) const { return (*stages)[static_cast<std::size_t>(t)]; }
};

MatrixXd gaussian(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j)
      m(i, j) = normal(rng);
  return m;
}

// The random convex problems of test_lqr_riccati_recursion.cpp, rounded to float: the joint
// stage weight [[Q, S], [Sᵀ, R]] is LLᵀ/4 plus I on u.
Problem random_problem(std::mt19937& rng, int horizon) {
  Problem pb;
  for (int t = 0; t < horizon; ++t) {
    Stage s;
    s.A = (0.5 * gaussian(rng, 2, 2)).cast<float>();
    s.B = gaussian(rng, 2, 2).cast<float>();
    s.c = gaussian(rng, 2, 1).cast<float>();
    const MatrixXd L = gaussian(rng, 4, 4);
    MatrixXd W = mul(L, tr(L)) / 4.0;
    W.bottomRightCorner(2, 2) += MatrixXd::Identity(2, 2);
    s.Q = W.topLeftCorner(2, 2).cast<float>();
    s.S = W.topRightCorner(2, 2).cast<float>();
    s.R = W.bottomRightCorner(2, 2).cast<float>();
    s.q = gaussian(rng, 2, 1).cast<float>();
    s.r = gaussian(rng, 2, 1).cast<float>();
    s.alpha = static_cast<float>(gaussian(rng, 1, 1)(0, 0));
    pb.stages.push_back(s);
  }
  const MatrixXd L = gaussian(rng, 2, 2);
  pb.Qf = mul(L, tr(L)).cast<float>();
  pb.qf = gaussian(rng, 2, 1).cast<float>();
  pb.alpha_f = static_cast<float>(gaussian(rng, 1, 1)(0, 0));
  return pb;
}

MatrixXd d(const M2& m) {
  return m.cast<double>();
}
MatrixXd d(const V2& v) {
  return v.cast<double>();
}

// The eigenvalues of a symmetric matrix by cyclic Jacobi rotations, a reference that shares no
// code with ctrl.
VectorXd jacobi_eigenvalues(MatrixXd a) {
  const Eigen::Index n = a.rows();
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < j; ++i)
        off += a(i, j) * a(i, j);
    if (off <= 1e-30 * a.squaredNorm()) break;
    for (Eigen::Index p = 0; p < n; ++p)
      for (Eigen::Index q = p + 1; q < n; ++q) {
        if (a(p, q) == 0) continue;
        const double theta = (a(q, q) - a(p, p)) / (2 * a(p, q));
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::hypot(theta, 1.0));
        const double c = 1 / std::hypot(t, 1.0), s = t * c;
        for (Eigen::Index k = 0; k < n; ++k) {
          const double akp = a(k, p), akq = a(k, q);
          a(k, p) = c * akp - s * akq;
          a(k, q) = s * akp + c * akq;
        }
        for (Eigen::Index k = 0; k < n; ++k) {
          const double apk = a(p, k), aqk = a(q, k);
          a(p, k) = c * apk - s * aqk;
          a(q, k) = s * apk + c * aqk;
        }
      }
  }
  return a.diagonal();
}

double condition(const MatrixXd& symmetric) {
  const VectorXd lambda = jacobi_eigenvalues(symmetric);
  return lambda.maxCoeff() / lambda.minCoeff();
}

// The problem as one QP in w = (x_0, …, x_N, u_0, …, u_{N−1}) with x_0 = x0 and
// x_{t+1} = A_t x_t + B_t u_t + c_t, in double, solved through its KKT system (as in
// test_lqr_riccati_recursion.cpp); with the condition number of its reduced Hessian and the
// scale of its cost.
struct Optimum {
  double J = 0;      // the optimal cost
  VectorXd w;        // the optimal (x, u)
  double kappa = 0;  // κ(ZᵀHZ), Z = [Γ; I] the states' response to the inputs
  double scale = 0;  // |½w*ᵀHw*| + |gᵀw*| + Σ|alpha|
};

Optimum solve_kkt(const Problem& pb, const VectorXd& x0) {
  const Eigen::Index N = static_cast<Eigen::Index>(pb.stages.size()), n = 2, m = 2;
  const Eigen::Index nw = (N + 1) * n + N * m, nc = (N + 1) * n;
  MatrixXd H = MatrixXd::Zero(nw, nw), E = MatrixXd::Zero(nc, nw), Z = MatrixXd::Zero(nw, N * m);
  VectorXd g = VectorXd::Zero(nw), rhs_d = VectorXd::Zero(nc);
  double constant = pb.alpha_f, constants = std::abs(pb.alpha_f);
  const auto xi = [&](Eigen::Index t) { return t * n; };
  const auto ui = [&](Eigen::Index t) { return (N + 1) * n + t * m; };
  E.block(0, 0, n, n).setIdentity();
  rhs_d.head(n) = x0;
  for (Eigen::Index t = 0; t < N; ++t) {
    const Stage& s = pb.stages[static_cast<std::size_t>(t)];
    H.block(xi(t), xi(t), n, n) = d(s.Q);
    H.block(ui(t), ui(t), m, m) = d(s.R);
    H.block(xi(t), ui(t), n, m) = d(s.S);
    H.block(ui(t), xi(t), m, n) = tr(d(s.S));
    g.segment(xi(t), n) = d(s.q);
    g.segment(ui(t), m) = d(s.r);
    constant += s.alpha;
    constants += std::abs(s.alpha);
    const Eigen::Index row = (t + 1) * n;
    E.block(row, xi(t + 1), n, n).setIdentity();
    E.block(row, xi(t), n, n) = -d(s.A);
    E.block(row, ui(t), n, m) = -d(s.B);
    rhs_d.segment(row, n) = d(s.c);
    // Column t·m + k of Z: input k at stage t alone, propagated through the dynamics.
    for (Eigen::Index k = 0; k < m; ++k) {
      const Eigen::Index col = t * m + k;
      Z(ui(t) + k, col) = 1;
      MatrixXd x = d(s.B).col(k);
      for (Eigen::Index r = t + 1; r <= N; ++r) {
        Z.block(xi(r), col, n, 1) = x;
        if (r < N) x = mul(d(pb.stages[static_cast<std::size_t>(r)].A), x);
      }
    }
  }
  H.block(xi(N), xi(N), n, n) = d(pb.Qf);
  g.segment(xi(N), n) = d(pb.qf);
  MatrixXd kkt = MatrixXd::Zero(nw + nc, nw + nc);
  kkt.topLeftCorner(nw, nw) = H;
  kkt.topRightCorner(nw, nc) = tr(E);
  kkt.bottomLeftCorner(nc, nw) = E;
  VectorXd rhs(nw + nc);
  rhs << -g, rhs_d;
  Optimum o;
  o.w = ctrl_test::solve_dense(kkt, rhs).col(0).head(nw);
  const double quadratic = 0.5 * o.w.dot(mul(H, o.w).col(0)), linear = g.dot(o.w);
  o.J = quadratic + linear + constant;
  o.scale = std::abs(quadratic) + std::abs(linear) + constants;
  o.kappa = condition(mul(tr(Z), H, Z));
  return o;
}

}  // namespace

TEST_CASE("float recursion reaches the stacked KKT optimum of the same data", "[riccati][float]") {
  std::mt19937 rng(7);
  double worst_u = 0, worst_J = 0, kappa_max = 0, largest_u_gap = 0, largest_J_gap = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int N = 1 + trial % 8;
    const Problem pb = random_problem(rng, N);
    const V2 x0 = gaussian(rng, 2, 1).cast<float>();
    Recursion rec(N);
    REQUIRE(rec.solve(StagesOf{&pb.stages}, pb.Qf, pb.qf, pb.alpha_f).ok());
    CHECK(rec.P(0) == rec.P(0).transpose());
    const Optimum opt = solve_kkt(pb, x0.cast<double>());
    kappa_max = std::max(kappa_max, opt.kappa);
    const double bound = 8.0 * N * opt.kappa * eps;  // relative to each quantity's scale
    // The cost from x0, against the KKT optimum.
    const double J_gap = std::abs(double(rec.cost_to_go(0, x0)) - opt.J) / opt.scale;
    CHECK(J_gap <= bound);
    worst_J = std::max(worst_J, J_gap / bound);
    largest_J_gap = std::max(largest_J_gap, J_gap);
    // The policy u_t = −K_t x_t − k_t on the optimal states gives the optimal inputs.
    const double w_scale = std::max(1.0, opt.w.cwiseAbs().maxCoeff());
    for (int t = 0; t < N; ++t) {
      const MatrixXd x = opt.w.segment(2 * t, 2);
      const MatrixXd u = -mul(rec.K(t).cast<double>(), x) - d(rec.k(t));
      const double gap = max_abs(u - opt.w.segment(2 * (N + 1) + 2 * t, 2)) / w_scale;
      CHECK(gap <= bound);
      worst_u = std::max(worst_u, gap / bound);
      largest_u_gap = std::max(largest_u_gap, gap);
    }
  }
  INFO("max κ " << kappa_max << "; largest relative gap: inputs " << largest_u_gap << ", cost "
                << largest_J_gap << "; worst gap / bound: inputs " << worst_u << ", cost "
                << worst_J);
  CHECK(kappa_max > 10);  // the problems are not all trivially conditioned
  CHECK(worst_u < 1);
}

TEST_CASE("fixed-size float solve allocates nothing", "[riccati][float][alloc]") {
  std::mt19937 rng(13);
  const int N = 50;
  const Problem pb = random_problem(rng, N);
  Recursion rec(N);
  ctrl::Outcome out;
  const long allocations = ctrl_test::count_allocations(
      [&] { out = rec.solve(StagesOf{&pb.stages}, pb.Qf, pb.qf, pb.alpha_f); });
  CHECK(allocations == 0);
  CHECK(out.ok());
}

TEST_CASE("float recursion failure statuses", "[riccati][float][failure]") {
  std::mt19937 rng(19);
  const int N = 5;
  Problem pb = random_problem(rng, N);
  Recursion rec(N);
  const StagesOf stage{&pb.stages};

  SECTION("Huu not positive definite is NotConvex at its stage") {
    // At stage 1, R = −BᵀP_2B − I makes Huu = −I up to float rounding of BᵀP_2B.
    Recursion probe(N);
    REQUIRE(probe.solve(stage, pb.Qf, pb.qf, pb.alpha_f).ok());
    const Stage& s1 = pb.stages[1];
    pb.stages[1].R =
        (-mul(tr(d(s1.B)), d(probe.P(2)), d(s1.B)) - MatrixXd::Identity(2, 2)).cast<float>();
    const ctrl::Outcome out = rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f);
    CHECK(out.status() == ctrl::Status::NotConvex);
    CHECK(rec.failed_stage() == 1);
  }
  SECTION("non-finite stage data is InvalidInput at its stage") {
    pb.stages[3].q(1) = std::numeric_limits<float>::quiet_NaN();
    CHECK(rec.solve(stage, pb.Qf, pb.qf, pb.alpha_f).status() == ctrl::Status::InvalidInput);
    CHECK(rec.failed_stage() == 3);
  }
  SECTION("a model that overflows float is NumericalFailure, not a success") {
    // Finite float data whose AᵀP_N A = 100 · 1e37 exceeds float's range (3.4e38); the same
    // data in double solve.
    for (Stage& s : pb.stages)
      s.A = 10 * M2::Identity();
    const M2 huge = 1e37f * M2::Identity();
    const ctrl::Outcome out = rec.solve(stage, huge, pb.qf, pb.alpha_f);
    CHECK(out.status() == ctrl::Status::NumericalFailure);
    CHECK(rec.failed_stage() == N - 1);
    CHECK(std::string(out.message()) == "the local quadratic model H is not finite");
  }
}

TEST_CASE("float finite-horizon LQR and tracking against eqs. 3.19-3.20 in double",
          "[finite_horizon][tracking][float]") {
  std::mt19937 rng(1);
  const int N = 30;
  const M2 A = (0.6 * gaussian(rng, 2, 2)).cast<float>();
  const M2 B = gaussian(rng, 2, 2).cast<float>();
  const MatrixXd LQ = gaussian(rng, 2, 2), LR = gaussian(rng, 2, 2);
  const M2 Q = (mul(LQ, tr(LQ)) / 2.0 + 0.1 * MatrixXd::Identity(2, 2)).cast<float>();
  const M2 R = (mul(LR, tr(LR)) / 2.0 + 0.5 * MatrixXd::Identity(2, 2)).cast<float>();
  const M2 Qf = (M2() << 2.0f, 0.5f, 0.5f, 1.0f).finished();
  const auto designed = ctrl::finite_horizon_lqr(N, A, B, Q, R, Qf);
  REQUIRE(designed.ok());
  const Recursion& rec = designed.value();

  // Eqs. 3.19–3.20 written out in double on the same (float) data.
  MatrixXd P = d(Qf);
  double worst = 0, largest = 0;
  for (int t = N - 1; t >= 0; --t) {
    const MatrixXd Huu = d(R) + mul(tr(d(B)), P, d(B));
    const MatrixXd K = mul(inverse2(Huu), mul(tr(d(B)), P, d(A)));  // (3.20)
    P = d(Q) + mul(tr(d(A)), P, d(A)) - mul(tr(d(A)), P, d(B), K);  // (3.19)
    P = 0.5 * (P + tr(P));
    const double bound = 8.0 * (N - t) * condition(Huu) * eps;
    const double K_gap = max_abs(rec.K(t).cast<double>() - K) / std::max(1.0, max_abs(K));
    const double P_gap = max_abs(d(rec.P(t)) - P) / std::max(1.0, max_abs(P));
    CHECK(K_gap <= bound);
    CHECK(P_gap <= bound);
    worst = std::max({worst, K_gap / bound, P_gap / bound});
    largest = std::max({largest, K_gap, P_gap});
  }
  INFO("largest relative gap " << largest << ", worst gap / bound " << worst);
  CHECK(worst < 1);

  // Tracking a feasible nominal of x⁺ = A x + B u: AutoDiff differentiates the linear map
  // exactly, so the stage data and therefore the gains are those of finite_horizon_lqr, bit for
  // bit, and on the nominal the policy returns the nominal input.
  const auto f = [&](const auto& x, const auto& u) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return ctrl::Vector<T, 2>(A.cast<T>() * x + B.cast<T>() * u);
  };
  std::vector<V2, Eigen::aligned_allocator<V2>> xs{V2(0.2f, -0.1f)}, us;
  for (int t = 0; t < N; ++t) {
    us.emplace_back(std::sin(0.3f * float(t)), std::cos(0.2f * float(t)));
    xs.push_back(A * xs.back() + B * us.back());
  }
  const float dt = 0.1f;
  const auto tracking = ctrl::tracking_lqr(f, xs, us, dt, Q, R, Qf);
  REQUIRE(tracking.ok());
  for (int t = 0; t < N; ++t) {
    CHECK(tracking->gain(t) == rec.K(t));
    CHECK((*tracking)(dt * float(t), xs[static_cast<std::size_t>(t)]) ==
          us[static_cast<std::size_t>(t)]);
  }

  SECTION("float statuses: NotConvex, and the float symmetry tolerance") {
    CHECK(ctrl::finite_horizon_lqr(N, A, B, Q, M2(-R), M2(M2::Zero())).status() ==
          ctrl::Status::NotConvex);
    // Symmetry is checked to default_check_tolerance<float>() = 1e-4 relative.
    M2 nearly = Q, skewed = Q;
    nearly(0, 1) += 1e-6f * Q.cwiseAbs().maxCoeff();
    skewed(0, 1) += 1e-3f * Q.cwiseAbs().maxCoeff();
    CHECK(ctrl::finite_horizon_lqr(N, A, B, nearly, R, Qf).ok());
    CHECK(ctrl::finite_horizon_lqr(N, A, B, skewed, R, Qf).status() == ctrl::Status::InvalidInput);
  }
}

TEST_CASE("float iterate_riccati reaches the DARE fixed point of eqs. 3.19-3.20 in double",
          "[finite_horizon][float]") {
  std::mt19937 rng(1);
  const M2 A = (0.6 * gaussian(rng, 2, 2)).cast<float>();
  const M2 B = gaussian(rng, 2, 2).cast<float>();
  const M2 Q = M2::Identity(), R = M2::Identity();
  // The fixed point in double: eq. 3.19 iterated until it stops changing.
  MatrixXd P = d(Q), K;
  for (int it = 0; it < 100000; ++it) {
    const MatrixXd Huu = d(R) + mul(tr(d(B)), P, d(B));
    K = mul(inverse2(Huu), mul(tr(d(B)), P, d(A)));
    MatrixXd next = d(Q) + mul(tr(d(A)), P, d(A)) - mul(tr(d(A)), P, d(B), K);
    next = 0.5 * (next + tr(next));
    const bool settled = max_abs(next - P) == 0;
    P = next;
    if (settled) break;
  }
  const double scale = max_abs(P);
  // ρ(A − BK) from the trace and determinant of the 2 × 2 closed loop.
  const MatrixXd Acl = d(A) - mul(d(B), K);
  const double trace = Acl.trace(), det = Acl(0, 0) * Acl(1, 1) - Acl(0, 1) * Acl(1, 0),
               disc = trace * trace / 4 - det;
  const double rho = disc >= 0 ? std::abs(trace / 2) + std::sqrt(disc) : std::sqrt(std::abs(det));
  REQUIRE(rho < 1);
  const double kappa = condition(d(R) + mul(tr(d(B)), P, d(B)));
  // Stopping when a step changes P by less than tol leaves P within tol ρ²/(1 − ρ²) of the float
  // fixed point, which itself lies within 8 κ(Huu) ε max|P| / (1 − ρ²) of the exact one (each
  // step's rounding, contracted at the rate ρ²).
  const float tol = float(64 * eps * scale);
  const auto it = ctrl::iterate_riccati(A, B, Q, R, Q, tol);
  REQUIRE(it.ok());
  const double rho2 = rho * rho;
  const double bound = (tol * rho2 + 8 * kappa * eps * scale) / (1 - rho2);
  const double gap = max_abs(d(it->P) - P);
  INFO("ρ " << rho << ", iterations " << it->iterations << ", gap " << gap / scale
            << " relative, gap / bound " << gap / bound);
  CHECK(gap <= bound);
  CHECK(max_abs(it->K.cast<double>() - K) <= bound / scale * std::max(1.0, max_abs(K)));
  // A tolerance below float's resolution of P: these float iterates keep changing in their last
  // bits (no exact fixed point), so the iteration reports MaxIterations rather than convergence,
  // and hands back its last iterate, as close as the converged one.
  const auto fine = ctrl::iterate_riccati(A, B, Q, R, Q, float(1e-3 * eps * scale), 2000);
  CHECK(fine.status() == ctrl::Status::MaxIterations);
  CHECK(fine->iterations == 2000);
  CHECK(max_abs(d(fine->P) - P) <= bound);
}

TEST_CASE("float continuous finite-horizon LQR against the scalar Riccati closed form",
          "[finite_horizon][continuous][float]") {
  // Two decoupled channels ẋ_i = a_i x_i + u_i (B = I): each P_ii(τ), τ = tf − t, solves
  // dp/dτ = 2ap − p²/r + q, whose roots p± = r (a ± D), D = √(a² + q/r), give
  // p = (p₊ − p₋ C e^{−2Dτ}) / (1 − C e^{−2Dτ}), C = (p_f − p₊)/(p_f − p₋). All data are exact in
  // float, and the off-diagonal entries stay exactly zero.
  const double a[2] = {1, -2}, q[2] = {1, 3}, r[2] = {0.5, 2}, qf[2] = {0, 4};
  M2 A = M2::Zero(), Q = M2::Zero(), R = M2::Zero(), Qf = M2::Zero();
  for (int i = 0; i < 2; ++i) {
    A(i, i) = float(a[i]), Q(i, i) = float(q[i]), R(i, i) = float(r[i]), Qf(i, i) = float(qf[i]);
  }
  const float tf = 4;
  const int steps = 1000;
  const auto sol = ctrl::continuous_finite_horizon_lqr(A, M2(M2::Identity()), Q, R, Qf, tf, steps);
  REQUIRE(sol.ok());
  const auto exact = [&](int i, double tau) {
    const double D = std::sqrt(a[i] * a[i] + q[i] / r[i]);
    const double pp = r[i] * (a[i] + D), pm = r[i] * (a[i] - D), C = (qf[i] - pp) / (qf[i] - pm);
    const double decay = C * std::exp(-2 * D * tau);
    return (pp - pm * decay) / (1 - decay);
  };
  // RK4's truncation at h = 4e-3 is O(h⁴) ≈ 1e-10, far below float's rounding; each step rounds
  // P by about ε|P|, and the backward equation contracts towards p₊ at the rate 2D, so the
  // rounding settles at about ε max|P| / (2 D_min h). The bound is 4 ε max|P| (1 + 1/(2 D_min h)).
  const double h = double(tf) / steps, D_min = std::sqrt(3.0);
  double p_max = 0;
  for (int i = 0; i < 2; ++i)
    for (double tau = 0; tau <= double(tf); tau += 0.01)
      p_max = std::max(p_max, std::abs(exact(i, tau)));
  const double bound = 4 * eps * p_max * (1 + 1 / (2 * D_min * h));
  double largest = 0;
  for (int k = 0; k <= 40; ++k) {
    const float t = 0.1f * float(k);
    const M2 P = sol->P(t), K = sol->K(t);
    CHECK(P(0, 1) == 0.0f);
    CHECK(P(1, 0) == 0.0f);
    for (int i = 0; i < 2; ++i) {
      const double p = exact(i, double(tf) - double(t));
      const double gap = std::abs(double(P(i, i)) - p);
      CHECK(gap <= bound);
      CHECK(std::abs(double(K(i, i)) - p / r[i]) <= bound / r[i]);  // K = R⁻¹BᵀP (eq. 3.16)
      largest = std::max(largest, gap);
    }
  }
  INFO("largest gap " << largest / p_max << " of max|P|, " << largest / bound << " of the bound");
  CHECK(largest > 0);
}
