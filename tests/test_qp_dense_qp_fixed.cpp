// Dense QP solver with fixed sizes: the same cvxopt references as the run-time-size tests, and
// solves (cold, warm, after an infeasible one) that allocate nothing on the heap.

#include <catch2/catch.hpp>
#include <ctrl/qp/dense_qp.hpp>
#include <limits>

#include "support/allocation_counter.hpp"
#include "test_qp_data.hpp"
#include "test_qp_kkt.hpp"

using ctrl::QpStart;
using ctrl::Status;

namespace {

template <int Nz, int Nc>
void check_fixed(const ctrl_test::Problem& p) {
  using Solver = ctrl::DenseQpSolver<double, Nz, Nc>;
  REQUIRE(p.H.rows() == Nz);
  REQUIRE(p.C.rows() == Nc);
  const typename Solver::MatrixZ H = p.H;
  const typename Solver::MatrixCZ C = p.C;
  const typename Solver::VectorZ g = p.g, zl = p.zl, zu = p.zu;
  const typename Solver::VectorC l = p.l, u = p.u;
  typename Solver::VectorC l_bad = l, u_bad = u;
  l_bad(0) = u_bad(0) = 1e3;  // row 0 pinned far away while z is pinned at z_ref: infeasible
  const typename Solver::VectorZ z_pin = p.z_ref;
  const typename Solver::VectorZ g2 = g + Solver::VectorZ::Constant(0.5);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  Status cold = Status::InvalidInput, warm = cold, bad = cold, again = cold;
  const long allocations = ctrl_test::count_allocations([&] {
    cold = solver.solve(g, l, u, zl, zu, QpStart::Cold).status();
    warm = solver.solve(g2, l, u, zl, zu, QpStart::Warm).status();
    bad = solver.solve(g, l_bad, u_bad, z_pin, z_pin, QpStart::Warm).status();
    again = solver.solve(g, l, u, zl, zu, QpStart::Warm).status();
  });
  CHECK(allocations == 0);
  CHECK(cold == Status::Optimal);
  CHECK(warm == Status::Optimal);
  CHECK(bad == Status::Infeasible);
  REQUIRE(again == Status::Optimal);
  const Eigen::VectorXd z = solver.z();
  CHECK((z - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
  const Eigen::VectorXd y = solver.y(), w = solver.w();
  CHECK(ctrl_test::kkt_residuals(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu, z, y, w).worst() <= 1e-9);
}

}  // namespace

TEST_CASE("fixed-size solves match cvxopt and allocate nothing") {
  const auto problems = ctrl_test::load_problems();
  check_fixed<16, 31>(problems.at(1));
  check_fixed<24, 38>(problems.at(10));
}

TEST_CASE("fixed-size solve_qp") {
  const auto p = ctrl_test::load_problems().at(0);
  const auto r = ctrl::solve_qp<double, 5, 3>(p.H, p.g, p.C, p.l, p.u, p.zl, p.zu);
  REQUIRE(r.ok());
  CHECK((r.value() - p.z_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1 + p.z_ref.norm()));
  Eigen::Matrix<double, 5, 5> indefinite = p.H;
  indefinite(0, 0) = -1;
  const auto nc = ctrl::solve_qp<double, 5, 3>(indefinite, p.g, p.C, p.l, p.u, p.zl, p.zu);
  CHECK(nc.status() == Status::NotConvex);
}
