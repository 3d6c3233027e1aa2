// Cholesky, LU and Gauss–Jordan inverse: reconstruction (LLᵀ = A, PA = LU, M M⁻¹ = I), solves
// against known solutions, the definiteness policy's pivot floor, and singular input.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/inverse.hpp"
#include "ctrl/linalg/lu.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_matrices.hpp"

using ctrl_test::Mat;

TEST_CASE("cholesky_in_place factors A = LLᵀ and solves with it", "[linalg]") {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat<5, 5> A = ctrl_test::random_spd<5>(rng, 0.1);
    Mat<5, 5> L = A;
    REQUIRE(ctrl::cholesky_in_place(L));
    const Mat<5, 5> lower = L.triangularView<Eigen::Lower>();
    CHECK((lower * lower.transpose() - A).cwiseAbs().maxCoeff() < 1e-14 * A.cwiseAbs().maxCoeff());
    const Mat<5, 2> X = ctrl_test::random_matrix<5, 2>(rng);
    Mat<5, 2> B = A * X;
    ctrl::cholesky_solve_in_place(L, B);
    CHECK((B - X).cwiseAbs().maxCoeff() < 1e-11);
  }
}

TEST_CASE("cholesky_in_place rejects indefinite and numerically singular matrices", "[linalg]") {
  Mat<2, 2> indefinite;
  indefinite << 1, 2, 2, 1;
  CHECK_FALSE(ctrl::cholesky_in_place(indefinite));
  // diag(1, δ): definite for δ above the floor 2ε, singular to rounding below it.
  for (const double delta : {1e-12, 1e-15, 1e-17}) {
    Mat<2, 2> m = Mat<2, 2>::Identity();
    m(1, 1) = delta;
    CHECK(ctrl::cholesky_in_place(m) == (delta > 2 * std::numeric_limits<double>::epsilon()));
  }
  Mat<2, 2> nan = Mat<2, 2>::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(ctrl::cholesky_in_place(nan));
  Mat<2, 2> inf = Mat<2, 2>::Identity();
  inf(0, 0) = std::numeric_limits<double>::infinity();
  CHECK_FALSE(ctrl::cholesky_in_place(inf));
  Eigen::MatrixXd empty(0, 0);
  CHECK(ctrl::cholesky_in_place(empty));
}

TEST_CASE("a pivot floor relative to the diagonal accepts a badly scaled definite matrix",
          "[linalg]") {
  // D A D with A = [[1, 0.5], [0.5, 1]] (definite, condition 3) and D = diag(1e8, 1): the global
  // floor 2ε·1e16 is above the second pivot 0.75, the diagonal floor 2ε·1 is not.
  Mat<2, 2> a;
  a << 1e16, 0.5e8, 0.5e8, 1;
  Mat<2, 2> global = a, diagonal = a;
  CHECK_FALSE(ctrl::cholesky_in_place(global));
  REQUIRE(ctrl::cholesky_in_place(diagonal, ctrl::PivotFloor::Diagonal));
  const Mat<2, 2> L = diagonal.triangularView<Eigen::Lower>();
  CHECK((L * L.transpose() - a).norm() <= 1e-15 * a.norm());
  CHECK(L(1, 1) == Approx(std::sqrt(0.75)).epsilon(1e-14));
  // An indefinite matrix is still rejected, at any scaling.
  Mat<2, 2> indefinite;
  indefinite << 1e16, 2e8, 2e8, 1;
  CHECK_FALSE(ctrl::cholesky_in_place(indefinite, ctrl::PivotFloor::Diagonal));
}

TEST_CASE("lu_in_place factors PA = LU and solves with A and Aᵀ", "[linalg]") {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat<6, 6> A = ctrl_test::random_matrix<6, 6>(rng);
    Mat<6, 6> lu = A;
    Eigen::Matrix<ctrl::Index, 6, 1> pivots;
    REQUIRE(ctrl::lu_in_place(lu, pivots));
    // Rebuild PA from the row exchanges and compare with LU.
    Mat<6, 6> PA = A;
    for (int k = 0; k < 6; ++k)
      PA.row(k).swap(PA.row(pivots(k)));
    const Mat<6, 6> L = lu.triangularView<Eigen::UnitLower>();
    const Mat<6, 6> U = lu.triangularView<Eigen::Upper>();
    CHECK((L * U - PA).cwiseAbs().maxCoeff() < 1e-13);
    for (int i = 0; i < 6; ++i)  // partial pivoting: |L| ≤ 1
      CHECK(L.row(i).cwiseAbs().maxCoeff() <= 1.0);
    const Mat<6, 3> X = ctrl_test::random_matrix<6, 3>(rng);
    Mat<6, 3> B = A * X, Bt = A.transpose() * X;
    ctrl::lu_solve_in_place(lu, pivots, B);
    ctrl::lu_transpose_solve_in_place(lu, pivots, Bt);
    CHECK((B - X).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((Bt - X).cwiseAbs().maxCoeff() < 1e-10);
  }
  Mat<3, 3> singular;
  singular << 1, 2, 3, 2, 4, 6, 0, 1, 1;
  Eigen::Matrix<ctrl::Index, 3, 1> pivots;
  CHECK_FALSE(ctrl::lu_in_place(singular, pivots));
}

TEST_CASE("invert_in_place gives M⁻¹ for fixed and dynamic sizes", "[linalg]") {
  std::mt19937 rng(3);
  const Mat<7, 7> M = ctrl_test::random_matrix<7, 7>(rng);
  Mat<7, 7> inverse;
  REQUIRE(ctrl::invert(M, inverse));
  CHECK((M * inverse - Mat<7, 7>::Identity()).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::MatrixXd dyn = M;
  REQUIRE(ctrl::invert_in_place(dyn));
  CHECK((dyn - inverse).cwiseAbs().maxCoeff() < 1e-12);
  Mat<2, 2> singular;
  singular << 1, 2, 2, 4;
  CHECK_FALSE(ctrl::invert_in_place(singular));
  CHECK(ctrl_test::count_allocations([&] {
          Mat<7, 7> m = M;
          Mat<7, 7> l = M;
          Eigen::Matrix<ctrl::Index, 7, 1> p;
          if (!ctrl::invert_in_place(m) || !ctrl::cholesky_in_place(l) || !ctrl::lu_in_place(l, p))
            m(0, 0) = 0;
        }) == 0);
}
