// Ziegler–Nichols table, and a check on the plant 1/(s+1)³ whose ultimate point is known in
// closed form: the phase −3 atan ω reaches −π at ω = √3, where |G| = 1/8, so Ku = 8 and
// Tu = 2π/√3.

#include "ctrl/pid/ziegler_nichols.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

using ctrl::Status;
using ctrl::ZieglerNicholsType;

TEST_CASE("Ziegler-Nichols table rows") {
  const double ku = 4, tu = 2;
  const auto p = ctrl::ziegler_nichols(ku, tu, ZieglerNicholsType::P);
  REQUIRE(p.ok());
  CHECK(p->kp == Approx(2.0));
  CHECK(p->ki == 0.0);
  CHECK(p->kd == 0.0);
  const auto pi = ctrl::ziegler_nichols(ku, tu, ZieglerNicholsType::PI);
  REQUIRE(pi.ok());
  CHECK(pi->kp == Approx(1.8));
  CHECK(pi->ki == Approx(1.8 / (2 / 1.2)));
  CHECK(pi->kd == 0.0);
  const auto pid = ctrl::ziegler_nichols(ku, tu, ZieglerNicholsType::PID);
  REQUIRE(pid.ok());
  CHECK(pid->kp == Approx(2.4));
  CHECK(pid->ki == Approx(2.4 / 1.0));
  CHECK(pid->kd == Approx(2.4 * 0.25));
}

TEST_CASE("Ziegler-Nichols rejects a non-positive or non-finite ultimate point") {
  CHECK(ctrl::ziegler_nichols(0.0, 1.0, ZieglerNicholsType::PID).status() == Status::InvalidInput);
  CHECK(ctrl::ziegler_nichols(1.0, -1.0, ZieglerNicholsType::PI).status() == Status::InvalidInput);
  CHECK(ctrl::ziegler_nichols(std::nan(""), 1.0, ZieglerNicholsType::P).status() ==
        Status::InvalidInput);
}

TEST_CASE("Ziegler-Nichols PID stabilizes 1/(s+1)^3 from its ultimate point") {
  const double pi = std::acos(-1.0);
  const double ku = 8, tu = 2 * pi / std::sqrt(3.0);
  // At kp = Ku the loop (s+1)³ + kp has a root on the imaginary axis at ±2πi/Tu.
  const std::complex<double> s(0, 2 * pi / tu);
  CHECK(std::abs((s + 1.0) * (s + 1.0) * (s + 1.0) + ku) < 1e-12);

  const auto p = ctrl::ziegler_nichols(ku, tu, ZieglerNicholsType::PID);
  REQUIRE(p.ok());
  // The loop with the ideal PID of eq. 3.3: s(s+1)³ + kd s² + kp s + ki = 0, i.e.
  // s⁴ + 3s³ + (3 + kd)s² + (1 + kp)s + ki. Routh–Hurwitz for a quartic with a4 = 1:
  // every coefficient positive, a3 a2 > a1, and a3 a2 a1 > a1² + a3² a0.
  const double a3 = 3, a2 = 3 + p->kd, a1 = 1 + p->kp, a0 = p->ki;
  CHECK(a0 > 0);
  CHECK(a3 * a2 > a1);
  CHECK(a3 * a2 * a1 > a1 * a1 + a3 * a3 * a0);
  // P control at kp = Ku, (s+1)³ + kp = s³ + 3s² + 3s + (1 + kp), sits exactly on the cubic's
  // Routh–Hurwitz boundary 3·3 = 1 + kp.
  CHECK(3.0 * 3.0 - (1 + ku) == Approx(0.0).margin(1e-12));
}
