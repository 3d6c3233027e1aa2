// Pid: random parameters, parameter changes, manual mode and samples, with NaN, ±∞, huge and
// tiny values. A successful update must return a finite output inside [u_min, u_max] and, from
// the second sample on, within the rate limit of the previous output.
#include <algorithm>
#include <cmath>

#include "ctrl/pid/pid.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

constexpr const char* kTarget = "fuzz_pid";

ctrl::PidParams<double> params(ctrl_fuzz::FuzzInput& in) {
  ctrl::PidParams<double> p;
  p.kp = in.scalar();
  p.ki = in.scalar();
  p.kd = in.scalar();
  p.b = in.scalar();
  p.c = in.scalar();
  p.tf = in.scalar();
  const double lo = in.scalar(), hi = in.scalar();
  p.u_min = in.flag() ? lo : -std::numeric_limits<double>::infinity();
  p.u_max = in.flag() ? hi : std::numeric_limits<double>::infinity();
  p.rate_limit = in.flag() ? in.scalar() : std::numeric_limits<double>::infinity();
  p.anti_windup = static_cast<ctrl::AntiWindup>(in.integer(0, 2));
  p.tt = in.scalar();
  p.discretization =
      in.flag() ? ctrl::PidDiscretization::Tustin : ctrl::PidDiscretization::BackwardEuler;
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  ctrl::Pid<double> pid;
  if (!pid.set_params(params(in)).ok()) return 0;
  bool have_previous = false;
  double previous = 0;
  for (int step = 0; step < 64; ++step) {
    switch (in.integer(0, 7)) {
      case 0:
        (void)pid.set_params(params(in));
        continue;
      case 1:
        (void)pid.set_manual(in.scalar());
        continue;
      case 2:
        pid.set_automatic();
        continue;
      case 3:
        pid.reset();
        have_previous = false;
        continue;
      default:
        break;
    }
    const double r = in.scalar(), y = in.scalar(), dt = in.scalar(), ff = in.scalar();
    const auto u = pid.update(r, y, dt, ff);
    ctrl_fuzz::Stats::get().outcome("Pid::update", ctrl::to_string(u.status()));
    if (!u.ok()) continue;
    const auto& p = pid.params();
    const double value = u.value();
    if (!std::isfinite(value)) ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite output");
    if (value < p.u_min || value > p.u_max)
      ctrl_fuzz::wrong_success(kTarget, "Ok with an output outside [u_min, u_max]");
    if (have_previous && !pid.is_manual() && std::isfinite(p.rate_limit)) {
      const double step_bound = p.rate_limit * dt;
      // A limit narrower than the rate allows (after a change of u_min/u_max) wins.
      const double lo = std::max(p.u_min, previous - step_bound);
      const double hi = std::min(p.u_max, previous + step_bound);
      if (lo <= hi &&
          (value < lo - 1e-9 * (1 + std::abs(lo)) || value > hi + 1e-9 * (1 + std::abs(hi))))
        ctrl_fuzz::wrong_success(kTarget, "Ok with an output beyond the rate limit");
    }
    have_previous = true;
    previous = value;
  }
  return 0;
}
