#pragma once
// The Riccati problems of bench_are and the two halves of the program: the ctrl solves, compiled
// in several translation units below bench/are/ so that a build on two cores shares the work of
// the eleven instantiations, and the SLICOT peer with the registrations in
// bench_are.cpp.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>

namespace are_bench {

struct Problem {
  std::string name;
  bool discrete = true;
  Eigen::MatrixXd A, B, Q, R;
};

/// ‖Res‖_F / ‖P‖_F of the Riccati equation of p at P.
double relative_residual(const Problem& p, const Eigen::MatrixXd& P);

/// Times ctrl::dare (discrete p) or ctrl::care on p copied into N×N, N×M and M×M matrices
/// (Eigen::Dynamic for dynamic sizes), with or without the precondition checks. Defined in
/// are/ctrl_solve.hpp and instantiated for the benchmarked sizes in bench/are/*.cpp.
template <int N, int M>
void bench_ctrl(benchmark::State& state, const Problem& p, bool checks);

using CtrlBench = void (*)(benchmark::State&, const Problem&, bool);

}  // namespace are_bench
