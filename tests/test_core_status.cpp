#include <catch2/catch.hpp>
#include <cstring>
#include <ctrl/core/status.hpp>
#include <ctrl/core/types.hpp>
#include <limits>

#include "support/allocation_counter.hpp"

using namespace ctrl;

TEST_CASE("to_string names every status") {
  CHECK(std::strcmp(to_string(Status::Ok), "Ok") == 0);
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
