#pragma once
// The Riccati step of eq. 3.19, the gain of eq. 3.20 and P of eq. 3.22 by iterating eq. 3.19 to
// its fixed point, for two states and one input: an independent check of any DARE solver and
// of the MPC's unconstrained plans. Compiled once in support/riccati_iteration.cpp, so that the
// tests that include this pay for none of its fixed-size product expressions.

#include <Eigen/Core>

namespace ctrl_test {

/// P_k = Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA (eq. 3.19) from P = P_{k+1}.
Eigen::Matrix2d riccati_step(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                             const Eigen::Matrix2d& Q, double R, const Eigen::Matrix2d& P);
/// K = (R + BᵀPB)⁻¹ BᵀPA (eq. 3.20).
Eigen::RowVector2d gain(const Eigen::Matrix2d& A, const Eigen::Vector2d& B, double R,
                        const Eigen::Matrix2d& P);
/// P of eq. 3.22: eq. 3.19 iterated from P = Q until a step changes P by at most 1e-14 of it.
Eigen::Matrix2d dare_by_iteration(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                                  const Eigen::Matrix2d& Q, double R);

}  // namespace ctrl_test
