// Ilqr and DDP on the RK4 pendulum (dt 0.05, 10 stages) with fuzzed weights, goal, holding
// input, start, guess, input bounds and regularization. A success must be reproduced by an
// independent rollout: the stored states follow the model from x0 under the stored inputs, the
// inputs respect the bounds, and the reported cost is the cost of that trajectory. After any
// failure past the input checks the stored trajectory must stay finite.
#include <algorithm>
#include <cmath>

#include "ctrl/ilqr/cost.hpp"
#include "ctrl/ilqr/ilqr.hpp"
#include "ctrl/model/discretize.hpp"
#include "ctrl/models/pendulum.hpp"
#include "fuzz_input.hpp"
#include "fuzz_stats.hpp"

namespace {

constexpr const char* kTarget = "fuzz_ilqr";
constexpr ctrl::Index kHorizon = 10;
using Solver = ctrl::Ilqr<double, 2, 1>;
using State = Solver::StateVector;
using Input = Solver::InputVector;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  const auto f = ctrl::discretize(ctrl::models::Pendulum{}, 0.05);
  const Eigen::Matrix2d Q = in.weight(2, 1e-3), Qf = in.weight(2, 1e-3);
  const Eigen::Matrix<double, 1, 1> R = in.weight(1, 1e-2);
  // Scalars are read one statement at a time: the order of evaluation of function arguments
  // is unspecified, and g++ and clang++ must decode the same problem.
  const double goal_angle = in.scalar(), goal_rate = in.scalar();
  const State goal(goal_angle, goal_rate);
  const Input hold(in.scalar());
  const double angle = in.scalar(), rate = in.scalar();
  const State x0(angle, rate);
  const ctrl::QuadraticCost<double, 2, 1> cost(Q, R, Qf, goal, hold);

  ctrl::IlqrOptions<double> options;
  options.second_order = in.flag();
  options.regularization = in.flag() ? ctrl::Regularization::State : ctrl::Regularization::Control;
  options.max_iterations = 25;
  Solver solver(kHorizon, options);
  const bool bounded = in.flag();
  Input lower = Input::Constant(-std::numeric_limits<double>::infinity());
  Input upper = Input::Constant(std::numeric_limits<double>::infinity());
  if (bounded) {
    lower(0) = in.scalar();
    upper(0) = in.scalar();
    if (!solver.set_input_bounds(lower, upper).ok()) return 0;
  }
  Solver::Inputs guess(kHorizon, Input::Constant(in.scalar()));
  const auto result = solver.solve(f, cost, x0, guess);
  ctrl_fuzz::Stats::get().outcome(bounded ? "Ilqr, bounded" : "Ilqr",
                                  ctrl::to_string(result.status()));
  if (result.status() == ctrl::Status::InvalidInput) return 0;

  double scale = 1;
  for (ctrl::Index t = 0; t <= kHorizon; ++t)
    if (!solver.x_bar(t).allFinite())
      ctrl_fuzz::wrong_success(kTarget, "a non-finite stored trajectory");
  if (!result.ok()) return 0;

  State x = x0;
  double J = 0;
  for (ctrl::Index t = 0; t < kHorizon; ++t) {
    const Input& u = solver.u_bar(t);
    if (!u.allFinite() || u(0) < lower(0) || u(0) > upper(0))
      ctrl_fuzz::wrong_success(kTarget, "Ok with an input outside its bounds");
    if ((x - solver.x_bar(t)).cwiseAbs().maxCoeff() > 1e-9 * (1 + x.cwiseAbs().maxCoeff()))
      ctrl_fuzz::wrong_success(kTarget, "the stored states do not follow the model");
    J += cost.stage(t, x, u);
    scale += std::abs(cost.stage(t, x, u));
    x = f(x, u);
  }
  J += cost.terminal(x);
  scale += std::abs(cost.terminal(x));
  if (!std::isfinite(J) || std::abs(J - result.value().cost) > 1e-9 * scale)
    ctrl_fuzz::wrong_success(kTarget, "the reported cost is not the cost of the trajectory");
  ctrl_fuzz::Stats::get().measure("Ilqr: |cost - reported| / scale",
                                  std::abs(J - result.value().cost) / scale);
  return 0;
}
