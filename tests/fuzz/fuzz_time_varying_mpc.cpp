// TimeVaryingMpc with 2 states, 1 input and 4 stages on fuzzed bounds and stages (A_k, B_k, c_k,
// Q_k, R_k and references per stage), run for a few steps under every warm start, with stages
// shifted or rewritten between steps. A successful step must hold a finite plan that starts at
// x, follows x_{k+1} = A_k x_k + B_k u_k + c_k, keeps the inputs and the states x_1 … x_N in
// their boxes and x_N in the terminal set, and reports its own cost,
// ½ Σ_{k<N} (δx_kᵀQ_kδx_k + δu_kᵀR_kδu_k) + ½ δx_NᵀQf δx_N.
#include <algorithm>
#include <cmath>

#include "ctrl/mpc/time_varying_mpc.hpp"
#include "fuzz_input.hpp"
#include "fuzz_plan_checks.hpp"

namespace {

constexpr const char* kTarget = "fuzz_time_varying_mpc";
constexpr int kStages = 4;
using Mpc = ctrl::TimeVaryingMpc<double, 2, 1, kStages>;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using Scalar1 = Eigen::Matrix<double, 1, 1>;

/// The stages as the test keeps them, to check a plan against.
struct Stage {
  Matrix2d A = Matrix2d::Identity(), Q = Matrix2d::Identity();
  Vector2d B = Vector2d::Zero(), c = Vector2d::Zero(), x_ref = Vector2d::Zero();
  double R = 1, u_ref = 0;
};

struct Horizon {
  Stage stage[kStages];
  Matrix2d Qf = Matrix2d::Identity();
  Vector2d x_ref_N = Vector2d::Zero();
};

void check_plan(const Mpc::Problem& p, const Horizon& h, const Vector2d& x, const Mpc::Plan& plan) {
  if (!plan.inputs.allFinite() || !plan.states.allFinite() || !std::isfinite(plan.cost))
    ctrl_fuzz::wrong_success(kTarget, "Ok with a non-finite plan");
  if ((plan.states.col(0) - x).cwiseAbs().maxCoeff() > 0)
    ctrl_fuzz::wrong_success(kTarget, "the plan does not start at the measured state");
  const double inputs_scale = plan.inputs.cwiseAbs().maxCoeff();
  double states_scale = plan.states.cwiseAbs().maxCoeff();
  for (int k = 0; k < kStages; ++k)
    states_scale = std::max(states_scale, (h.stage[k].B.cwiseAbs() * std::abs(plan.inputs(0, k)) +
                                           h.stage[k].c.cwiseAbs())
                                              .maxCoeff());
  double cost = 0, scale = 1;
  for (int k = 0; k < kStages; ++k) {
    const Stage& s = h.stage[k];
    const Vector2d xk = plan.states.col(k);
    const double uk = plan.inputs(0, k);
    const Vector2d next = s.A * xk + s.B * uk + s.c;
    const double model_scale = 1 + (s.A.cwiseAbs() * xk.cwiseAbs()).maxCoeff() +
                               s.B.cwiseAbs().maxCoeff() * std::abs(uk) + s.c.cwiseAbs().maxCoeff();
    if ((next - plan.states.col(k + 1)).cwiseAbs().maxCoeff() > 1e-8 * model_scale)
      ctrl_fuzz::wrong_success(kTarget, "the predicted states do not follow the stages");
    if (ctrl_fuzz::outside(uk, p.u_min(0), p.u_max(0), inputs_scale))
      ctrl_fuzz::wrong_success(kTarget, "an input leaves its box");
    const Vector2d xn = plan.states.col(k + 1);
    for (int i = 0; i < 2; ++i)
      if (ctrl_fuzz::outside(xn(i), p.x_min(i), p.x_max(i), states_scale))
        ctrl_fuzz::wrong_success(kTarget, "a predicted state leaves its box");
    const Vector2d dx = xk - s.x_ref;
    const double du = uk - s.u_ref;
    cost += 0.5 * (dx.dot(s.Q * dx) + s.R * du * du);
    scale += 0.5 * (std::abs(dx.dot(s.Q * dx)) + std::abs(s.R) * du * du);
  }
  const Vector2d dN = plan.states.col(kStages) - h.x_ref_N;
  ctrl_fuzz::check_terminal(kTarget, dN, p.terminal_radius, states_scale, h.Qf, cost, scale);
  ctrl_fuzz::check_reported_cost(kTarget, "TimeVaryingMpc: |cost - reported| / scale", cost, scale,
                                 plan.cost);
}

/// Stage k from the input (weights raw, MᵀM, MᵀM + cI or diagonal; the 1 × 1 weight R from a
/// scalar). Stored only when the controller accepts it, as the controller does.
void set_stage(ctrl_fuzz::FuzzInput& in, Mpc& mpc, Horizon& h, int k) {
  Stage s;
  s.A = in.matrix(2, 2);
  s.B = in.matrix(2, 1);
  s.c = in.matrix(2, 1);
  s.Q = in.weight(2, 1e-3);
  s.R = in.weight(1, 1.0)(0, 0);
  s.x_ref = in.matrix(2, 1);
  s.u_ref = in.scalar();
  if (mpc.set_stage(k, s.A, s.B, s.c, s.Q, Scalar1(s.R), s.x_ref, Scalar1(s.u_ref)).ok())
    h.stage[k] = s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  Mpc::Problem p;
  constexpr double inf = std::numeric_limits<double>::infinity();
  p.u_min(0) = in.flag() ? -inf : in.scalar();
  p.u_max(0) = in.flag() ? inf : in.scalar();
  for (int i = 0; i < 2; ++i) {
    p.x_min(i) = in.flag() ? -inf : in.scalar();
    p.x_max(i) = in.flag() ? inf : in.scalar();
  }
  p.terminal_radius = in.flag() ? inf : in.scalar();
  Mpc mpc;
  if (!mpc.setup(p).ok()) return 0;
  Horizon h;
  for (int k = 0; k < kStages; ++k)
    set_stage(in, mpc, h, k);
  {
    const Matrix2d Qf = in.weight(2, 1e-3);
    const Vector2d x_ref = in.matrix(2, 1);
    if (mpc.set_terminal(Qf, x_ref).ok()) h.Qf = Qf, h.x_ref_N = x_ref;
  }
  for (int step = 0; step < 3; ++step) {
    mpc.set_start(static_cast<ctrl::MpcStart>(in.integer(0, 2)));
    const double x1 = in.scalar(), x2 = in.scalar();  // in order (argument order is unspecified)
    const Vector2d x(x1, x2);
    const ctrl::Outcome out = mpc.solve(x);
    ctrl_fuzz::Stats::get().outcome("TimeVaryingMpc step", ctrl::to_string(out.status()));
    if (out.ok()) check_plan(p, h, x, mpc.plan());
    if (!mpc.plan().inputs.allFinite())
      ctrl_fuzz::wrong_success(kTarget, "a fall-back plan with a non-finite input");
    // The next step's horizon: shifted with a new last stage, or the last stage rewritten.
    if (in.flag()) {
      mpc.shift_stages();
      for (int k = 0; k + 1 < kStages; ++k)
        h.stage[k] = h.stage[k + 1];
      h.stage[kStages - 1].x_ref = h.x_ref_N;  // the references move too; x_ref,N stays
    }
    set_stage(in, mpc, h, kStages - 1);
  }
  return 0;
}
