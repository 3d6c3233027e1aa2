#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/ilqr/dynamics_curvature.hpp>
#include <ctrl/model/discretize.hpp>
#include <ctrl/models/pendulum.hpp>

#include "support/allocation_counter.hpp"

using namespace ctrl;

namespace {

// x⁺ = (x0 + x1 u0, sin(x0) x1 + u0² + x1 exp(u0)): its second derivatives by hand below. It has
// the pendulum's sizes (2 states, 1 input), so that both share their AutoDiff scalar types.
struct Map {
  template <class T>
  Vector<T, 2> operator()(const Vector<T, 2>& x, const Vector<T, 1>& u) const {
    using std::exp;
    using std::sin;
    Vector<T, 2> y;
    y << x(0) + x(1) * u(0), sin(x(0)) * x(1) + u(0) * u(0) + x(1) * exp(u(0));
    return y;
  }
};

// The same map on run-time sized vectors.
struct DynamicMap {
  template <class T>
  Vector<T, Dynamic> operator()(const Vector<T, Dynamic>& x, const Vector<T, Dynamic>& u) const {
    const Vector<T, 2> xs = x;
    const Vector<T, 1> us = u;
    return Map{}(xs, us);
  }
};

// Σ_i p_i ∇²f_i of Map at (x, u) in z = (x0, x1, u0).
Matrix<double, 3, 3> exact(const Vector<double, 2>& x, const Vector<double, 1>& u,
                           const Vector<double, 2>& p) {
  Matrix<double, 3, 3> H = Matrix<double, 3, 3>::Zero();
  H(0, 0) = -p(1) * std::sin(x(0)) * x(1);           // ∂²(sin x0 · x1)/∂x0²
  H(0, 1) = H(1, 0) = p(1) * std::cos(x(0));         // ∂²(sin x0 · x1)/∂x0∂x1
  H(1, 2) = H(2, 1) = p(0) + p(1) * std::exp(u(0));  // ∂²(x1 u0 + x1 e^{u0})/∂x1∂u0
  H(2, 2) = p(1) * (2 + x(1) * std::exp(u(0)));      // ∂²(u0² + x1 e^{u0})/∂u0²
  return H;
}

}  // namespace

TEST_CASE("dynamics_curvature matches the hand-derived weighted Hessian") {
  const Vector<double, 2> x(0.4, -1.2);
  const Vector<double, 1> u(0.3);
  const Vector<double, 2> p(1.5, -0.7);
  const Matrix<double, 3, 3> H = exact(x, u, p);
  const Matrix<double, 3, 3> by_jacobians = dynamics_curvature(Map{}, x, u, p);
  CHECK((by_jacobians - H).norm() < 1e-8 * H.norm());
  CHECK((by_jacobians - by_jacobians.transpose()).norm() == 0.0);
  const Matrix<double, 3, 3> by_differences =
      dynamics_curvature(Map{}, x, u, p, Differentiation::CentralDifference);
  CHECK((by_differences - H).norm() < 1e-5 * H.norm());
  CHECK((weighted_hessian(Map{}, x, u, p) - H).norm() < 1e-12 * H.norm());

  // Eigen expressions as arguments, and run-time sizes under the same call.
  const Matrix<double, 3, 3> from_expressions =
      dynamics_curvature(Map{}, 2 * x - x, u + Vector<double, 1>::Zero(), p.array().matrix());
  CHECK((from_expressions - by_jacobians).norm() == 0.0);
  const VectorXd xd = x, ud = u, pd = p;
  const MatrixXd dynamic = dynamics_curvature(DynamicMap{}, xd, ud, pd);
  REQUIRE(dynamic.rows() == 3);
  REQUIRE(dynamic.cols() == 3);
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
