// The unicycle of Example 3.1.2 from (0, 0) to (5, 5) around three circular obstacles that the
// straight path crosses, by nonlinear MPC (receding-horizon constrained iLQR: the discs, widened
// by a safety margin, are stage and terminal state constraints, |a| <= 1 and |ω| <= 1 input
// bounds), in closed loop under exercise 5's noise over 100 seeds, against exercise 5's flatness
// tracker (eq. 3.7) on the straight path, which ignores the obstacles.
//
// Noise, as in examples/unicycle_tracking.cpp: Gaussian, variance 0.2, on v and on ω, drawn once
// per sample (std::mt19937 with the run's seed, n_v then n_ω) and held over it; n_ω is added to
// the applied ω, n_v enters the kinematics as an ẋ offset, ẋ = (v + n_v) cos θ,
// ẏ = (v + n_v) sin θ. Both controllers see the same noise on the same seed.
//
// Collisions: the distance from the position to each obstacle's boundary, sampled at every RK4
// step of the plant (10 per sample), negative inside.
//
// Usage: unicycle_obstacles [output_dir]   (writes unicycle_obstacles.csv, one seed's
// trajectories, unicycle_obstacles_seeds.csv, the per-seed summary, and
// unicycle_obstacles_discs.csv, the obstacles, and prints a summary)

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctrl/flatness/unicycle.hpp>
#include <ctrl/ilqr/nonlinear_mpc.hpp>
#include <ctrl/model/integrate.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/unicycle.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using X = ctrl::Vector<double, 4>;
using U = ctrl::Vector<double, 2>;
using Mpc = ctrl::NonlinearMpc<double, 4, 2, 3, 0, 3>;  // 3 stage and 3 terminal inequalities
using Traj = ctrl::Trajectory<double, 4, 2>;

constexpr double tf = 25.0;          // run length [s], exercise 5's
constexpr int samples = 500;         // exercise 5's sampling: dt = tf / 500
constexpr double dt = tf / samples;  // controller, model and noise step [s]
constexpr int N = 40;                // NMPC horizon: 2 s
constexpr int seeds = 100;           // seeds 1..100
constexpr int shown_seed = 42;       // exercise 5's seed, the one whose trajectories are written
constexpr int substeps = 10;         // RK4 steps of the plant per sample
constexpr double margin = 0.1;       // added to the radii in the NMPC's constraints [m]

struct Disc {
  double cx, cy, r;
};
// Centres 0.14 m off the diagonal y = x, which crosses every one of them.
constexpr std::array<Disc, 3> discs{{{1.2, 1.4, 0.5}, {2.7, 2.5, 0.6}, {3.9, 4.1, 0.5}}};

const X start(0.0, 0.0, 0.5, M_PI / 4);  // heading along the straight path, v = 0.5 as exercise 5
const X goal(5.0, 5.0, 0.0, 0.0);        // at rest at (5, 5), any heading (θ has no weight)

// The model under forward Euler with the step dt, x⁺ = x + dt (v cos θ, v sin θ, a, ω), with its
// closed-form Jacobians (AutoDiff of a discretized model costs more to compile).
struct EulerUnicycle {
  static constexpr int nx = 4;
  static constexpr int nu = 2;
  template <class T>
  ctrl::Vector<T, 4> operator()(const ctrl::Vector<T, 4>& x, const ctrl::Vector<T, 2>& u) const {
    using std::cos;
    using std::sin;
    ctrl::Vector<T, 4> next = x;
    next(0) += T(dt) * x(2) * cos(x(3));
    next(1) += T(dt) * x(2) * sin(x(3));
    next(2) += T(dt) * u(0);
    next(3) += T(dt) * u(1);
    return next;
  }
  void jacobians(const X& x, const U&, ctrl::Matrix<double, 4, 4>& A,
                 ctrl::Matrix<double, 4, 2>& B) const {
    A.setIdentity();
    A(0, 2) = dt * std::cos(x(3));
    A(0, 3) = -dt * x(2) * std::sin(x(3));
    A(1, 2) = dt * std::sin(x(3));
    A(1, 3) = dt * x(2) * std::cos(x(3));
    B.setZero();
    B(2, 0) = dt;
    B(3, 1) = dt;
  }
};

