// Model functions in single precision: linearize (AutoDiff and central differences) of the
// cart-pole against its closed-form Jacobian, the exact zero-order hold of a linear pair against
// its closed form, and simulate's closed loop of the pendulum against the same loop in double.
// Every reference is evaluated in double at the float-rounded data.
//
// What float reaches (measured; each bound is stated where it is checked):
// - AutoDiff runs the model's own arithmetic on derivative vectors, a few dozen roundings per
//   entry: within 1.7e-7 relative of the closed form at 50 random points (bound 32 ε_float).
// - Central differences in float step by h = ε_float^{1/3} max(1, |z|), so truncation (h²) and
//   rounding (ε/h) both are about ε_float^{2/3} ≈ 2.4e-5: within 8.4e-5 relative (bound
//   16 ε_float^{2/3} = 3.9e-4). A step taken from double's epsilon would leave rounding errors
//   of order 1e-2.
// - The Padé exponential in float: within 1.7e-7 relative of the closed form over 0 to 3
//   squarings (bound 16 ε_float (1 + ‖M‖₁), M the scaled augmented matrix).
// - 100 closed-loop samples of 10 RK4 steps each: the float trajectory stays within 3.4e-7 of
//   double's (max|x| = 1), at most 1.3e-2 of the bound of 4 ε_float per RK4 step so far.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ctrl/model/discretize.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/cartpole.hpp"
#include "ctrl/models/pendulum.hpp"

