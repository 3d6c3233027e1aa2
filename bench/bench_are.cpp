// ctrl::dare and ctrl::care against SLICOT's SB02OD on the same matrices, in one binary so that
// machine load affects both alike. Sizes n = 2, 4, 5, 8, 12 with m = 1, 2 (fixed sizes, and
// n = 12 also with dynamic sizes), plus the cart-pole of exercise 2 (Euler-discretized at
// dt = 0.1 for the DARE, continuous for the CARE, linearized upright, Q = I, R = 1). Each
// benchmark reports as counters the residual of its own solution, ‖Res‖_F / ‖P‖_F with Res the
// Riccati residual, computed once outside the timed loop.
//
// The ctrl solves are compiled in bench/are/*.cpp (see are/problem.hpp).
//
// Run: bench_are --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "are/problem.hpp"
#include "ctrl/model/discretize.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/models/cartpole.hpp"

#ifdef CTRL_HAVE_SLICOT
#include <cstddef>
extern "C" void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
                        const char* jobl, const char* sort, const int* n, const int* m,
                        const int* p, double* a, const int* lda, double* b, const int* ldb,
                        double* q, const int* ldq, double* r, const int* ldr, double* l,
                        const int* ldl, double* rcond, double* x, const int* ldx, double* alfar,
                        double* alfai, double* beta, double* s, const int* lds, double* t,
                        const int* ldt, double* u, const int* ldu, const double* tol, int* iwork,
                        double* dwork, const int* ldwork, int* bwork, int* info, std::size_t,
                        std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
#endif

namespace are_bench {

using Eigen::MatrixXd;

// ‖Res‖_F / ‖P‖_F of the Riccati equation of p at P.
double relative_residual(const Problem& p, const MatrixXd& P) {
  MatrixXd res;
  if (p.discrete) {
    const MatrixXd F = p.A.transpose() * P * p.B;
    const MatrixXd H = p.R + p.B.transpose() * P * p.B;
    res = p.A.transpose() * P * p.A - P - F * H.llt().solve(F.transpose()) + p.Q;
  } else {
    const MatrixXd F = P * p.B;
    res = p.A.transpose() * P + P * p.A - F * p.R.llt().solve(F.transpose()) + p.Q;
  }
  return res.norm() / P.norm();
}

}  // namespace are_bench

