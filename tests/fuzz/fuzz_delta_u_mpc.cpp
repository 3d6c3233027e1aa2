// DeltaUMpc with 2 states, 1 input, 1 output and 5 stages on fuzzed problems, run for a few
// steps under every warm-start mode, from fuzzed states, last inputs and references (constant or
// one per stage). A successful step must hold a finite plan that starts at x, follows the
// model, keeps every input in its box and every increment u_k − u_{k−1} (u_{−1} the last input)
// in its box, keeps the states x_1 … x_N in their box, and reports its own cost,
// ½ Σ_{k=1}^{N} (y_k − r_k)ᵀQ_y(y_k − r_k) + ½ Σ_{k=0}^{N−1} δu_kᵀRδu_k.
#include <algorithm>
#include <cmath>

#include "ctrl/mpc/delta_u_mpc.hpp"
#include "fuzz_input.hpp"
#include "fuzz_plan_checks.hpp"

namespace {

constexpr const char* kTarget = "fuzz_delta_u_mpc";
constexpr int kStages = 5;
using Mpc = ctrl::DeltaUMpc<double, 2, 1, 1, kStages>;

void check_plan(const Mpc::Problem& p, const Mpc::StateVector& x, double u_prev,
                const Mpc::Reference& r, const Mpc::Plan& plan) {
  if (!plan.inputs.allFinite() || !plan.states.allFinite() || !std::isfinite(plan.cost))
    ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite plan");
  if ((plan.states.col(0) - x).cwiseAbs().maxCoeff() > 0)
    ctrl_fuzz::wrong_success(kTarget, "the plan does not start at the measured state");
  // The QP's variables are the increments; an input is their running sum from u_prev, so its
  // rounding scales with the largest input and increment.
  const double inputs_scale = std::max(plan.inputs.cwiseAbs().maxCoeff(), std::abs(u_prev));
  const double states_scale =
      plan.states.cwiseAbs().maxCoeff() + (p.B.cwiseAbs() * plan.inputs.cwiseAbs()).maxCoeff();
  double cost = 0, scale = 1, before = u_prev;
  for (Eigen::Index k = 0; k < kStages; ++k) {
    const auto xk = plan.states.col(k);
    const double uk = plan.inputs(0, k), du = uk - before;
    const Eigen::Vector2d next = p.A * xk + p.B * uk;
    const double model_scale =
        1 + (p.A.cwiseAbs() * xk.cwiseAbs()).maxCoeff() + p.B.cwiseAbs().maxCoeff() * std::abs(uk);
    if ((next - plan.states.col(k + 1)).cwiseAbs().maxCoeff() > 1e-8 * model_scale)
      ctrl_fuzz::wrong_success(kTarget, "the predicted states do not follow the model");
    if (ctrl_fuzz::outside(uk, p.u_min(0), p.u_max(0), inputs_scale))
      ctrl_fuzz::wrong_success(kTarget, "an input leaves its box");
    if (ctrl_fuzz::outside(du, p.du_min(0), p.du_max(0), inputs_scale))
      ctrl_fuzz::wrong_success(kTarget, "an increment leaves its box");
    const auto xn = plan.states.col(k + 1);
    for (Eigen::Index i = 0; i < 2; ++i)
      if (ctrl_fuzz::outside(xn(i), p.x_min(i), p.x_max(i), states_scale))
        ctrl_fuzz::wrong_success(kTarget, "a predicted state leaves its box");
    const double e = p.C.row(0).dot(xn) - r(0, k);
    cost += 0.5 * (p.Qy(0, 0) * e * e + p.R(0, 0) * du * du);
    scale += 0.5 * (std::abs(p.Qy(0, 0)) * e * e + std::abs(p.R(0, 0)) * du * du);
    before = uk;
  }
  ctrl_fuzz::check_reported_cost(kTarget, "DeltaUMpc: |cost - reported| / scale", cost, scale,
                                 plan.cost);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  Mpc::Problem p;
  p.A = in.matrix(2, 2);
  p.B = in.matrix(2, 1);
  p.C = in.matrix(1, 2);
  p.Qy = in.weight(1, 1e-3);
  p.R = in.weight(1, 1.0);
  constexpr double inf = std::numeric_limits<double>::infinity();
  p.u_min(0) = in.flag() ? -inf : in.scalar();
  p.u_max(0) = in.flag() ? inf : in.scalar();
  p.du_min(0) = in.flag() ? -inf : in.scalar();
  p.du_max(0) = in.flag() ? inf : in.scalar();
  for (int i = 0; i < 2; ++i) {
    p.x_min(i) = in.flag() ? -inf : in.scalar();
    p.x_max(i) = in.flag() ? inf : in.scalar();
  }
  Mpc mpc;
  if (!mpc.setup(p).ok()) return 0;
  Mpc::Reference r;
  for (int step = 0; step < 4; ++step) {
    mpc.set_start(static_cast<ctrl::MpcStart>(in.integer(0, 2)));
    const double x1 = in.scalar(), x2 = in.scalar();  // in order (argument order is unspecified)
    const Mpc::StateVector x(x1, x2);
    // The last input: the plan's first one (as the policy applies it) or a fuzzed one.
    const double u_prev = in.flag() ? mpc.plan().inputs(0, 0) : in.scalar();
    const bool per_stage = in.flag();
    if (per_stage) {
      for (Eigen::Index k = 0; k < kStages; ++k)
        r(0, k) = in.scalar();
    } else {
      r.setConstant(in.scalar());
    }
    const Mpc::InputVector u(u_prev);
    const ctrl::Outcome out =
        per_stage ? mpc.solve(x, u, r) : mpc.solve(x, u, Mpc::OutputVector(r(0, 0)));
    ctrl_fuzz::Stats::get().outcome("DeltaUMpc step", ctrl::to_string(out.status()));
    if (out.ok()) check_plan(p, x, u_prev, r, mpc.plan());
    if (!mpc.plan().inputs.allFinite() && x.allFinite() && std::isfinite(u_prev))
      ctrl_fuzz::wrong_success(kTarget, "a fall-back plan with a non-finite input");
  }
  return 0;
}