// The discs as constraints on the position, (r + margin)² − |p − c|² <= 0, at every stage and at
// the end, with closed-form Jacobians. The plan's first stage, whose state is the measured one
// (no input of the plan changes it), is left out: `measured_stage` is set to its absolute stage
// before each step, so that noise that pushes the plant into a margin never makes the plan
// infeasible.
struct Obstacles {
  ctrl::Index measured_stage = -1;
  template <class T>
  ctrl::Vector<T, 3> terminal_inequality(const ctrl::Vector<T, 4>& x) const {
    ctrl::Vector<T, 3> c;
    for (int j = 0; j < 3; ++j) {
      const T dx = x(0) - T(discs[j].cx), dy = x(1) - T(discs[j].cy);
      const T r = T(discs[j].r + margin);
      c(j) = r * r - dx * dx - dy * dy;
    }
    return c;
  }
  template <class T>
  ctrl::Vector<T, 3> inequality(ctrl::Index t, const ctrl::Vector<T, 4>& x,
                                const ctrl::Vector<T, 2>&) const {
    if (t == measured_stage) return ctrl::Vector<T, 3>::Constant(T(-1));
    return terminal_inequality(x);
  }
  void terminal_inequality_jacobian(const X& x, ctrl::Matrix<double, 3, 4>& Cx) const {
    Cx.setZero();
    for (int j = 0; j < 3; ++j) {
      Cx(j, 0) = -2 * (x(0) - discs[j].cx);
      Cx(j, 1) = -2 * (x(1) - discs[j].cy);
    }
  }
  void inequality_jacobians(ctrl::Index t, const X& x, const U&, ctrl::Matrix<double, 3, 4>& Cx,
                            ctrl::Matrix<double, 3, 2>& Cu) const {
    Cu.setZero();
    if (t == measured_stage)
      Cx.setZero();
    else
      terminal_inequality_jacobian(x, Cx);
  }
};

// ½ 3 |p − g|² + ½ 2 v² + ½ 0.3 |u|² per stage and ½ 50 |p − g|² + ½ 2 v² at the end, toward
// rest at g = (5, 5) with any heading, with its exact expansions (a cost type of
// ctrl/ilqr/cost.hpp written out: cheaper to compile than QuadraticCost here).
struct GoalCost {
  static constexpr double q_p = 3, q_v = 2, r = 0.3, qf_p = 50, qf_v = 2;
  ctrl::Outcome validate(ctrl::Index) const { return {}; }
  double stage(ctrl::Index, const X& x, const U& u) const {
    const double dx = x(0) - goal(0), dy = x(1) - goal(1);
    return 0.5 * (q_p * (dx * dx + dy * dy) + q_v * x(2) * x(2) + r * u.squaredNorm());
  }
  double terminal(const X& x) const {
    const double dx = x(0) - goal(0), dy = x(1) - goal(1);
    return 0.5 * (qf_p * (dx * dx + dy * dy) + qf_v * x(2) * x(2));
  }
  void stage_expansion(ctrl::Index t, const X& x, const U& u,
                       ctrl::StageCostExpansion<double, 4, 2>& e) const {
    e.value = stage(t, x, u);
    e.q = X(q_p * (x(0) - goal(0)), q_p * (x(1) - goal(1)), q_v * x(2), 0);
    e.r = r * u;
    e.Q = X(q_p, q_p, q_v, 0).asDiagonal();
    e.R = U(r, r).asDiagonal();
    e.S.setZero();
  }
  void terminal_expansion(const X& x, ctrl::TerminalCostExpansion<double, 4>& e) const {
    e.value = terminal(x);
    e.q = X(qf_p * (x(0) - goal(0)), qf_p * (x(1) - goal(1)), qf_v * x(2), 0);
    e.Q = X(qf_p, qf_p, qf_v, 0).asDiagonal();
  }
};

// Distance from (x, y) to the nearest obstacle's boundary (negative inside), and which one.
double clearance(const X& s) {
  double d = std::numeric_limits<double>::infinity();
  for (const Disc& c : discs)
    d = std::min(d, std::hypot(s(0) - c.cx, s(1) - c.cy) - c.r);
  return d;
}

