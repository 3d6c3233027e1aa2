#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/model/discretize.hpp>
#include <ctrl/model/linearize.hpp>
#include <ctrl/models/cartpole.hpp>
#include <ctrl/models/double_integrator.hpp>
#include <ctrl/models/pendulum.hpp>
#include <ctrl/models/unicycle.hpp>
#include <random>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

template <class M>
double relative_jacobian_gap(const M& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> dist(-2.0, 2.0);
  Vector<double, M::nx> x;
  Vector<double, M::nu> u;
  for (int i = 0; i < M::nx; ++i)
    x(i) = dist(rng);
  for (int i = 0; i < M::nu; ++i)
    u(i) = dist(rng);
  const auto ad = linearize(model, x, u);
  const auto fd = linearize(model, x, u, Differentiation::CentralDifference);
  const double scale = std::max({1.0, ad.A.cwiseAbs().maxCoeff(), ad.B.cwiseAbs().maxCoeff()});
  return std::max((ad.A - fd.A).cwiseAbs().maxCoeff(), (ad.B - fd.B).cwiseAbs().maxCoeff()) / scale;
}

}  // namespace

TEST_CASE("pendulum Jacobian at upright equals Example 3.3.1's closed form") {
  const models::Pendulum pendulum{models::Pendulum::Params{2.0, 0.5, 9.81}};
  const Vector<double, 2> x0 = Vector<double, 2>::Zero();
  const Vector<double, 1> u0 = Vector<double, 1>::Zero();
  const auto J = linearize(pendulum, x0, u0);
  Eigen::Matrix2d A;
  A << 0, 1, 9.81 / 0.5, 0;
  Eigen::Vector2d B(0, 1 / (2.0 * 0.5 * 0.5));
  CHECK((J.A - A).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((J.B - B).cwiseAbs().maxCoeff() < 1e-14);
  // One eigenvalue in the right half-plane: +sqrt(g/l), the larger (real) root of
  // λ² − tr(A) λ + det(A) = 0.
  const double tr = J.A(0, 0) + J.A(1, 1), det = J.A(0, 0) * J.A(1, 1) - J.A(0, 1) * J.A(1, 0);
  CHECK(tr / 2 + std::sqrt(tr * tr / 4 - det) == Approx(std::sqrt(9.81 / 0.5)));
}

TEST_CASE("cart-pole Jacobian at upright equals exercise 2's entries") {
  const models::CartPole::Params p{2.0, 10.0, 1.0, 9.81};
  const models::CartPole cartpole{p};
  const Vector<double, 4> up(0, M_PI, 0, 0);
  const Vector<double, 1> u0 = Vector<double, 1>::Zero();
  const auto J = linearize(cartpole, up, u0);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A(0, 2) = 1;
  A(1, 3) = 1;
  A(2, 1) = p.mp * p.g / p.mc;
  A(3, 1) = (p.mc + p.mp) * p.g / (p.mc * p.l);
  Eigen::Vector4d B(0, 0, 1 / p.mc, 1 / (p.mc * p.l));
  CHECK((J.A - A).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((J.B - B).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("AutoDiff matches central differences at random points for every model") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    CHECK(relative_jacobian_gap(models::Pendulum{}, rng) < 1e-7);
    CHECK(relative_jacobian_gap(models::CartPole{}, rng) < 1e-7);
    CHECK(relative_jacobian_gap(models::Unicycle{}, rng) < 1e-7);
    CHECK(relative_jacobian_gap(models::DoubleIntegrator{}, rng) < 1e-7);
  }
}

TEST_CASE("linearizing the Euler map gives I + dt A and dt B") {
  const models::CartPole cartpole;
  const Vector<double, 4> s(0.3, 2.0, -0.5, 1.0);
  const Vector<double, 1> u(4.0);
  const auto Jc = linearize(cartpole, s, u);
  const auto Jd = linearize(discretize(cartpole, 0.1, Integrator::Euler), s, u);
  CHECK((Jd.A - (Eigen::Matrix4d::Identity() + 0.1 * Jc.A)).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((Jd.B - 0.1 * Jc.B).cwiseAbs().maxCoeff() < 1e-14);
  // The RK4 map: AutoDiff through four stages agrees with differences.
  const auto rk4 = discretize(cartpole, 0.1, Integrator::RK4);
  const auto Ja = linearize(rk4, s, u);
  const auto Jf = linearize(rk4, s, u, Differentiation::CentralDifference);
  CHECK((Ja.A - Jf.A).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((Ja.B - Jf.B).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("the cart-pole linearization is the same all along exercise 2's reference") {
  // Exercise 2, part 4(a): along s̄(t) = (a sin ωt, π, aω cos ωt, 0) with ū = 0 the Euler map's
  // Jacobians equal those at the upright equilibrium, because f does not depend on x or ẋ.
  const auto f = discretize(models::CartPole{}, 0.1, Integrator::Euler);
  const Vector<double, 4> up(0.0, M_PI, 0.0, 0.0);
  const Vector<double, 1> u0 = Vector<double, 1>::Zero();
  const auto J0 = linearize(f, up, u0);
  const double a = 10, w = 2 * M_PI / 10;
  for (double t : {0.7, 2.1, 4.4}) {
    const Vector<double, 4> s(a * std::sin(w * t), M_PI, a * w * std::cos(w * t), 0.0);
    const auto J = linearize(f, s, u0);
    CHECK((J.A - J0.A).norm() == 0);
    CHECK((J.B - J0.B).norm() == 0);
  }
}

TEST_CASE("dynamic sizes give the same Jacobians as fixed sizes") {
  const models::Pendulum pendulum;
  auto dynamic_pendulum = [&](const auto& x, const auto& u) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    const Vector<T, 2> xf = x;
    const Vector<T, 1> uf = u;
    return Vector<T, Dynamic>(pendulum(xf, uf));
  };
  Eigen::VectorXd x(2), u(1);
  x << 0.4, -1.0;
  u << 0.7;
  const auto Jd = linearize(dynamic_pendulum, x, u);
  const auto Jf = linearize(pendulum, Vector<double, 2>(x), Vector<double, 1>(u));
  REQUIRE(Jd.A.rows() == 2);
  REQUIRE(Jd.B.cols() == 1);
  CHECK((Jd.A - Jf.A).norm() < 1e-15);
  CHECK((Jd.B - Jf.B).norm() < 1e-15);
  const auto Jdf = linearize(dynamic_pendulum, x, u, Differentiation::CentralDifference);
  CHECK((Jdf.A - Jf.A).norm() < 1e-8);
}

TEST_CASE("gradient and Hessian of a scalar function match the closed form") {
  // g(z) = z0² z1 + sin(z2) z0
  auto g = [](const auto& z) {
    using std::sin;
    return z(0) * z(0) * z(1) + sin(z(2)) * z(0);
  };
  const Vector<double, 3> z(0.5, -1.5, 0.8);
  Vector<double, 3> grad(2 * z(0) * z(1) + std::sin(z(2)), z(0) * z(0), std::cos(z(2)) * z(0));
  Eigen::Matrix3d H;
  H << 2 * z(1), 2 * z(0), std::cos(z(2)), 2 * z(0), 0, 0, std::cos(z(2)), 0,
      -std::sin(z(2)) * z(0);
  CHECK((gradient(g, z) - grad).norm() < 1e-14);
  CHECK((gradient(g, z, Differentiation::CentralDifference) - grad).norm() < 1e-9);
  CHECK((hessian(g, z) - H).norm() < 1e-14);
  CHECK((hessian(g, z, Differentiation::CentralDifference) - H).norm() < 1e-6);
  const Eigen::VectorXd zd = z;
  CHECK((hessian(g, zd) - H).norm() < 1e-14);
}

TEST_CASE("weighted dynamics Hessian is the pendulum's closed form") {
  const models::Pendulum pendulum;
  const Vector<double, 2> x(0.6, 1.2);
  const Vector<double, 1> u(0.3);
  const Vector<double, 2> w(3.0, -2.0);
  // Only f2 = (g/l) sin θ + u/(m l²) is curved: ∂²f2/∂θ² = −(g/l) sin θ.
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected(0, 0) = w(1) * -9.81 * std::sin(x(0));
  CHECK((weighted_hessian(pendulum, x, u, w) - expected).norm() < 1e-13);
  CHECK(
      (weighted_hessian(pendulum, x, u, w, Differentiation::CentralDifference) - expected).norm() <
      1e-5);
  CHECK(component_hessian(pendulum, x, u, 0).norm() == 0.0);
  const models::CartPole cartpole;
  const Vector<double, 4> s(0.1, 2.0, 0.4, -0.7);
  const Vector<double, 1> f(3.0);
  for (Index i = 0; i < 4; ++i) {
    const auto ad = component_hessian(cartpole, s, f, i);
    const auto fd = component_hessian(cartpole, s, f, i, Differentiation::CentralDifference);
    CHECK((ad - fd).cwiseAbs().maxCoeff() < 1e-5 * std::max(1.0, ad.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("fixed-size linearize and weighted_hessian do not allocate") {
  const models::CartPole cartpole;
  const auto map = discretize(cartpole, 0.05, Integrator::RK4);
  const Vector<double, 4> s(0.1, 2.0, 0.4, -0.7);
  const Vector<double, 1> u(1.0);
  const Vector<double, 4> ones = Vector<double, 4>::Ones();
  double sink = 0;
  const long n = ctrl_test::count_allocations([&] {
    for (int i = 0; i < 10; ++i) {
      sink += linearize(map, s, u).A.sum();
      sink += linearize(map, s, u, Differentiation::CentralDifference).B.sum();
      sink += weighted_hessian(cartpole, s, u, ones).sum();
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sink));
}
