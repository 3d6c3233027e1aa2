// lqr, dlqr, care and dare in float at a fixed size: the double integrator against its closed
// form (continuous) and against a long Riccati recursion in long double (discrete), without heap
// use, and the precondition failures. test_lqr_are_float.cpp runs the CAREX and DAREX
// collections in float at run-time sizes.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/lqr/lqr.hpp"
#include "support/allocation_counter.hpp"

namespace {

using ctrl::Matrix;
using ctrl::SquareMatrix;
using ctrl::Status;

constexpr float eps = std::numeric_limits<float>::epsilon();

// The stabilizing DARE solution of the sampled double integrator (A = [[1, dt], [0, 1]],
// B = [dt²/2, dt], Q = I, R = r) by the Riccati recursion P ← Q + AᵀPA − AᵀPB BᵀPA/(r + BᵀPB)
// in long double, run until it stops changing (it converges linearly at the rate ρ(A − BK)²).
SquareMatrix<long double, 2> dare_by_recursion(long double dt, long double r) {
  SquareMatrix<long double, 2> P = SquareMatrix<long double, 2>::Identity();
  const long double a01 = dt, b0 = dt * dt / 2, b1 = dt;
  for (int iteration = 0; iteration < 100000; ++iteration) {
    // AᵀPA and AᵀPB by hand for A = [[1, a01], [0, 1]].
    const long double pa00 = P(0, 0), pa01 = a01 * P(0, 0) + P(0, 1),
                      pa11 = a01 * a01 * P(0, 0) + 2 * a01 * P(0, 1) + P(1, 1);
    const long double pb0 = P(0, 0) * b0 + P(0, 1) * b1, pb1 = P(0, 1) * b0 + P(1, 1) * b1;
    const long double f0 = pb0, f1 = a01 * pb0 + pb1;  // AᵀPB
    const long double h = r + b0 * pb0 + b1 * pb1;     // r + BᵀPB
    SquareMatrix<long double, 2> next;
    next(0, 0) = 1 + pa00 - f0 * f0 / h;
    next(0, 1) = next(1, 0) = pa01 - f0 * f1 / h;
    next(1, 1) = 1 + pa11 - f1 * f1 / h;
    const bool settled = (next - P).cwiseAbs().maxCoeff() == 0;
    P = next;
    if (settled) break;
  }
  return P;
}

}  // namespace

TEST_CASE("float lqr and dlqr of the double integrator: closed form, recursion, no heap",
          "[lqr][are][float]") {
  using M2 = SquareMatrix<float, 2>;
  M2 Ac, Ad;
  Ac << 0, 1, 0, 0;
  const float dt = 0.1f;
  Ad << 1, dt, 0, 1;
  const Matrix<float, 2, 1> Bc(0, 1), Bd(dt * dt / 2, dt);
  const M2 Q = M2::Identity();
  const Matrix<float, 1, 1> R = Matrix<float, 1, 1>::Constant(1);
  bool ok = false;
  ctrl::LqrSolution<float, 2, 1> c, d;
  const long allocations = ctrl_test::count_allocations([&] {
    const auto rc = ctrl::lqr(Ac, Bc, Q, R);
    const auto rd = ctrl::dlqr(Ad, Bd, Q, R);
    ok = rc.ok() && rd.ok();
    c = rc.value();
    d = rd.value();
  });
  REQUIRE(ok);
  CHECK(allocations == 0);
  // ẍ = u, Q = I, R = 1: P = [[√3, 1], [1, √3]], K = [1, √3] (eq. 3.12).
  const float s3 = std::sqrt(3.0f);
  CHECK(std::abs(c.P(0, 0) - s3) <= 8 * eps * s3);
  CHECK(std::abs(c.P(0, 1) - 1) <= 8 * eps * s3);
  CHECK(std::abs(c.P(1, 1) - s3) <= 8 * eps * s3);
  CHECK(std::abs(c.K(0) - 1) <= 8 * eps * s3);
  CHECK(std::abs(c.K(1) - s3) <= 8 * eps * s3);
  // The discrete P against the long-double recursion of the same (float-rounded) data.
  const SquareMatrix<long double, 2> exact = dare_by_recursion(dt, 1);
  const long double scale = exact.cwiseAbs().maxCoeff();
  const long double gap = (d.P.cast<long double>() - exact).cwiseAbs().maxCoeff() / scale;
  INFO("discrete P relative gap " << double(gap));
  CHECK(gap <= 64 * eps);
}

TEST_CASE("float Riccati solvers report violated preconditions", "[lqr][are][float]") {
  using M2 = SquareMatrix<float, 2>;
  M2 A;
  A << 2, 0, 0, 0.5f;
  const Matrix<float, 2, 1> B(0, 1);  // the unstable mode e₁ is not reached
  const M2 Q = M2::Identity();
  const Matrix<float, 1, 1> R = Matrix<float, 1, 1>::Constant(1);
  CHECK(ctrl::dare(A, B, Q, R).status() == Status::NotStabilizable);
  CHECK(ctrl::care(A, B, Q, R).status() == Status::NotStabilizable);
  CHECK(ctrl::dlqr(A, B, Q, -R).status() == Status::NotConvex);
  M2 asymmetric = Q;
  asymmetric(0, 1) = 0.5f;
  CHECK(ctrl::lqr(A, B, asymmetric, R).status() == Status::InvalidInput);
}