namespace {

using are_bench::bench_ctrl;
using are_bench::CtrlBench;
using are_bench::Problem;
using Eigen::MatrixXd;

// A random problem: A Gaussian, scaled to spectral-radius order 1.2 (discrete; some modes
// unstable) or to ‖A‖ of order 1 (continuous), B Gaussian, Q = I, R = I.
Problem random_problem(int n, int m, bool discrete, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  Problem p;
  p.discrete = discrete;
  p.name = std::to_string(n) + "x" + std::to_string(m);
  p.A.resize(n, n);
  p.B.resize(n, m);
  for (Eigen::Index i = 0; i < p.A.size(); ++i)
    p.A(i) = gauss(rng) * 1.2 / std::sqrt(double(n));
  for (Eigen::Index i = 0; i < p.B.size(); ++i)
    p.B(i) = gauss(rng);
  p.Q = MatrixXd::Identity(n, n);
  p.R = MatrixXd::Identity(m, m);
  return p;
}

Problem cartpole_problem(bool discrete) {
  const ctrl::models::CartPole model;
  const ctrl::Vector<double, 4> up(0, M_PI, 0, 0);
  const ctrl::Vector<double, 1> u0 = ctrl::Vector<double, 1>::Zero();
  Problem p;
  p.discrete = discrete;
  p.name = "cartpole";
  if (discrete) {
    const auto lin = ctrl::linearize(ctrl::discretize(model, 0.1, ctrl::Integrator::Euler), up, u0);
    p.A = lin.A;
    p.B = lin.B;
  } else {
    const auto lin = ctrl::linearize(model, up, u0);
    p.A = lin.A;
    p.B = lin.B;
  }
  p.Q = MatrixXd::Identity(4, 4);
  p.R = MatrixXd::Identity(1, 1);
  return p;
}

#ifdef CTRL_HAVE_SLICOT
// Workspace and outputs of SB02OD for one problem, allocated before the timed loop.
struct Sb02od {
  explicit Sb02od(const Problem& p) : prob(p) {
    n = int(p.A.rows());
    m = int(p.B.cols());
    const int nn = 2 * n + m;
    X.resize(n, n);
    S.resize(nn, nn);
    T.resize(nn, 2 * n);
    U.resize(2 * n, 2 * n);
    alfar.resize(2 * n);
    alfai.resize(2 * n);
    beta.resize(2 * n);
    L = MatrixXd::Zero(n, m);
    iwork.resize(std::max(1, std::max(m, 2 * n)));
    bwork.resize(2 * n);
    ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) * 4;
    dwork.resize(ldwork);
  }
  // SB02OD scales Q, R and L in place, so each call works on fresh copies of the inputs (a
  // copy of n² numbers, negligible next to the QZ iteration).
  int solve() {
    A = prob.A;
    B = prob.B;
    Q = prob.Q;
    R = prob.R;
    L.setZero();
    const char dico = prob.discrete ? 'D' : 'C';
    const int p = 0, lds = 2 * n + m, ldt = 2 * n + m, ldu = 2 * n;
    const double tol = 0;
    double rcond = 0;
    int info = 0;
    sb02od_(&dico, "B", "N", "U", "Z", "S", &n, &m, &p, A.data(), &n, B.data(), &n, Q.data(), &n,
            R.data(), &m, L.data(), &n, &rcond, X.data(), &n, alfar.data(), alfai.data(),
            beta.data(), S.data(), &lds, T.data(), &ldt, U.data(), &ldu, &tol, iwork.data(),
            dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
    return info;
  }
  const Problem& prob;
  int n = 0, m = 0, ldwork = 0;
  MatrixXd A, B, Q, R, X, S, T, U, L;
  Eigen::VectorXd alfar, alfai, beta, dwork;
  std::vector<int> iwork, bwork;
};

void bench_slicot(benchmark::State& state, const Problem& p) {
  Sb02od solver(p);
  if (solver.solve() != 0) {
    state.SkipWithError("SB02OD failed");
    return;
  }
  const MatrixXd P = (solver.X + solver.X.transpose()) / 2;
  for (auto _ : state)
    benchmark::DoNotOptimize(solver.solve());
  state.counters["residual"] = are_bench::relative_residual(p, P);
}
#endif

// Registers ctrl with and without the checks, and SB02OD, on the problem p (which must outlive
// the run).
void register_problem(const Problem& p, CtrlBench fixed) {
  const std::string kind = p.discrete ? "dare/" : "care/";
  benchmark::RegisterBenchmark((kind + p.name + "/ctrl_checks").c_str(),
                               [fixed, &p](benchmark::State& s) { fixed(s, p, true); });
  benchmark::RegisterBenchmark((kind + p.name + "/ctrl_nochecks").c_str(),
                               [fixed, &p](benchmark::State& s) { fixed(s, p, false); });
#ifdef CTRL_HAVE_SLICOT
  benchmark::RegisterBenchmark((kind + p.name + "/slicot_sb02od").c_str(),
                               [&p](benchmark::State& s) { bench_slicot(s, p); });
#endif
}

}  // namespace

int main(int argc, char** argv) {
  // Problems live until the benchmarks have run; the registered lambdas refer to them.
  static std::vector<Problem> problems;
  problems.reserve(64);
  const auto add = [&](int n, int m, CtrlBench fixed) {
    for (const bool discrete : {true, false}) {
      problems.push_back(random_problem(n, m, discrete, 1000u * n + 10u * m + (discrete ? 1 : 0)));
      register_problem(problems.back(), fixed);
    }
  };
  add(2, 1, bench_ctrl<2, 1>);
  add(2, 2, bench_ctrl<2, 2>);
  add(4, 1, bench_ctrl<4, 1>);
  add(4, 2, bench_ctrl<4, 2>);
  add(5, 1, bench_ctrl<5, 1>);
  add(5, 2, bench_ctrl<5, 2>);
  add(8, 1, bench_ctrl<8, 1>);
  add(8, 2, bench_ctrl<8, 2>);
  add(12, 1, bench_ctrl<12, 1>);
  add(12, 2, bench_ctrl<12, 2>);
  for (const bool discrete : {true, false}) {
    Problem dyn = random_problem(12, 2, discrete, 1000u * 12 + 10u * 2 + (discrete ? 1 : 0));
    dyn.name = "12x2_dynamic";
    problems.push_back(dyn);
    register_problem(problems.back(), bench_ctrl<Eigen::Dynamic, Eigen::Dynamic>);
    problems.push_back(cartpole_problem(discrete));
    register_problem(problems.back(), bench_ctrl<4, 1>);
    Problem cp_dyn = cartpole_problem(discrete);
    cp_dyn.name = "cartpole_dynamic";
    problems.push_back(cp_dyn);
    register_problem(problems.back(), bench_ctrl<Eigen::Dynamic, Eigen::Dynamic>);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
