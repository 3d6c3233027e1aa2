// The time-to-stage rule shared by every time-indexed policy.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "ctrl/core/stage_index.hpp"

TEST_CASE("stage_index is floor(t/dt) clamped to the horizon", "[core]") {
  CHECK(ctrl::stage_index(0.0, 0.1, 10) == 0);
  CHECK(ctrl::stage_index(0.05, 0.1, 10) == 0);
  CHECK(ctrl::stage_index(0.15, 0.1, 10) == 1);
  CHECK(ctrl::stage_index(0.95, 0.1, 10) == 9);
  CHECK(ctrl::stage_index(-3.0, 0.1, 10) == 0);
  CHECK(ctrl::stage_index(7.0, 0.1, 10) == 9);
  CHECK(ctrl::stage_index(std::numeric_limits<double>::quiet_NaN(), 0.1, 10) == 0);
  CHECK(ctrl::stage_index(std::numeric_limits<double>::infinity(), 0.1, 10) == 9);
  CHECK(ctrl::stage_index(0.5, 0.1, 1) == 0);
}

TEST_CASE("stage_index maps t = k*dt computed in floating point to stage k", "[core]") {
  // 0.1 is not representable: k * 0.1 / 0.1 falls just below k for some k (e.g. 3 * 0.1 =
  // 0.30000000000000004 but 0.7 * 10 style roundings go the other way); every k must map to k.
  for (const double dt : {0.1, 0.01, 0.05, 1.0 / 3.0, 0.002}) {
    for (int k = 0; k < 5000; ++k) {
      const double t = static_cast<double>(k) * dt;
      REQUIRE(ctrl::stage_index(t, dt, 10000) == k);
    }
  }
  for (const float dt : {0.1f, 0.01f, 0.05f}) {
    for (int k = 0; k < 2000; ++k) {
      const float t = static_cast<float>(k) * dt;
      REQUIRE(ctrl::stage_index(t, dt, 10000) == k);
    }
  }
}

TEST_CASE("stage_index does not move a time clearly inside a stage", "[core]") {
  // Half a stage, and 1e-6 stage below a boundary, stay in their stage.
  for (int k = 1; k < 1000; ++k) {
    const double dt = 0.1;
    CHECK(ctrl::stage_index((k - 0.5) * dt, dt, 2000) == k - 1);
    CHECK(ctrl::stage_index((k - 1e-6) * dt, dt, 2000) == k - 1);
  }
}
