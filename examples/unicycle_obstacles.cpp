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
#include <ctrl/model/integrate.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/unicycle.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "unicycle_obstacles_problem.hpp"

namespace {

using namespace unicycle_obstacles;

// Distance from (x, y) to the nearest obstacle's boundary (negative inside).
double clearance(const X& s) {
  double d = std::numeric_limits<double>::infinity();
  for (const Disc& c : discs)
    d = std::min(d, std::hypot(s(0) - c.cx, s(1) - c.cy) - c.r);
  return d;
}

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

  std::vector<SeedResult> results;
  std::vector<double> times;  // every NMPC step's time [s]
  times.reserve(static_cast<std::size_t>(seeds) * samples);
  Traj shown_nmpc, shown_flat;
  ctrl::Index ok = 0, max_iterations = 0, outer = 0, inner = 0;
  double first_worst = 0, later_worst = 0, mismatch = 0;
  for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
    const std::vector<U> noise = draw_noise(seed);
    Mpc mpc(N, dt, nmpc_options());  // the settings of unicycle_obstacles_problem.hpp
    auto nmpc = nmpc_closed_loop(mpc, noise);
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
