#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/double_integrator.hpp>
#include <limits>
#include <type_traits>

#include "support/test_data.hpp"

using namespace ctrl;

TEST_CASE("exact ZOH matches scipy's matrix exponential stored in tests/data") {
  const std::vector<double> v = ctrl_test::read_numbers("zoh_reference.txt");
  REQUIRE(!v.empty());
  std::size_t pos = 0;
  int cases = 0;
  auto take = [&](Index rows, Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Index i = 0; i < rows; ++i)
      for (Index j = 0; j < cols; ++j)
        m(i, j) = v.at(pos++);
    return m;
  };
  while (pos < v.size()) {
    const auto n = static_cast<Index>(v.at(pos++));
    const auto m = static_cast<Index>(v.at(pos++));
    const double dt = v.at(pos++);
    const Eigen::MatrixXd A = take(n, n), B = take(n, m), Ad = take(n, n), Bd = take(n, m);
    const auto d = discretize_zoh(A, B, dt);
    REQUIRE(d.ok());
    CHECK((d.value().A - Ad).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, Ad.norm()));
    CHECK((d.value().B - Bd).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, Bd.norm()));
    ++cases;
  }
  CHECK(cases == 3);
}

TEST_CASE("ZOH of the double integrator is the closed form; Euler is I + dt A") {
  Matrix<double, 2, 2> A;
  A << 0, 1, 0, 0;
  const Matrix<double, 2, 1> B(0, 1);
  const double dt = 0.3;
  const auto zoh = discretize_zoh(A, B, dt);
  REQUIRE(zoh.ok());
  Matrix<double, 2, 2> Ad;
  Ad << 1, dt, 0, 1;
  CHECK((zoh.value().A - Ad).norm() < 1e-15);
  CHECK((zoh.value().B - Matrix<double, 2, 1>(dt * dt / 2, dt)).norm() < 1e-15);
  const auto euler = discretize_euler(A, B, dt);
  REQUIRE(euler.ok());
  CHECK((euler.value().A - Ad).norm() < 1e-15);
  CHECK((euler.value().B - Matrix<double, 2, 1>(0, dt)).norm() < 1e-15);
}

TEST_CASE("discretization rejects bad input with a status") {
  Matrix<double, 2, 2> A = Matrix<double, 2, 2>::Identity();
  const Matrix<double, 2, 1> B(0, 1);
  CHECK(discretize_zoh(A, B, 0.0).status() == Status::InvalidInput);
  CHECK(discretize_euler(A, B, -1.0).status() == Status::InvalidInput);
  CHECK(discretize_zoh(A, B, std::numeric_limits<double>::infinity()).status() ==
        Status::InvalidInput);
  A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(discretize_zoh(A, B, 0.1).status() == Status::InvalidInput);
  const Eigen::MatrixXd Ad = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd Bd = Eigen::MatrixXd::Ones(2, 1);
  const auto bad = discretize_zoh(Ad, Bd, 0.1);
  CHECK(bad.status() == Status::InvalidInput);
  CHECK(std::string(bad.message()).find("rows") != std::string::npos);
  CHECK(std::string(bad.message()).rfind("B ", 0) == 0);  // the message names the matrix
  const auto not_square = discretize_euler(Eigen::MatrixXd::Ones(2, 3), Bd, 0.1);
  CHECK(not_square.status() == Status::InvalidInput);
  CHECK(std::string(not_square.message()).rfind("A ", 0) == 0);
  Matrix<double, 2, 1> B_nan = B;
  B_nan(1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::string(discretize_euler(Matrix<double, 2, 2>::Identity(), B_nan, 0.1).message())
            .rfind("B ", 0) == 0);
  const Eigen::MatrixXd huge = 1e3 * Eigen::MatrixXd::Identity(2, 2);
  CHECK(discretize_zoh(huge, Eigen::MatrixXd::Ones(2, 1), 10.0).status() ==
        Status::NumericalFailure);
}

TEST_CASE("a DiscreteModel's step has the scalar type of dt") {
  // A float step gives a float DiscreteModel whose map runs in float: x⁺ = x + dt ẋ.
  const auto euler = discretize(models::DoubleIntegrator{}, 0.5f, Integrator::Euler);
  STATIC_REQUIRE(std::is_same_v<decltype(euler.dt), float>);
  const Vector<float, 2> next = euler(Vector<float, 2>(1.0f, 2.0f), Vector<float, 1>(3.0f));
  CHECK(next(0) == 2.0f);
  CHECK(next(1) == 3.5f);
  STATIC_REQUIRE(std::is_same_v<decltype(discretize(models::DoubleIntegrator{}, 0.1).dt), double>);
}

TEST_CASE("DiscreteModel steps the continuous model with the chosen integrator") {
  const models::DoubleIntegrator di;
  const Vector<double, 2> x(1.0, 2.0);
  const Vector<double, 1> u(3.0);
  const auto euler = discretize(di, 0.5, Integrator::Euler);
  const auto rk4 = discretize(di, 0.5, Integrator::RK4);
  CHECK((euler(x, u) - Vector<double, 2>(2.0, 3.5)).norm() < 1e-15);
  CHECK((rk4(x, u) - Vector<double, 2>(1.0 + 1.0 + 3.0 * 0.125, 3.5)).norm() < 1e-15);
  STATIC_REQUIRE(decltype(rk4)::nx == 2);
  STATIC_REQUIRE(decltype(rk4)::nu == 1);
}
