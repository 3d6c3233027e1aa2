// Dense QP solver with fixed sizes: the same cvxopt references as the run-time-size tests, and
// solves (cold, from a given unconstrained minimizer, warm, after an infeasible one) that allocate
// nothing on the heap.

#include <catch2/catch.hpp>
#include <ctrl/qp/dense_qp.hpp>
#include <limits>
#include <type_traits>

#include "support/allocation_counter.hpp"
#include "support/qp_kkt.hpp"
#include "test_qp_data.hpp"

using ctrl::QpStart;
using ctrl::Status;

namespace {

template <int Nz, int Nc>
void check_fixed(const ctrl_test::Problem& p) {
  using Solver = ctrl::DenseQpSolver<double, Nz, Nc>;
  REQUIRE(p.H.rows() == Nz);
  REQUIRE(p.C.rows() == Nc);
  const typename Solver::HessianMatrix H = p.H;
  const typename Solver::ConstraintMatrix C = p.C;
  const typename Solver::PrimalVector g = p.g, zl = p.zl, zu = p.zu;
  const typename Solver::ConstraintVector l = p.l, u = p.u;
  typename Solver::ConstraintVector l_bad = l, u_bad = u;
  l_bad(0) = u_bad(0) = 1e3;  // row 0 pinned far away while z is pinned at z_ref: infeasible
  const typename Solver::PrimalVector z_pin = p.z_ref;
  const typename Solver::PrimalVector g2 = g + Solver::PrimalVector::Constant(0.5);
  Solver solver;
  REQUIRE(solver.setup(H, C).ok());
  typename Solver::PrimalVector z0;
  typename Solver::ConstraintVector cz0;
  Status minimizer = Status::InvalidInput, given = minimizer, cold = minimizer, warm = cold,
         bad = cold, again = cold;
  const long allocations = ctrl_test::count_allocations([&] {
    minimizer = solver
                    .unconstrained_minimizer(ctrl::const_view(g), ctrl::dynamic_view(z0),
                                             ctrl::dynamic_view(cz0))
                    .status();
    given = solver.solve_cold(g, l, u, zl, zu, z0, cz0).status();
    cold = solver.solve(g, l, u, zl, zu, QpStart::Cold).status();
    warm = solver.solve(g2, l, u, zl, zu, QpStart::Warm).status();
    bad = solver.solve(g, l_bad, u_bad, z_pin, z_pin, QpStart::Warm).status();
    again = solver.solve(g, l, u, zl, zu, QpStart::Warm).status();
  });
  CHECK(allocations == 0);
  CHECK(minimizer == Status::Ok);
  CHECK(given == Status::Ok);
  CHECK(cold == Status::Ok);
  CHECK(warm == Status::Ok);
  CHECK(bad == Status::Infeasible);
  REQUIRE(again == Status::Ok);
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

TEST_CASE("fixed-size solve_qp and solver take Eigen expressions without allocating") {
  // The problem of the run-time-size expression test: H = diag(2, 4, 8), g = 1, rows
  // z₀ + z₁ + z₂ ≥ 0 (active: z = 0) and z₀ ≤ 10 (inactive).
  const Eigen::Matrix3d H = Eigen::Vector3d(2, 4, 8).asDiagonal();
  Eigen::Matrix<double, 2, 3> C;
  C << 1, 1, 1, 1, 0, 0;
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d l(0, -inf), u(inf, 10);
  const auto r = ctrl::solve_qp(H, Eigen::Vector3d::Ones(), C, l, u,
                                Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf));
  static_assert(std::is_same_v<std::decay_t<decltype(r.value())>, Eigen::Vector3d>);
  REQUIRE(r.ok());
  CHECK(r.value().lpNorm<Eigen::Infinity>() <= 1e-14);
  ctrl::DenseQpSolver<double, 3, 2> solver;
  REQUIRE(solver.setup(2.0 * H, C.eval()).ok());
  bool ok = false;
  const long allocations = ctrl_test::count_allocations([&] {
    ok = solver
             .solve(2.0 * Eigen::Vector3d::Ones(), l, u.array().matrix(),
                    Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf))
             .ok();
  });
  CHECK(allocations == 0);
  REQUIRE(ok);
  CHECK(solver.z().lpNorm<Eigen::Infinity>() <= 1e-14);
  CHECK(solver.iterations() >= 1);
}