// One seed's noise, (n_v, n_ω) per sample, drawn as exercise 5 draws it.
std::vector<U> draw_noise(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, std::sqrt(0.2));
  std::vector<U> noise(samples);
  for (auto& n : noise) {
    n(0) = normal(rng);  // n_v first, then n_ω
    n(1) = normal(rng);
  }
  return noise;
}

// The noise hook of simulate: n_ω on the applied ω, n_v as the ẋ offset along the heading.
struct Noise {
  const std::vector<U>* noise;
  void operator()(ctrl::Index k, double, X& x, U& u, X& w) const {
    const U& n = (*noise)[static_cast<std::size_t>(k)];
    w(0) = n(0) * std::cos(x(3));
    w(1) = n(0) * std::sin(x(3));
    u(1) += n(1);
  }
};

// The smallest clearance along the plant's path at every RK4 step: each sample is integrated
// again from its state with its applied input and its noise, as simulate integrated it (the
// largest difference from simulate's next state goes into `mismatch`).
double min_clearance(const Traj& traj, const std::vector<U>& noise, double& mismatch) {
  const ctrl::models::Unicycle plant;
  double d = clearance(traj.x.front());
  for (std::size_t k = 0; k < traj.u.size(); ++k) {
    X w = X::Zero();
    const U& n = noise[k];
    w(0) = n(0) * std::cos(traj.x[k](3));
    w(1) = n(0) * std::sin(traj.x[k](3));
    const auto f = [&](const X& xs, const U& us) -> X { return plant(xs, us) + w; };
    X s = traj.x[k];
    for (int i = 0; i < substeps; ++i) {
      s = ctrl::rk4_step(f, s, traj.u[k], dt / substeps);
      d = std::min(d, clearance(s));
    }
    mismatch = std::max(mismatch, (s - traj.x[k + 1]).cwiseAbs().maxCoeff());
  }
  return d;
}

double final_error(const Traj& traj) {
  return (traj.x.back().head<2>() - goal.head<2>()).norm();
}

struct SeedResult {
  unsigned seed;
  double nmpc_clearance, nmpc_error, flat_clearance, flat_error;
  ctrl::Index fallbacks;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const ctrl::models::Unicycle plant;

  // Exercise 5's tracker (eq. 3.7, kp = kd = 2, |ω| <= 1) on the straight path, with |a| <= 1
  // added so that both controllers have the same bounds:
  // the cubic flat outputs from (0, 0, 0.5, π/4) to (5, 5, 0.5, π/4) in tf, a straight line,
  // x_d(t) = y_d(t) = c0 t + (3L/tf² − 3c0/tf) t² + (2c0/tf² − 2L/tf³) t³ with L = 5 and
  // c0 = 0.5 cos(π/4) (the cubic of flat_trajectory_between for these conditions, written out:
  // its LU solve costs more to compile than the rest of the tracker).
  const ctrl::UnicycleFlatness flat;
  const double L = 5.0, c0 = start(2) * std::cos(start(3));
  ctrl::Matrix<double, 4, 2> coefficients;
  coefficients.col(0) << 0.0, c0, 3 * L / (tf * tf) - 3 * c0 / tf,
      2 * c0 / (tf * tf) - 2 * L / (tf * tf * tf);
  coefficients.col(1) = coefficients.col(0);
  const auto reference =
      ctrl::flat_reference<2>(ctrl::PolynomialTrajectory<double, 4, 2>(coefficients));
  auto tracker = ctrl::make_flat_tracker(flat, reference);
  tracker.set_gains(ctrl::unicycle_tracking_gains(2, 2, 2, 2));
  tracker.set_input_limits(U(-1, -1), U(1, 1));

  // The NMPC on GoalCost, in real-time iteration (one inner iteration per step after a converged
  // first step), the penalty started at 10⁴, since one outer iteration per step never raises it
  // (at 10², with a 0.05 m margin, the plant enters a disc on 7 of the 100 seeds). The converged
  // mode (options.mode = Converged) keeps the plant out of the discs too, at about 5 times the
  // time.
  const EulerUnicycle f;
  const GoalCost cost;
  Obstacles obstacles;
  ctrl::NonlinearMpcOptions<double> options;
  options.mode = ctrl::NonlinearMpcMode::RealTimeIteration;
  options.solver.penalty_initial = 1e4;
  options.log_capacity = samples;

