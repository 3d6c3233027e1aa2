#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/dynamics_curvature.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

// x⁺ = (x0 + x1 u0, sin(x0) x1 + u0², x2 exp(u1)): its second derivatives by hand below.
struct Map {
  template <class T>
  Vector<T, 3> operator()(const Vector<T, 3>& x, const Vector<T, 2>& u) const {
    using std::exp;
    using std::sin;
    Vector<T, 3> y;
    y << x(0) + x(1) * u(0), sin(x(0)) * x(1) + u(0) * u(0), x(2) * exp(u(1));
    return y;
  }
};

// The same map on run-time sized vectors.
struct DynamicMap {
  template <class T>
  Vector<T, Dynamic> operator()(const Vector<T, Dynamic>& x, const Vector<T, Dynamic>& u) const {
    const Vector<T, 3> xs = x;
    const Vector<T, 2> us = u;
    return Map{}(xs, us);
  }
};

// Σ_i p_i ∇²f_i of Map at (x, u) in z = (x0, x1, x2, u0, u1).
Matrix<double, 5, 5> exact(const Vector<double, 3>& x, const Vector<double, 2>& u,
                           const Vector<double, 3>& p) {
  Matrix<double, 5, 5> H = Matrix<double, 5, 5>::Zero();
  H(1, 3) = H(3, 1) = p(0);                   // ∂²(x1 u0)
  H(0, 0) = -p(1) * std::sin(x(0)) * x(1);    // ∂²(sin x0 · x1)/∂x0²
  H(0, 1) = H(1, 0) = p(1) * std::cos(x(0));  // ∂²(sin x0 · x1)/∂x0∂x1
  H(3, 3) = 2 * p(1);                         // ∂²(u0²)
  H(2, 4) = H(4, 2) = p(2) * std::exp(u(1));  // ∂²(x2 e^{u1})/∂x2∂u1
  H(4, 4) = p(2) * x(2) * std::exp(u(1));     // ∂²(x2 e^{u1})/∂u1²
  return H;
}

}  // namespace

TEST_CASE("dynamics_curvature matches the hand-derived weighted Hessian") {
  const Vector<double, 3> x(0.4, -1.2, 0.7);
  const Vector<double, 2> u(0.3, -0.5);
  const Vector<double, 3> p(1.5, -0.7, 2.0);
  const Matrix<double, 5, 5> H = exact(x, u, p);
  const Matrix<double, 5, 5> by_jacobians = dynamics_curvature(Map{}, x, u, p);
  CHECK((by_jacobians - H).norm() < 1e-8 * H.norm());
  CHECK((by_jacobians - by_jacobians.transpose()).norm() == 0.0);
  const Matrix<double, 5, 5> by_differences =
      dynamics_curvature(Map{}, x, u, p, Differentiation::CentralDifference);
  CHECK((by_differences - H).norm() < 1e-5 * H.norm());
  CHECK((weighted_hessian(Map{}, x, u, p) - H).norm() < 1e-12 * H.norm());

  // Eigen expressions as arguments, and run-time sizes under the same call.
  const Matrix<double, 5, 5> from_expressions =
      dynamics_curvature(Map{}, 2 * x - x, u + Vector<double, 2>::Zero(), p.array().matrix());
  CHECK((from_expressions - by_jacobians).norm() == 0.0);
  const VectorXd xd = x, ud = u, pd = p;
  const MatrixXd dynamic = dynamics_curvature(DynamicMap{}, xd, ud, pd);
  REQUIRE(dynamic.rows() == 5);
  REQUIRE(dynamic.cols() == 5);
  CHECK((dynamic - by_jacobians).norm() < 1e-14 * H.norm());
  const MatrixXd dynamic_differences =
      dynamics_curvature(DynamicMap{}, xd, ud, pd, Differentiation::CentralDifference);
  CHECK((dynamic_differences - by_differences).norm() < 1e-14 * H.norm());
}

TEST_CASE("dynamics_curvature of a discretized model allocates nothing with fixed sizes") {
  const auto f = discretize(models::Pendulum{}, 0.05, Integrator::RK4);
  const Vector<double, 2> x(2.8, 0.3);
  const Vector<double, 1> u(1.5);
  const Vector<double, 2> p(1.0, -0.5);
  Matrix<double, 3, 3> H;
  const long allocations =
      ctrl_test::count_allocations([&] { H = dynamics_curvature(f, x, u, p); });
  CHECK(allocations == 0);
  const Matrix<double, 3, 3> reference = weighted_hessian(f, x, u, p);
  CHECK((H - reference).norm() < 1e-8 * reference.norm());
}
