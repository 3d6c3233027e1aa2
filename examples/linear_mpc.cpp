// Exercise 4 of chapter 3: linear MPC of x_{t+1} = A x_t + B u_t with A = [[1, 1], [0, 1]],
// B = [0, 1]ᵀ, Q = I, R = 10, −6 ≤ x₁ ≤ 1, −5 ≤ x₂ ≤ 5, |u| ≤ 1, from x0 = (−5.5, 3) for 20
// closed-loop steps.
//   part 2: N = 3, Qf = Q, no terminal constraint;
//   part 3: N = 3, Qf = P, the DARE solution (eq. 3.22);
//   part 4: the terminal constraint x_N = 0, and a sweep over the horizon N.
// Writes linear_mpc_closed_loop.csv (every run's states and inputs), linear_mpc_predictions.csv
// (every step's predicted states) and linear_mpc_horizon.csv (the sweep) into argv[1] (default
// the working directory), and says so. Costs are ½-weighted: half of the book's Σ xᵀQx + uᵀRu.
// The horizon is a run-time value (`LinearMpc<double, 2, 1, ctrl::Dynamic>`), so the sweep
// compiles one controller, not one per N.

#include <cstdio>
#include <ctrl/lqr/are.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <fstream>
#include <limits>
#include <string>

namespace {

const double inf = std::numeric_limits<double>::infinity();
constexpr int kSteps = 20;

struct Run {
  bool feasible = true;  // every step's QP was solved
  double cost = 0;  // Σ ½ (xᵀQx + uᵀRu) over the closed loop (the ½-weighted convention)
};

using Mpc = ctrl::LinearMpc<double, 2, 1, ctrl::Dynamic>;

Run run(const char* name, int N, const Eigen::Matrix2d& Qf, double terminal_radius,
        std::ofstream& loop, std::ofstream& predictions) {
  Mpc::Problem p;
  p.horizon = N;
  p.A << 1, 1, 0, 1;
  p.B << 0, 1;
  p.Q.setIdentity();
  p.R << 10;
  p.Qf = Qf;
  p.u_min << -1;
  p.u_max << 1;
  p.x_min << -6, -5;
  p.x_max << 1, 5;
  p.terminal_radius = terminal_radius;
  Mpc mpc;
  Run result;
  if (!mpc.setup(p).ok()) return {false, 0};
  Eigen::Vector2d x(-5.5, 3.0);
  for (int t = 0; t < kSteps; ++t) {
    if (!mpc.solve(x).ok()) {
      result.feasible = false;
      break;
    }
    const auto& plan = mpc.plan();
    const double u = plan.u0()(0);
    result.cost += 0.5 * (x.dot(p.Q * x) + u * p.R(0) * u);
    loop << name << ',' << N << ',' << t << ',' << x(0) << ',' << x(1) << ',' << u << '\n';
    for (int k = 0; k <= N; ++k)
      predictions << name << ',' << N << ',' << t << ',' << k << ',' << plan.states(0, k) << ','
                  << plan.states(1, k) << '\n';
    x = p.A * x + p.B * plan.u0();
  }
  if (result.feasible)
    loop << name << ',' << N << ',' << kSteps << ',' << x(0) << ',' << x(1) << ",\n";
  return result;
}

void sweep(const Eigen::Matrix2d& P, std::ofstream& loop, std::ofstream& predictions,
           std::ofstream& table) {
  std::printf("part 4: terminal constraint x_N = 0, Qf = P\n   N  feasible  closed-loop cost\n");
  for (int n = 2; n <= 10; ++n) {
    const Run r = run("terminal_zero", n, P, 0.0, loop, predictions);
    table << n << ',' << (r.feasible ? 1 : 0) << ',' << (r.feasible ? r.cost : 0.0) << '\n';
    if (r.feasible)
      std::printf("  %2d  yes       %.2f\n", n, r.cost);
    else
      std::printf("  %2d  no        -\n", n);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  std::ofstream loop(dir + "/linear_mpc_closed_loop.csv");
  std::ofstream predictions(dir + "/linear_mpc_predictions.csv");
  std::ofstream table(dir + "/linear_mpc_horizon.csv");
  if (!loop || !predictions || !table) {
    std::fprintf(stderr, "cannot write into %s\n", dir.c_str());
    return 1;
  }
  loop << "run,N,t,x1,x2,u\n";
  predictions << "run,N,t,k,x1,x2\n";
  table << "N,feasible,cost\n";
  loop.precision(17);
  predictions.precision(17);
  table.precision(17);

  Eigen::Matrix2d A;
  A << 1, 1, 0, 1;
  const auto dare = ctrl::dare(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                               Eigen::Matrix<double, 1, 1>(10.0));
  if (!dare.ok()) {
    std::fprintf(stderr, "dare failed: %s\n", dare.message());
    return 1;
  }
  const Eigen::Matrix2d P = dare.value();

  const Run q = run("qf_q", 3, Eigen::Matrix2d::Identity(), inf, loop, predictions);
  const Run d = run("qf_dare", 3, P, inf, loop, predictions);
  std::printf("exercise 4, N = 3, 20 steps from x0 = (-5.5, 3)\n");
  std::printf("part 2: Qf = Q        closed-loop cost %.2f%s\n", q.cost,
              q.feasible ? "" : " (a step was infeasible)");
  std::printf("part 3: Qf = P (DARE) closed-loop cost %.2f%s\n", d.cost,
              d.feasible ? "" : " (a step was infeasible)");
  std::printf("        P = [[%.4f, %.4f], [%.4f, %.4f]]\n", P(0, 0), P(0, 1), P(1, 0), P(1, 1));
  std::printf("        the DARE terminal cost gives the %s closed-loop cost\n",
              d.cost < q.cost ? "lower" : "HIGHER (unexpected)");
  sweep(P, loop, predictions, table);
  std::printf(
      "wrote %s/linear_mpc_closed_loop.csv, %s/linear_mpc_predictions.csv and "
      "%s/linear_mpc_horizon.csv\n",
      dir.c_str(), dir.c_str(), dir.c_str());
  return 0;
}
