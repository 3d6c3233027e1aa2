// LinearMpc with 2 states, 1 input, 5 stages and one polyhedral row per stage (and its soft
// variant) on fuzzed problems, run for a few steps from fuzzed states under every warm-start
// mode. A successful step must hold a finite plan that follows the model, respects every hard
// constraint (input box, state box, polyhedral rows, terminal set) and reports its own cost,
// ½ Σ (xᵀQx + uᵀRu) + ½ x_NᵀQf x_N.
#include <algorithm>
#include <cmath>

#include "ctrl/mpc/linear_mpc.hpp"
#include "fuzz_input.hpp"
#include "fuzz_plan_checks.hpp"

namespace {

using ctrl_fuzz::above;

constexpr const char* kTarget = "fuzz_mpc";

template <class Mpc>
void check_plan(const typename Mpc::Problem& p, const typename Mpc::StateVector& x,
                const typename Mpc::Plan& plan, bool soft) {
  if (!plan.inputs.allFinite() || !plan.states.allFinite() || !std::isfinite(plan.cost))
    ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite plan");
  if ((plan.states.col(0) - x).cwiseAbs().maxCoeff() > 0)
    ctrl_fuzz::wrong_success(kTarget, "the plan does not start at the measured state");
  double cost = 0, scale = 1;
  const double states_scale =
      plan.states.cwiseAbs().maxCoeff() + (p.B.cwiseAbs() * plan.inputs.cwiseAbs()).maxCoeff();
  // The QP's rounding scales with its largest variable (an active bound is met to ε of it).
  const double inputs_scale = plan.inputs.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < plan.inputs.cols(); ++k) {
    const auto xk = plan.states.col(k);
    const auto uk = plan.inputs.col(k);
    const Eigen::VectorXd next = p.A * xk + p.B * uk;
    const double model_scale = 1 + (p.A.cwiseAbs() * xk.cwiseAbs()).maxCoeff() +
                               (p.B.cwiseAbs() * uk.cwiseAbs()).maxCoeff();
    if ((next - plan.states.col(k + 1)).cwiseAbs().maxCoeff() > 1e-8 * model_scale)
      ctrl_fuzz::wrong_success(kTarget, "the predicted states do not follow the model");
    for (Eigen::Index i = 0; i < uk.size(); ++i)
      if (ctrl_fuzz::outside(uk(i), p.u_min(i), p.u_max(i), inputs_scale))
        ctrl_fuzz::wrong_success(kTarget, "an input leaves its box");
    const Eigen::VectorXd row = p.F * xk + p.G * uk;
    // The QP meets a row to a distance along its unit normal in the space of the inputs, where
    // the row's coefficients are F A^j B and G: the allowance grows with them (and rounding in
    // the prediction with its largest state).
    const double input_gain = 1 + p.B.cwiseAbs().maxCoeff() * (1 + p.A.cwiseAbs().maxCoeff());
    const Eigen::VectorXd row_terms =
        p.F.cwiseAbs().rowwise().sum() * (1 + states_scale + input_gain) +
        p.G.cwiseAbs().rowwise().sum() * (1 + uk.cwiseAbs().sum());
    for (Eigen::Index i = 0; i < row.size(); ++i)
      if (above(row(i), p.h(i), row_terms(i)))
        ctrl_fuzz::wrong_success(kTarget, "a polyhedral row is violated");
    const auto xn = plan.states.col(k + 1);
    if (!soft)
      for (Eigen::Index i = 0; i < xn.size(); ++i)
        if (ctrl_fuzz::outside(xn(i), p.x_min(i), p.x_max(i), states_scale))
          ctrl_fuzz::wrong_success(kTarget, "a predicted state leaves its hard box");
    cost += 0.5 * (xk.dot(p.Q * xk) + uk.dot(p.R * uk));
    scale += 0.5 * (std::abs(xk.dot(p.Q * xk)) + std::abs(uk.dot(p.R * uk)));
  }
  const Eigen::Vector2d xN = plan.states.col(plan.states.cols() - 1);
  ctrl_fuzz::check_terminal(kTarget, xN, p.terminal_radius, states_scale, p.Qf, cost, scale);
  ctrl_fuzz::check_reported_cost(kTarget, "LinearMpc: |cost - reported| / scale", cost, scale,
                                 plan.cost);
}

template <bool Soft>
void run(ctrl_fuzz::FuzzInput& in) {
  using Mpc = ctrl::LinearMpc<double, 2, 1, 5, 1, Soft>;
  typename Mpc::Problem p;
  p.A = in.matrix(2, 2);
  p.B = in.matrix(2, 1);
  p.Q = in.weight(2, 1e-3);
  p.R = in.weight(1, 1.0);
  p.Qf = in.weight(2, 1e-3);
  constexpr double inf = std::numeric_limits<double>::infinity();
  p.u_min(0) = in.flag() ? -inf : in.scalar();
  p.u_max(0) = in.flag() ? inf : in.scalar();
  for (int i = 0; i < 2; ++i) {
    p.x_min(i) = in.flag() ? -inf : in.scalar();
    p.x_max(i) = in.flag() ? inf : in.scalar();
  }
  if (in.flag()) {
    p.F = in.matrix(1, 2);
    p.G = in.matrix(1, 1);
    p.h(0) = in.scalar();
  }
  p.terminal_radius = in.flag() ? inf : in.scalar();
  Mpc mpc;
  if (!mpc.setup(p).ok()) return;
  for (int step = 0; step < 4; ++step) {
    mpc.set_start(static_cast<ctrl::MpcStart>(in.integer(0, 2)));
    const double x1 = in.scalar(), x2 = in.scalar();  // in order (argument order is unspecified)
    const typename Mpc::StateVector x(x1, x2);
    const ctrl::Outcome out = mpc.solve(x);
    ctrl_fuzz::Stats::get().outcome(Soft ? "soft LinearMpc step" : "LinearMpc step",
                                    ctrl::to_string(out.status()));
    if (out.ok()) check_plan<Mpc>(p, x, mpc.plan(), Soft);
    if (!mpc.plan().inputs.allFinite() && x.allFinite())
      ctrl_fuzz::wrong_success(kTarget, "a fall-back plan with a non-finite input");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  if (in.flag())
    run<true>(in);
  else
    run<false>(in);
  return 0;
}
