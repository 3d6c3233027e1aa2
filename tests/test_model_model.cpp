// The model concept of ctrl/model/model.hpp: the library's models and a user's model satisfy it,
// types that break it are told apart by the query, and the check runs where a model enters the
// library (linearize, jacobians, discretize, simulate) while plain maps f(x, u) stay accepted.
// (A model that breaks the concept fails to compile with the messages the header lists; ctest
// cannot run a test that must not compile, so the negative cases are checked with is_model_v.)
#include <catch2/catch.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/jacobians.hpp>
#include <ctrl/model/model.hpp>
#include <ctrl/model/simulate.hpp>
#include <ctrl/models/cartpole.hpp>
#include <ctrl/models/double_integrator.hpp>
#include <ctrl/models/pendulum.hpp>
#include <ctrl/models/unicycle.hpp>

using namespace ctrl;

namespace {

// A user's model: a damped cart ẍ = −c ẋ + u with a closed-form Jacobian.
struct DampedCart {
  static constexpr int nx = 2, nu = 1;
  double c = 0.5;
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    return Vector<T, 2>(x(1), -T(c) * x(1) + u(0));
  }
  void jacobians(const Vector<double, 2>&, const Vector<double, 1>&, Matrix<double, 2, 2>& A,
                 Matrix<double, 2, 1>& B) const {
    A << 0, 1, 0, -c;
    B << 0, 1;
  }
};

struct NoSizes {
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>&) const {
    return x;
  }
};

struct NoInputCount {
  static constexpr int nx = 2;
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>&) const {
    return x;
  }
};

struct DoubleOnly {
  static constexpr int nx = 2, nu = 1;
  Vector<double, 2> operator()(const Vector<double, 2>& x, const Vector<double, 1>&) const {
    return x;
  }
};

struct WrongReturn {
  static constexpr int nx = 2, nu = 1;
  template <class T>
  T operator()(const Vector<T, 2>& x, const Vector<T, 1>&) const {
    return x(0);
  }
};

}  // namespace

TEST_CASE("the library's models and a user's model satisfy the model concept", "[model]") {
  STATIC_REQUIRE(check_model<models::CartPole>());
  STATIC_REQUIRE(check_model<models::DoubleIntegrator>());
  STATIC_REQUIRE(check_model<models::Pendulum>());
  STATIC_REQUIRE(check_model<models::Unicycle>());
  STATIC_REQUIRE(check_model<DampedCart>());
  STATIC_REQUIRE(check_model<DiscreteModel<models::Pendulum>>());
  STATIC_REQUIRE(check_model<DiscreteModel<models::CartPole, float>>());
  STATIC_REQUIRE(is_model_v<DampedCart>);
}

TEST_CASE("is_model_v tells apart each broken requirement", "[model]") {
  STATIC_REQUIRE_FALSE(is_model_v<NoSizes>);
  STATIC_REQUIRE_FALSE(is_model_v<NoInputCount>);
  STATIC_REQUIRE_FALSE(is_model_v<DoubleOnly>);
  STATIC_REQUIRE_FALSE(is_model_v<WrongReturn>);
  STATIC_REQUIRE_FALSE(is_model_v<int>);
}

TEST_CASE("a user's model goes through jacobians, discretize and simulate", "[model]") {
  const DampedCart cart;
  const Vector<double, 2> x(1.0, 2.0);
  const Vector<double, 1> u(0.5);
  // The closed-form member is used, and agrees with AutoDiff through linearize.
  Matrix<double, 2, 2> A;
  Matrix<double, 2, 1> B;
  jacobians(cart, x, u, Differentiation::AutoDiff, A, B);
  const auto J = linearize(cart, x, u);
  CHECK((A - J.A).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((B - J.B).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(A(1, 1) == -0.5);

  // Euler step of the discrete map: x + dt (ẋ, −c ẋ + u).
  const auto map = discretize(cart, 0.1, Integrator::Euler);
  const Vector<double, 2> next = map(x, u);
  CHECK(next(0) == Approx(1.0 + 0.1 * 2.0).epsilon(1e-15));
  CHECK(next(1) == Approx(2.0 + 0.1 * (-0.5 * 2.0 + 0.5)).epsilon(1e-15));

  // With u = 0 the velocity decays as e^{−c t}.
  const auto r = simulate(
      cart, [](double, const Vector<double, 2>&) { return Vector<double, 1>::Zero().eval(); }, x,
      2.0, 0.1);
  REQUIRE(r.ok());
  CHECK(r->x.back()(1) == Approx(2.0 * std::exp(-0.5 * 2.0)).epsilon(1e-7));
}

TEST_CASE("linearize and jacobians still take plain maps without nx and nu", "[model]") {
  const auto map = [](const auto& x, const auto& u) {
    using V = std::decay_t<decltype(x)>;
    return V(x(1), u(0) * x(0));
  };
  const Vector<double, 2> x(3.0, 4.0);
  const Vector<double, 1> u(2.0);
  Matrix<double, 2, 2> A;
  Matrix<double, 2, 1> B;
  jacobians(map, x, u, Differentiation::AutoDiff, A, B);
  CHECK(A(0, 1) == 1.0);
  CHECK(A(1, 0) == 2.0);
  CHECK(B(1, 0) == 3.0);
}

TEST_CASE("simulate names x0 when its run-time size is not the model's nx", "[model]") {
  const auto zero = [](double, const Vector<double, 2>&) {
    return Vector<double, 1>::Zero().eval();
  };
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3);
  const auto r = simulate(models::DoubleIntegrator{}, zero, x0, 1.0, 0.1);
  CHECK(r.status() == Status::InvalidInput);
  CHECK(std::string(r.message()).find("x0") != std::string::npos);
  const auto ok = simulate(models::DoubleIntegrator{}, zero, Eigen::VectorXd::Ones(2), 1.0, 0.1);
  CHECK(ok.ok());
}
