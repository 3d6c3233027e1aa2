// Polynomial flat-output trajectories against closed forms: the cubic Hermite interpolant and
// the quintic rest-to-rest polynomial.

#include "ctrl/flatness/polynomial.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

using ctrl::FlatBoundaryCondition;
using ctrl::Status;
using V2 = ctrl::Vector<double, 2>;
using BC2 = FlatBoundaryCondition<double, 2>;

TEST_CASE("cubic from z and z-dot at both ends equals the Hermite interpolant") {
  // Exercise 5's flat-output conditions: (x, y) = (0, 0) → (5, 5), (ẋ, ẏ) = (0, −0.5) at both
  // ends, tf = 25.
  const double T = 25;
  const V2 p0(0, 0), p1(5, 5), m0(0, -0.5), m1(0, -0.5);
  const std::array<BC2, 4> bc{{{0.0, 0, p0}, {T, 0, p1}, {0.0, 1, m0}, {T, 1, m1}}};
  const auto fit = ctrl::fit_polynomial<4>(bc);
  REQUIRE(fit.ok());
  for (double t = 0; t <= T; t += 0.37) {
    const double s = t / T;
    // Hermite basis and its first two derivatives in s.
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
    const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
    const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1;
    const double d01 = -6 * s * s + 6 * s, d11 = 3 * s * s - 2 * s;
    const double dd00 = 12 * s - 6, dd10 = 6 * s - 4, dd01 = -12 * s + 6, dd11 = 6 * s - 2;
    const V2 z = h00 * p0 + h10 * T * m0 + h01 * p1 + h11 * T * m1;
    const V2 zd = (d00 * p0 + d10 * T * m0 + d01 * p1 + d11 * T * m1) / T;
    const V2 zdd = (dd00 * p0 + dd10 * T * m0 + dd01 * p1 + dd11 * T * m1) / (T * T);
    const V2 zddd = (12 * p0 + 6 * T * m0 - 12 * p1 + 6 * T * m1) / (T * T * T);
    CHECK((fit->value(t) - z).norm() < 1e-12);
    CHECK((fit->derivative(t, 1) - zd).norm() < 1e-13);
    CHECK((fit->derivative(t, 2) - zdd).norm() < 1e-14);
    CHECK((fit->derivative(t, 3) - zddd).norm() < 1e-15);
    CHECK(fit->derivative(t, 4).norm() == 0.0);
    const auto d = fit->derivatives<3>(t);
    CHECK((d.col(0) - z).norm() < 1e-12);
    CHECK((d.col(2) - zdd).norm() < 1e-14);
  }
}

TEST_CASE("quintic rest-to-rest: z0 + (z1 − z0)(10s³ − 15s⁴ + 6s⁵)") {
  using BC1 = FlatBoundaryCondition<double, 1>;
  using V1 = ctrl::Vector<double, 1>;
  const double t0 = 2, t1 = 7, z0 = -1, z1 = 3;
  const std::array<BC1, 6> bc{{{t0, 0, V1(z0)},
                               {t0, 1, V1(0)},
                               {t0, 2, V1(0)},
                               {t1, 0, V1(z1)},
                               {t1, 1, V1(0)},
                               {t1, 2, V1(0)}}};
  const auto fit = ctrl::fit_polynomial<6>(bc);
  REQUIRE(fit.ok());
  const double T = t1 - t0;
  for (double t = t0; t <= t1; t += 0.1) {
    const double s = (t - t0) / T;
    const double z = z0 + (z1 - z0) * (10 * s * s * s - 15 * s * s * s * s + 6 * std::pow(s, 5));
    const double zd = (z1 - z0) * (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) / T;
    const double zdd = (z1 - z0) * (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
    CHECK(fit->value(t)(0) == Approx(z).margin(1e-11));
    CHECK(fit->derivative(t, 1)(0) == Approx(zd).margin(1e-11));
    CHECK(fit->derivative(t, 2)(0) == Approx(zdd).margin(1e-11));
  }

  SECTION("a dynamic number of coefficients gives the same polynomial") {
    const std::vector<BC1> dyn(bc.begin(), bc.end());
    const auto fd = ctrl::fit_polynomial<ctrl::Dynamic>(dyn);
    REQUIRE(fd.ok());
    REQUIRE(fd->coefficients().rows() == 6);
    CHECK((fd->coefficients() - fit->coefficients()).norm() < 1e-12 * fit->coefficients().norm());
  }
}

TEST_CASE("boundary conditions that do not determine the coefficients give a status") {
  const V2 a(0, 0), b(1, 2);
  SECTION("a repeated condition") {
    const std::array<BC2, 4> bc{{{0.0, 0, a}, {0.0, 0, a}, {1.0, 0, b}, {1.0, 1, b}}};
    CHECK(ctrl::fit_polynomial<4>(bc).status() == Status::InvalidInput);
  }
  SECTION("a derivative order the degree cannot meet") {
    const std::array<BC2, 4> bc{{{0.0, 0, a}, {0.0, 4, a}, {1.0, 0, b}, {1.0, 1, b}}};
    CHECK(ctrl::fit_polynomial<4>(bc).status() == Status::InvalidInput);
  }
  SECTION("ż(0) = ż(1) = 0 and z̈ at both ends cannot fix the position of a cubic") {
    const std::array<BC2, 4> bc{{{0.0, 1, a}, {1.0, 1, a}, {0.0, 2, a}, {1.0, 2, a}}};
    CHECK(ctrl::fit_polynomial<4>(bc).status() == Status::InvalidInput);
  }
  SECTION("wrong number of conditions, negative order, non-finite data") {
    const std::array<BC2, 3> three{{{0.0, 0, a}, {1.0, 0, b}, {0.0, 1, a}}};
    CHECK(ctrl::fit_polynomial<4>(three).status() == Status::InvalidInput);
    CHECK(ctrl::fit_polynomial<ctrl::Dynamic>(std::vector<BC2>{}).status() == Status::InvalidInput);
    const std::array<BC2, 2> neg{{{0.0, 0, a}, {1.0, -1, b}}};
    CHECK(ctrl::fit_polynomial<2>(neg).status() == Status::InvalidInput);
    const std::array<BC2, 2> nan{{{0.0, 0, a}, {std::nan(""), 0, b}}};
    CHECK(ctrl::fit_polynomial<2>(nan).status() == Status::InvalidInput);
    const std::array<BC2, 2> inf{{{0.0, 0, a}, {1.0, 0, V2(HUGE_VAL, 0)}}};
    CHECK(ctrl::fit_polynomial<2>(inf).status() == Status::InvalidInput);
  }
}
