// linearize and simulate on the cart-pole with fuzzed parameters, states, inputs and a fuzzed
// linear policy. Jacobians by AutoDiff and by central differences must agree where both are
// finite; a successful simulation must have finite states, one input fewer than states, and
// sample times k·dt; no call may hang or throw on huge horizons or tiny steps.
#include <cmath>

#include "ctrl/model/linearize.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/cartpole.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

constexpr const char* kTarget = "fuzz_model";
using State = ctrl::Vector<double, 4>;
using Input = ctrl::Vector<double, 1>;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  ctrl::models::CartPole::Params params;
  params.mp = in.scalar();
  params.mc = in.scalar();
  params.l = in.scalar();
  params.g = in.scalar();
  const ctrl::models::CartPole model(params);
  State x;
  for (int i = 0; i < 4; ++i)
    x(i) = in.scalar();
  const Input u(in.scalar());

  const auto exact = ctrl::linearize(model, x, u, ctrl::Differentiation::AutoDiff);
  const auto approx = ctrl::linearize(model, x, u, ctrl::Differentiation::CentralDifference);
  const double scale = 1.0 + exact.A.cwiseAbs().maxCoeff() + exact.B.cwiseAbs().maxCoeff();
  // Central differences are accurate to about ε^(2/3) times the third derivative's scale: only a
  // gross disagreement on a well-scaled point (entries and the state of moderate size) is a
  // finding.
  if (exact.A.allFinite() && approx.A.allFinite() && x.cwiseAbs().maxCoeff() < 10 && scale < 1e3 &&
      params.l > 0.1 && params.mc > 0.1 && params.mp >= 0 && params.l < 10 && params.mc < 10 &&
      params.mp < 10 && std::abs(params.g) < 100 && std::abs(u(0)) < 100) {
    const double gap = std::max((exact.A - approx.A).cwiseAbs().maxCoeff(),
                                (exact.B - approx.B).cwiseAbs().maxCoeff());
    if (gap > 1e-4 * scale)
      ctrl_fuzz::wrong_success(kTarget, "AutoDiff and central differences disagree");
    ctrl_fuzz::Stats::get().measure("linearize: |AutoDiff - central| / scale", gap / scale);
  }

  ctrl::Matrix<double, 1, 4> K;
  for (int i = 0; i < 4; ++i)
    K(i) = in.scalar();
  const double t_final = in.scalar(), dt = in.scalar();
  const int substeps = in.integer(0, 20);
  const auto policy = [&K](double, const State& s) -> Input { return -(K * s); };
  // Long simulations are the user's choice and take long by design: only short ones run, and
  // absurd ones (beyond simulate's cap on the number of samples) must fail fast.
  const double samples = t_final / dt;
  if (samples > 500 && samples <= 1e7) return 0;
  const auto run = ctrl::simulate(model, policy, x, t_final, dt, substeps);
  ctrl_fuzz::Stats::get().outcome("simulate", ctrl::to_string(run.status()));
  if (samples > 1e7 && run.ok()) ctrl_fuzz::wrong_success(kTarget, "Ok beyond the sample cap");
  if (run.ok()) {
    const auto& traj = run.value();
    if (traj.t.size() != traj.x.size() || traj.u.size() + 1 != traj.x.size())
      ctrl_fuzz::wrong_success(kTarget, "trajectory lengths disagree");
    for (std::size_t k = 0; k < traj.x.size(); ++k) {
      if (!traj.x[k].allFinite()) ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite state");
      if (traj.t[k] != static_cast<double>(k) * dt)
        ctrl_fuzz::wrong_success(kTarget, "sample times are not k * dt");
    }
    for (const auto& applied : traj.u)
      if (!applied.allFinite()) ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite input");
  }
  return 0;
}
