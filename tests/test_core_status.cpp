#include <catch2/catch.hpp>
#include <cstring>
#include <ctrl/core/checks.hpp>
#include <ctrl/core/status.hpp>
#include <ctrl/core/types.hpp>
#include <limits>

#include "support/allocation_counter.hpp"

using namespace ctrl;

TEST_CASE("to_string names every status") {
  CHECK(std::strcmp(to_string(Status::Ok), "Ok") == 0);
  CHECK(std::strcmp(to_string(Status::Optimal), "Ok") == 0);
  CHECK(std::strcmp(to_string(Status::InvalidInput), "InvalidInput") == 0);
  CHECK(std::strcmp(to_string(Status::NotStabilizable), "NotStabilizable") == 0);
  CHECK(std::strcmp(to_string(Status::NotDetectable), "NotDetectable") == 0);
  CHECK(std::strcmp(to_string(Status::NotConvex), "NotConvex") == 0);
  CHECK(std::strcmp(to_string(Status::Infeasible), "Infeasible") == 0);
  CHECK(std::strcmp(to_string(Status::MaxIterations), "MaxIterations") == 0);
  CHECK(std::strcmp(to_string(Status::TimeLimit), "TimeLimit") == 0);
  CHECK(std::strcmp(to_string(Status::NumericalFailure), "NumericalFailure") == 0);
}

TEST_CASE("Result carries value, status and message without allocating") {
  long allocations = ctrl_test::count_allocations([] {
    Result<Vector<double, 3>> good(Vector<double, 3>(1, 2, 3));
    Result<Vector<double, 3>> bad(Status::InvalidInput, "x0 is not finite");
    if (!good.ok() || good.value()(2) != 3.0 || bad.ok()) std::abort();
    if (bad.status() != Status::InvalidInput) std::abort();
  });
  CHECK(allocations == 0);
  Result<double> r(Status::MaxIterations, "iteration cap reached", 4.0);
  CHECK_FALSE(r.ok());
  CHECK_FALSE(static_cast<bool>(r));
  CHECK(r.value() == 4.0);
  CHECK(std::strcmp(r.message(), "iteration cap reached") == 0);
  Result<double> ok(2.5);
  CHECK(ok.ok());
  CHECK(*ok == 2.5);
  CHECK(std::strcmp(ok.message(), "") == 0);
}

TEST_CASE("the allocation counter sees both operator new and Eigen's malloc") {
  CHECK(ctrl_test::count_allocations([] {
          int* volatile p = new int(3);
          delete p;
        }) == 1);
  CHECK(ctrl_test::count_allocations([] {
          Eigen::MatrixXd m(4, 4);
          m.setZero();
        }) >= 1);
  CHECK(ctrl_test::count_allocations([] {
          Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
          m = m * m;
        }) == 0);
}

TEST_CASE("checks use tolerances relative to the matrix scale") {
  Eigen::Matrix2d s;
  s << 2, 1, 1, 3;
  CHECK(is_symmetric(s));
  CHECK(is_positive_definite(s));
  CHECK(is_positive_semidefinite(s));
  // The same verdicts at scale 1e12 and 1e-12.
  CHECK(is_positive_definite(Eigen::Matrix2d(1e12 * s)));
  CHECK(is_positive_definite(Eigen::Matrix2d(1e-12 * s)));

  Eigen::Matrix2d asym = s;
  asym(0, 1) += 1e-6;
  CHECK_FALSE(is_symmetric(asym));
  CHECK_FALSE(is_symmetric(Eigen::Matrix2d(1e12 * asym)));
  Eigen::Matrix2d tiny_asym = s;
  tiny_asym(0, 1) += 1e-14;
  CHECK(is_symmetric(tiny_asym));

  Eigen::Matrix2d singular;  // rank one: semidefinite, not definite
  singular << 1, 1, 1, 1;
  CHECK(is_positive_semidefinite(singular));
  CHECK_FALSE(is_positive_definite(singular));
  Eigen::Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;
  CHECK_FALSE(is_positive_semidefinite(indefinite));
  CHECK(is_positive_semidefinite(Eigen::Matrix2d::Zero()));
  CHECK_FALSE(is_positive_definite(Eigen::Matrix2d::Zero()));

  Eigen::Matrix2d nan = s;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(all_finite(nan));
  CHECK_FALSE(is_symmetric(nan));
  CHECK_FALSE(is_positive_semidefinite(nan));

  Eigen::MatrixXd rect(2, 3);
  rect.setZero();
  CHECK_FALSE(is_symmetric(rect));
  Eigen::MatrixXd dyn = s;
  CHECK(is_positive_definite(dyn));
}