namespace {

constexpr double eps = std::numeric_limits<float>::epsilon();

using V4 = ctrl::Vector<float, 4>;
using V1 = ctrl::Vector<float, 1>;

// ∂f/∂(x, u) of the cart-pole (ctrl/models/cartpole.hpp) in closed form, in double: with
// s = sin θ, c = cos θ, w = θ̇ and D = mc + mp s²,
//   ẍ = N₂ / D,       N₂ = mp s (l w² + g c) + u,
//   θ̈ = −N₃ / (l D),  N₃ = (mc + mp) g s + mp l w² s c + u c.
// Columns 0–3 are A, column 4 is B.
Eigen::Matrix<double, 4, 5> cartpole_jacobian(const ctrl::models::CartPole::Params& p,
                                              const Eigen::Vector4d& x, double u) {
  const double s = std::sin(x(1)), c = std::cos(x(1)), w = x(3);
  const double D = p.mc + p.mp * s * s, dD = 2 * p.mp * s * c;
  const double N2 = p.mp * s * (p.l * w * w + p.g * c) + u;
  const double dN2 = p.mp * (c * p.l * w * w + p.g * (c * c - s * s));
  const double N3 = (p.mc + p.mp) * p.g * s + p.mp * p.l * w * w * s * c + u * c;
  const double dN3 = (p.mc + p.mp) * p.g * c + p.mp * p.l * w * w * (c * c - s * s) - u * s;
  Eigen::Matrix<double, 4, 5> J = Eigen::Matrix<double, 4, 5>::Zero();
  J(0, 2) = 1;
  J(1, 3) = 1;
  J(2, 1) = (dN2 * D - N2 * dD) / (D * D);
  J(2, 3) = 2 * p.mp * s * p.l * w / D;
  J(2, 4) = 1 / D;
  J(3, 1) = -(dN3 * D - N3 * dD) / (p.l * D * D);
  J(3, 3) = -2 * p.mp * w * s * c / D;
  J(3, 4) = -c / (p.l * D);
  return J;
}

// The largest entry of |J_float − J| relative to max(1, max|J|).
double relative_gap(const ctrl::LinearModel<float, 4, 1>& lin,
                    const Eigen::Matrix<double, 4, 5>& J) {
  Eigen::Matrix<double, 4, 5> got;
  got << lin.A.cast<double>(), lin.B.cast<double>();
  return (got - J).cwiseAbs().maxCoeff() / std::max(1.0, J.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("float linearize of the cart-pole against its closed-form Jacobian", "[model][float]") {
  const ctrl::models::CartPole cartpole;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uniform(-2.0f, 2.0f);
  double worst_ad = 0, worst_cd = 0;
  for (int trial = 0; trial < 50; ++trial) {
    V4 x;
    for (int i = 0; i < 4; ++i)
      x(i) = uniform(rng);
    const V1 u(uniform(rng));
    // The closed form at the float point, with the float-rounded parameters the float model
    // uses (T(params.mp) and so on).
    ctrl::models::CartPole::Params p;
    p.mp = float(p.mp), p.mc = float(p.mc), p.l = float(p.l), p.g = float(p.g);
    const Eigen::Matrix<double, 4, 5> J = cartpole_jacobian(p, x.cast<double>(), u(0));
    // AutoDiff: the chain rule through each operation, a few dozen roundings per entry.
    const double ad = relative_gap(ctrl::linearize(cartpole, x, u), J);
    CHECK(ad <= 32 * eps);
    worst_ad = std::max(worst_ad, ad);
    // Central differences with h = ε^{1/3} max(1, |z|): truncation h² |f'''| / 6 and rounding
    // ε |f| / h, both ε^{2/3} times the model's scale (|f|, |f'''| of order max(1, |J|) here).
    const double cd =
        relative_gap(ctrl::linearize(cartpole, x, u, ctrl::Differentiation::CentralDifference), J);
    CHECK(cd <= 16 * std::cbrt(eps * eps));
    worst_cd = std::max(worst_cd, cd);
  }
  INFO("worst relative gap: AutoDiff " << worst_ad << ", central differences " << worst_cd);
  CHECK(worst_cd > 0);
}

TEST_CASE("float zero-order hold against the closed form of a triangular pair", "[model][float]") {
  // A = [[a, 1], [0, b]], B = (0, 1): e^{At} = [[e^{at}, (e^{at} − e^{bt}) / (a − b)], [0, e^{bt}]]
  // and B_d = ∫₀^dt e^{As} ds B = ((E_a − E_b) / (a − b), E_b) with E_λ = (e^{λ dt} − 1) / λ.
  const float a = -1.0f, b = -3.0f;
  ctrl::Matrix<float, 2, 2> A;
  A << a, 1, 0, b;
  const ctrl::Matrix<float, 2, 1> B(0, 1);
  double worst = 0;
  for (const float dt : {0.05f, 0.5f, 2.0f, 6.0f}) {  // ‖M‖₁ = 4 dt: 0 to 3 squarings
    const auto zoh = ctrl::discretize_zoh(A, B, dt);
    REQUIRE(zoh.ok());
    const double ea = std::exp(double(a) * dt), eb = std::exp(double(b) * dt);
    const double Ea = (ea - 1) / a, Eb = (eb - 1) / b;
    Eigen::Matrix<double, 2, 3> exact;
    exact << ea, (ea - eb) / (a - b), (Ea - Eb) / (a - b), 0, eb, Eb;
    Eigen::Matrix<double, 2, 3> got;
    got << zoh->A.cast<double>(), zoh->B.cast<double>();
    // Higham's Padé degree and scaling keep the backward error at ε; squaring and the condition
    // of the exponential (about ‖M‖₁ here) carry it forward.
    const double gap = (got - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
    INFO("dt " << dt << ": relative gap " << gap);
    CHECK(gap <= 16 * eps * (1 + 4.0 * dt));
    worst = std::max(worst, gap);
  }
  INFO("worst relative gap " << worst);
  CHECK(worst > 0);
  CHECK(ctrl::discretize_zoh(A, B, 0.0f).status() == ctrl::Status::InvalidInput);
}

TEST_CASE("a float closed loop under simulate follows the double one", "[model][float]") {
  // The pendulum about upright under u = −(20 θ + 6 θ̇), from θ = 1 rad: nonlinear, contracting.
  const ctrl::models::Pendulum pendulum;
  const auto policy = [](auto, const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return ctrl::Vector<T, 1>(-(T(20) * x(0) + T(6) * x(1)));
  };
  const int substeps = 10;
  const auto sd =
      ctrl::simulate(pendulum, policy, ctrl::Vector<double, 2>(1.0, 0.0), 5.0, 0.05, substeps);
  const auto sf =
      ctrl::simulate(pendulum, policy, ctrl::Vector<float, 2>(1.0f, 0.0f), 5.0f, 0.05f, substeps);
  REQUIRE(sd.ok());
  REQUIRE(sf.ok());
  REQUIRE(sf->x.size() == sd->x.size());
  REQUIRE(sf->x.size() == 101);
  // Each RK4 step rounds its result a few times (bound 4 ε per step relative to max|x| = 1,
  // the float parameters g/l and m l² included); the contracting loop does not amplify the
  // errors, so they at most add up over the k · substeps steps so far.
  double worst = 0, largest = 0;
  for (std::size_t k = 0; k < sd->x.size(); ++k) {
    const double drift = (sf->x[k].cast<double>() - sd->x[k]).cwiseAbs().maxCoeff();
    const double bound = 4.0 * eps * double(k * substeps + 1);
    CHECK(drift <= bound);
    CHECK(std::abs(double(sf->t[k]) - sd->t[k]) <= 2 * eps * sd->t[k]);
    worst = std::max(worst, drift / bound);
    largest = std::max(largest, drift);
  }
  INFO("largest drift " << largest << ", worst drift / bound " << worst);
  CHECK(largest > 0);
  CHECK(sd->x.back().cwiseAbs().maxCoeff() < 1e-3);  // the loop settles
}