  std::vector<SeedResult> results;
  std::vector<double> times;  // every NMPC step's time [s]
  times.reserve(static_cast<std::size_t>(seeds) * samples);
  Traj shown_nmpc, shown_flat;
  ctrl::Index ok = 0, max_iterations = 0, outer = 0, inner = 0;
  double first_worst = 0, later_worst = 0, mismatch = 0;
  for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
    const std::vector<U> noise = draw_noise(seed);
    Mpc mpc(N, dt, options);
    mpc.set_input_bounds(U(-1, -1), U(1, 1));
    auto policy = [&](double t, const X& x) {
      obstacles.measured_stage = ctrl::stage_index(t, dt, std::numeric_limits<ctrl::Index>::max());
      mpc.step(f, cost, obstacles, t, x);
      return mpc.u0();
    };
    auto nmpc = ctrl::simulate(plant, policy, start, tf, dt, substeps, Noise{&noise});
    auto flat_run = ctrl::simulate(plant, tracker, start, tf, dt, substeps, Noise{&noise});
    if (!nmpc.ok() || !flat_run.ok()) {
      std::printf("seed %u: simulation failed: %s %s\n", seed, nmpc.message(), flat_run.message());
      return 1;
    }
    SeedResult r{seed,
                 min_clearance(*nmpc, noise, mismatch),
                 final_error(*nmpc),
                 min_clearance(*flat_run, noise, mismatch),
                 final_error(*flat_run),
                 0};
    for (const auto& s : mpc.log()) {
      times.push_back(s.time);
      r.fallbacks += s.fallback ? 1 : 0;
      ok += s.status == ctrl::Status::Ok ? 1 : 0;
      max_iterations += s.status == ctrl::Status::MaxIterations ? 1 : 0;
      double& worst = s.step == 0 ? first_worst : later_worst;
      worst = std::max(worst, s.time);
      outer += s.outer_iterations;
      inner += s.iterations;
    }
    results.push_back(r);
    if (seed == shown_seed) {
      shown_nmpc = std::move(nmpc.value());
      shown_flat = std::move(flat_run.value());
    }
  }

  // Summary.
  auto column = [&](double SeedResult::*field) {
    std::vector<double> v;
    for (const auto& r : results)
      v.push_back(r.*field);
    return v;
  };
  auto collisions = [&](double SeedResult::*field) {
    int n = 0;
    for (const auto& r : results)
      n += r.*field < 0 ? 1 : 0;
    return n;
  };
  ctrl::Index fallbacks = 0;
  for (const auto& r : results)
    fallbacks += r.fallbacks;
  std::printf(
      "unicycle (0, 0) -> (5, 5), three discs, |a| <= 1, |omega| <= 1, noise variance 0.2 on v "
      "and omega, dt = %.2f s, %.0f s, %d seeds\n",
      dt, tf, seeds);
  const auto report = [&](const char* name, double SeedResult::*clear, double SeedResult::*err) {
    const std::vector<double> c = column(clear), e = column(err);
    std::printf(
        "%-34s collisions in %3d of %d seeds, smallest clearance %+.3f m (median of seeds "
        "%+.3f); final distance to (5, 5) median %.3f m, worst %.3f m\n",
        name, collisions(clear), seeds, *std::min_element(c.begin(), c.end()), quantile(c, 0.5),
        quantile(e, 0.5), *std::max_element(e.begin(), e.end()));
  };
  char nmpc_name[64];
  std::snprintf(nmpc_name, sizeof nmpc_name, "NMPC (N = %d, margin %.2f m)", N, margin);
  report(nmpc_name, &SeedResult::nmpc_clearance, &SeedResult::nmpc_error);
  report("flatness tracker, straight path", &SeedResult::flat_clearance, &SeedResult::flat_error);
  int closer = 0;
  for (const auto& r : results)
    closer += r.nmpc_error <= r.flat_error ? 1 : 0;
  std::printf("NMPC final distance <= the tracker's on %d of %d seeds\n", closer, seeds);
  std::printf(
      "NMPC steps (dt = %.0f ms): median %.3f ms, worst %.3f ms (the converged first steps: worst "
      "%.3f ms; the later ones: worst %.3f ms); %lld outer iterations, %lld inner steps in %zu "
      "steps; %lld Ok, %lld MaxIterations (one iteration), %lld fall-backs\n",
      1e3 * dt, 1e3 * quantile(times, 0.5), 1e3 * *std::max_element(times.begin(), times.end()),
      1e3 * first_worst, 1e3 * later_worst, static_cast<long long>(outer),
      static_cast<long long>(inner), times.size(), static_cast<long long>(ok),
      static_cast<long long>(max_iterations), static_cast<long long>(fallbacks));
  if (mismatch > 1e-9)
    std::printf("the clearance check's integration differs from simulate's by %.1e\n", mismatch);

  // CSV: the shown seed's trajectories, the per-seed summary and the discs.
  const std::string traj_path = dir + "/unicycle_obstacles.csv";
  std::FILE* out = std::fopen(traj_path.c_str(), "w");
  if (!out) {
    std::printf("cannot write %s\n", traj_path.c_str());
    return 1;
  }
  std::fprintf(out, "t,seed,x_ref,y_ref");
  for (const char* key : {"nmpc", "flat"})
    std::fprintf(out, ",x_%s,y_%s,v_%s,theta_%s,a_%s,omega_%s", key, key, key, key, key, key);
  std::fprintf(out, "\n");
  for (std::size_t k = 0; k <= static_cast<std::size_t>(samples); ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto z = reference(t);
    std::fprintf(out, "%.3f,%d,%.9g,%.9g", t, shown_seed, z(0, 0), z(1, 0));
    for (const Traj* r : {&shown_nmpc, &shown_flat}) {
      const X& s = r->x[k];
      const U u = k < r->u.size() ? r->u[k] : U(NAN, NAN);
      std::fprintf(out, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", s(0), s(1), s(2), s(3), u(0), u(1));
    }
    std::fprintf(out, "\n");
  }
  std::fclose(out);
  const std::string seeds_path = dir + "/unicycle_obstacles_seeds.csv";
  out = std::fopen(seeds_path.c_str(), "w");
  if (!out) {
    std::printf("cannot write %s\n", seeds_path.c_str());
    return 1;
  }
  std::fprintf(out, "seed,clearance_nmpc,final_error_nmpc,clearance_flat,final_error_flat\n");
  for (const auto& r : results)
    std::fprintf(out, "%u,%.6f,%.6f,%.6f,%.6f\n", r.seed, r.nmpc_clearance, r.nmpc_error,
                 r.flat_clearance, r.flat_error);
  std::fclose(out);
  const std::string discs_path = dir + "/unicycle_obstacles_discs.csv";
  out = std::fopen(discs_path.c_str(), "w");
  if (!out) {
    std::printf("cannot write %s\n", discs_path.c_str());
    return 1;
  }
  std::fprintf(out, "cx,cy,r,margin\n");
  for (const Disc& c : discs)
    std::fprintf(out, "%.3f,%.3f,%.3f,%.3f\n", c.cx, c.cy, c.r, margin);
  std::fclose(out);
  std::printf("wrote %s, %s, %s\n", traj_path.c_str(), seeds_path.c_str(), discs_path.c_str());
  // The target of the design: no collision on any seed, and a final distance no larger than the
  // tracker's (median and worst over the seeds).
  const std::vector<double> e_nmpc = column(&SeedResult::nmpc_error),
                            e_flat = column(&SeedResult::flat_error);
  const bool met = collisions(&SeedResult::nmpc_clearance) == 0 &&
                   quantile(e_nmpc, 0.5) <= quantile(e_flat, 0.5) &&
                   *std::max_element(e_nmpc.begin(), e_nmpc.end()) <=
                       *std::max_element(e_flat.begin(), e_flat.end());
  std::printf("NMPC %s\n", met ? "meets the target: no collision, final distance <= the tracker's"
                               : "misses the target");
  return 0;
}
