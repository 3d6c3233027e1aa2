/// \file
/// The host reference: runs the scenarios of `scenarios.hpp` in double with the same ctrl code
/// the firmware runs in float, and writes one line `key index value tolerance` per result. The
/// tolerance is the float-vs-double difference the firmware's value may show, derived below for
/// each scenario from float's epsilon ε and the problem's conditioning (computed here in
/// double); −1 marks a count that is reported, not compared. embedded/compare.py reads this file
/// and the firmware's output.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "scenarios.hpp"

namespace {

/// float's machine epsilon, the unit of every tolerance.
constexpr double eps = std::numeric_limits<float>::epsilon();

/// Roundings of relative size ε that one step of a scenario's arithmetic may inject into its
/// signals (a PID update or an MPC step and the plant's update each take a few tens of
/// operations; each operation rounds once).
constexpr double roundings_per_step = 16;

struct Record {
  std::string key;
  long index;
  double value;
  bool count;
};

/// The sink of the host: records every value.
struct RecordingSink {
  std::vector<Record>* records;
  void value(const char* key, long index, double v) const {
    records->push_back({key, index, v, false});
  }
  void count(const char* key, long index, long n) const {
    records->push_back({key, index, static_cast<double>(n), true});
  }
};

/// The meter of the host: runs each step, measures nothing.
struct HostMeter {
  template <class F>
  void measure(const char*, F&& f) {
    f();
  }
  void setup_done() const {}
};

double max_abs(const std::vector<Record>& records, const std::string& prefix) {
  double m = 0;
  for (const auto& r : records)
    if (r.key.compare(0, prefix.size(), prefix) == 0) m = std::max(m, std::abs(r.value));
  return m;
}

void print(const Record& r, double tolerance) {
  std::printf("%s %ld %.17g %.6g\n", r.key.c_str(), r.index, r.value, r.count ? -1.0 : tolerance);
}

/// PID: a rounding of relative size ε in the measurement moves the output by at most
/// g = kp + ki·dt + kd/(tf + dt) times it (the update's gain from y to u), and each step
/// injects `roundings_per_step` such roundings at the scale s of the loop's signals. The loop is
/// stable and well damped, so an injected error does not grow; after k steps the errors add
/// up to at most roundings_per_step · (k + 1) · g · ε · s.
int pid() {
  std::vector<Record> records;
  HostMeter meter;
  if (ctrl_embedded::pid_scenario<double>(RecordingSink{&records}, meter) != 0) return 1;
  const double g = 4 + 2 * 0.01 + 1 / (0.02 + 0.01);
  const double s = std::max(1.0, max_abs(records, "pid."));
  for (const auto& r : records) {
    const long k = r.key == "pid.x" ? ctrl_embedded::pid_steps : r.index;
    print(r, roundings_per_step * double(k + 1) * g * eps * s);
  }
  return 0;
}

/// LQR: the DARE's solution P moves under a perturbation of relative size ε of its data by at
/// most κ ε ‖P‖, with κ = Σ_k ‖A_clᵏ‖₂² the norm of the inverse Stein operator
/// X ↦ X − A_clᵀ X A_cl of the closed loop A_cl = A − BK (Sun's DARE perturbation bound), and K
/// and the closed loop inherit it; the closed-loop states and inputs are bounded by ‖P‖ and
/// |x0|. Each of those carries `roundings_per_step` roundings.
int lqr() {
  std::vector<Record> records;
  HostMeter meter;
  if (ctrl_embedded::lqr_scenario<double>(RecordingSink{&records}, meter) != 0) return 1;
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
  ctrl_embedded::double_integrator(A, B);
  const auto design =
      ctrl::dlqr(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(10.0));
  if (!design.ok()) return 1;
  const Eigen::Matrix2d closed = A - B * design->K;
  double kappa = 0;
  Eigen::Matrix2d power = Eigen::Matrix2d::Identity();
  for (int k = 0; k < 100000; ++k) {
    const double term = std::pow(power.operatorNorm(), 2);
    kappa += term;
    if (term < 1e-16 * kappa) break;
    power = closed * power;
  }
  const double s = std::max(
      {1.0, design->P.operatorNorm(), ctrl_embedded::exercise_x0<double>().cwiseAbs().maxCoeff()});
  for (const auto& r : records)
    print(r, roundings_per_step * kappa * eps * s);
  return 0;
}

/// MPC: the QP's solution moves by at most κ(H) times a relative perturbation of its data,
/// where κ(H) is the condition number of the condensed Hessian H = ΓᵀQ̄Γ + R̄ of eq. 3.55
/// (with active constraints the reduced Hessian's is no larger). Each step injects
/// `roundings_per_step` roundings at the state's scale |x0|, and the closed loop carries them
/// forward, so after k steps the inputs agree to roundings_per_step · (k + 1) · κ(H) · ε · |x0|.
/// The cost Σ xᵀx + 10u² moves by its derivative along the trajectory times that, plus the
/// rounding of its sum.
int mpc() {
  std::vector<Record> records;
  ctrl_embedded::ExerciseMpc<double> controller;
  HostMeter meter;
  if (ctrl_embedded::mpc_scenario<double>(controller, RecordingSink{&records}, meter) != 0)
    return 1;
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
  ctrl_embedded::double_integrator(A, B);
  constexpr int N = 3;
  Eigen::Matrix<double, 2 * N, N> Gamma = Eigen::Matrix<double, 2 * N, N>::Zero();
  for (int k = 0; k < N; ++k)
    for (int j = 0; j <= k; ++j) {
      Eigen::Matrix2d power = Eigen::Matrix2d::Identity();
      for (int i = 0; i < k - j; ++i)
        power = A * power;
      Gamma.block<2, 1>(2 * k, j) = power * B;
    }
  const Eigen::Matrix<double, N, N> H =
      Gamma.transpose() * Gamma + 10 * Eigen::Matrix<double, N, N>::Identity();  // Q = Qf = I
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(H);
  const double kappa = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  const double s = ctrl_embedded::exercise_x0<double>().cwiseAbs().maxCoeff();
  const auto at = [&](long k) { return roundings_per_step * double(k + 1) * kappa * eps * s; };
  // d(cost) ≤ Σ_k (2‖x_k‖₁ + 20|u_k|) · (error of x_k, u_k); the states follow from the inputs.
  double derivative = 0, cost = 0;
  {
    Eigen::Vector2d x = ctrl_embedded::exercise_x0<double>();
    for (const auto& r : records)
      if (r.key == "mpc.u") {
        derivative += 2 * x.lpNorm<1>() + 20 * std::abs(r.value);
        cost += x.squaredNorm() + 10 * r.value * r.value;
        x = A * x + B * r.value;
      }
  }
  const long steps = ctrl_embedded::closed_loop_steps;
  for (const auto& r : records) {
    if (r.key == "mpc.cost")
      print(r, derivative * at(steps) + 2 * double(steps) * eps * cost);
    else
      print(r, at(r.key == "mpc.x" ? steps : r.index));
  }
  return 0;
}

/// iLQR: float stops once the expected reduction is below the rounding error of J, so its cost
/// agrees with the double optimum J* to δJ = 4(N + 1)ε|J*| (tests/test_ilqr_ilqr_float.cpp).
/// Near a strict minimum J(U* + δU) − J* ≈ ½ δUᵀ∇²J δU, so a cost within δJ confines δU to
/// that ellipsoid, whose extent along u_t and through x_N = x_N(U) is computed below. ∇²J and
/// ∂x_N/∂U come from central differences of the double rollout about the double optimum.
int ilqr() {
  std::vector<Record> records;
  ctrl::Ilqr<double, 2, 1> solver(ctrl_embedded::swing_up_horizon);
  HostMeter meter;
  if (ctrl_embedded::ilqr_scenario<double>(solver, RecordingSink{&records}, meter) != 0) return 1;
  constexpr int N = ctrl_embedded::swing_up_horizon;
  const ctrl_embedded::SwingUp<double> problem;
  using Inputs = Eigen::Matrix<double, N, 1>;
  Inputs U;
  for (int t = 0; t < N; ++t)
    U(t) = solver.u_bar(t)(0);
  const auto rollout = [&](const Inputs& u, Eigen::Vector2d* final_state) {
    Eigen::Vector2d x = problem.x0;
    double J = 0;
    for (int t = 0; t < N; ++t) {
      const Eigen::Matrix<double, 1, 1> ut(u(t));
      J += problem.cost.stage(t, x, ut);
      x = problem.f(x, ut);
    }
    if (final_state != nullptr) *final_state = x;
    return J + problem.cost.terminal(x);
  };
  const double h = 1e-4;
  Eigen::MatrixXd hessian(N, N);
  Eigen::MatrixXd sensitivity(2, N);
  for (int i = 0; i < N; ++i) {
    Inputs up = U, um = U;
    up(i) += h;
    um(i) -= h;
    Eigen::Vector2d xp, xm;
    rollout(up, &xp);
    rollout(um, &xm);
    sensitivity.col(i) = (xp - xm) / (2 * h);
    for (int j = 0; j <= i; ++j) {
      Inputs pp = up, pm = up, mp = um, mm = um;
      pp(j) += h;
      pm(j) -= h;
      mp(j) += h;
      mm(j) -= h;
      hessian(i, j) = hessian(j, i) = (rollout(pp, nullptr) - rollout(pm, nullptr) -
                                       rollout(mp, nullptr) + rollout(mm, nullptr)) /
                                      (4 * h * h);
    }
  }
  // The set ½δUᵀ∇²J δU ≤ δJ bounds u_t by √(2δJ (∇²J⁻¹)_tt) and x_N by
  // √(2δJ λ_max(S ∇²J⁻¹ Sᵀ)), S = ∂x_N/∂U; ∇²J must be positive definite (a strict minimum).
  const Eigen::LDLT<Eigen::MatrixXd> factor(hessian);
  if (factor.info() != Eigen::Success || !(factor.vectorD().minCoeff() > 0)) return 1;
  const Eigen::MatrixXd inverse = factor.solve(Eigen::MatrixXd::Identity(N, N));
  const Eigen::Matrix2d reach = sensitivity * inverse * sensitivity.transpose();
  const double J = solver.summary().cost;
  const double dJ = 4.0 * (N + 1) * eps * std::abs(J);
  const double dx = std::sqrt(
      2 * dJ * Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(reach).eigenvalues().maxCoeff());
  for (const auto& r : records) {
    if (r.key == "ilqr.cost")
      print(r, dJ);
    else if (r.key == "ilqr.u")
      print(r, std::sqrt(2 * dJ * inverse(r.index, r.index)));
    else
      print(r, dx);
  }
  return 0;
}

}  // namespace

/// Writes the reference of one scenario (pid, lqr, mpc or ilqr, the first argument); exits with
/// 1 when a controller fails in double or the argument names no scenario.
int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "";
  if (which == "pid") return pid();
  if (which == "lqr") return lqr();
  if (which == "mpc") return mpc();
  if (which == "ilqr") return ilqr();
  std::fprintf(stderr, "usage: %s pid|lqr|mpc|ilqr\n", argv[0]);
  return 2;
}
