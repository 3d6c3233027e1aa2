#pragma once
// The closed loops of tests/data/mpc_float_reference.txt: cvxopt's DeltaUMpc, TimeVaryingMpc and
// LinearMpc references for the float tests (format in the docstring of
// make_mpc_float_reference.py).

#include <vector>

#include "support/test_data.hpp"

namespace ctrl_test {

/// One closed-loop step of the reference.
struct MpcFloatStep {
  double u0 = 0;        ///< the applied input
  double velocity = 0;  ///< the plan's largest x₂ (δu case), smallest (time-varying) or |x₂|
  double kappa = 0;     ///< κ(H) of the step's condensed Hessian
  double row_norm = 0;  ///< the largest norm of a velocity row (δu case) or of a row of Γ
};

/// The closed loops of the file's cases.
enum class MpcFloatCase { DeltaU = 0, TimeVarying = 1, Linear = 2 };

/// The steps of one case, in order (empty when the file is missing).
inline std::vector<MpcFloatStep> read_mpc_float_reference(MpcFloatCase which) {
  std::vector<MpcFloatStep> steps;
  for (const auto& row : read_rows("mpc_float_reference.txt"))
    if (row.size() == 5 && row[0] == static_cast<double>(which))
      steps.push_back({row[1], row[2], row[3], row[4]});
  return steps;
}

}  // namespace ctrl_test
