// LinearMpc and its dense QP in single precision: a double integrator whose velocity bound is
// active over several steps, solved in float against double.
//
// What float reaches: a QP with a fixed active set moves its solution by at most about
// κ(H) ε relative to its size under relative perturbations ε of its data, κ(H) the condition
// number of the condensed Hessian H = 2(ΓᵀQ̄Γ + R̄) of eq. 3.55. With 16 roundings per entry and
// the errors of k earlier steps carried by a contracting closed loop, the applied inputs agree
// with double's to 16 (k + 1) κ(H) ε_float max(1, ‖x0‖∞); measured, they agree far better.

#include <catch2/catch.hpp>
#include <cmath>
#include <ctrl/linalg/products.hpp>
#include <ctrl/linalg/symmetric_eigenvalues.hpp>
#include <ctrl/mpc/condensing.hpp>
#include <ctrl/mpc/linear_mpc.hpp>
#include <limits>

namespace {

constexpr int N = 20;
constexpr int steps = 60;

template <typename Scalar>
using Mpc = ctrl::LinearMpc<Scalar, 2, 1, N>;

// x = (position, velocity), dt = 0.1, Q = I, R = 0.1, Qf = 10 I, |u| ≤ 1, |x_1| ≤ 5, |x_2| ≤ 1:
// from x0 = (4, 0) the unconstrained plan exceeds the velocity bound.
template <typename Scalar>
typename Mpc<Scalar>::Problem problem() {
  typename Mpc<Scalar>::Problem p;
  p.A << Scalar(1), Scalar(0.1), Scalar(0), Scalar(1);
  p.B << Scalar(0.005), Scalar(0.1);
  p.Q.setIdentity();
  p.R << Scalar(0.1);
  p.Qf = Scalar(10) * p.Q;
  p.u_min << Scalar(-1);
  p.u_max << Scalar(1);
  p.x_min << Scalar(-5), Scalar(-1);
  p.x_max << Scalar(5), Scalar(1);
  return p;
}

// κ(H) of the condensed Hessian, in double, by ctrl's own products and symmetric eigenvalues
// (which LinearMpc compiles anyway).
double hessian_condition(const Mpc<double>::Problem& p) {
  const ctrl::Prediction<double> pred =
      ctrl::predict_matrices<double>(ctrl::const_view(p.A), ctrl::const_view(p.B), N);
  Eigen::MatrixXd weighted(2 * N, N), H(N, N);  // Q̄Γ, then 2(ΓᵀQ̄Γ + R̄)
  for (int k = 0; k < N; ++k)
    ctrl::view_product<double>(ctrl::strided_view(k == N - 1 ? p.Qf : p.Q), false,
                               ctrl::strided_view(pred.gamma.middleRows(2 * k, 2)), false,
                               ctrl::writable_strided_view(weighted.middleRows(2 * k, 2)));
  ctrl::view_product<double>(ctrl::strided_view(pred.gamma), true, ctrl::strided_view(weighted),
                             false, ctrl::writable_strided_view(H), 2.0);
  H.diagonal().array() += 2 * p.R(0, 0);
  const auto lambda = ctrl::symmetric_eigenvalues(H);
  REQUIRE(lambda.ok());
  return lambda->maxCoeff() / lambda->minCoeff();
}

}  // namespace

TEST_CASE("the QP's primal tolerance is max(1e-10, 64 eps) for each scalar") {
  CHECK(ctrl::QpOptions<double>{}.primal_tolerance == 1e-10);
  CHECK(ctrl::QpOptions<float>{}.primal_tolerance == 64 * std::numeric_limits<float>::epsilon());
}

TEST_CASE("float LinearMpc with an active state bound follows the double closed loop") {
  Mpc<double> reference;
  Mpc<float> mpc;
  const auto pd = problem<double>();
  REQUIRE(reference.setup(pd).ok());
  REQUIRE(mpc.setup(problem<float>()).ok());
  const double kappa = hessian_condition(pd);
  const double eps = std::numeric_limits<float>::epsilon();
  Eigen::Vector2d x(4, 0);
  Eigen::Vector2f xf(4, 0);
  bool bound_active = false;
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    // Before the fix, a row at its bound in float looked violated forever: MaxIterations at
    // every step.
    const ctrl::Outcome out = mpc.solve(xf);
    INFO("step " << k << ": " << out.message());
    REQUIRE(out.ok());
    REQUIRE(reference.solve(x).ok());
    bound_active = bound_active || reference.plan().states.row(1).cwiseAbs().maxCoeff() >= 1 - 1e-9;
    const double u = reference.plan().u0()(0), uf = mpc.plan().u0()(0);
    const double tolerance = 16.0 * (k + 1) * kappa * eps * 4.0;  // max(1, ‖x0‖∞) = 4
    CHECK(std::abs(uf - u) <= tolerance);
    worst = std::max(worst, std::abs(uf - u) / tolerance);
    // The float plan meets the velocity bound to float's primal tolerance.
    CHECK(mpc.plan().states.row(1).cwiseAbs().maxCoeff() <=
          1 + 8 * ctrl::QpOptions<float>{}.primal_tolerance);
    x = pd.A * x + pd.B * u;
    xf = mpc.problem().A * xf + mpc.problem().B * mpc.plan().u0();
  }
  CHECK(bound_active);  // the case exercises an active state row
  INFO("κ(H) = " << kappa << ", worst |u_float − u_double| / tolerance = " << worst);
  CHECK((xf.cast<double>() - x).cwiseAbs().maxCoeff() <= 16.0 * steps * kappa * eps * 4.0);
  CHECK(x.norm() < 0.5);  // both loops settle
}
