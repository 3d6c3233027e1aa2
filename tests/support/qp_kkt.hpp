#pragma once
// KKT residuals of min ½ zᵀHz + gᵀz s.t. l ≤ Cz ≤ u, zl ≤ z ≤ zu at (z, y, w), with the
// multiplier convention of ctrl/qp/dense_qp.hpp (Hz + g + Cᵀy + w = 0, y ≥ 0 at an upper bound,
// y ≤ 0 at a lower bound). Every residual is relative to the scale of the data. Compiled once in
// support/qp_kkt.cpp.

#include <Eigen/Core>
#include <algorithm>
#include <utility>

namespace ctrl_test {

struct KktResiduals {
  double stationarity = 0;  // ‖Hz + g + Cᵀy + w‖∞ / (1 + ‖Hz‖∞ + ‖g‖∞ + ‖Cᵀy‖∞ + ‖w‖∞)
  double primal = 0;           // largest bound violation / (1 + |bound|)
  double dual_sign = 0;        // largest multiplier of the wrong sign, relative
  double complementarity = 0;  // largest |multiplier| · distance to its bound, relative
  double worst() const { return std::max({stationarity, primal, dual_sign, complementarity}); }
};

/// The KKT residuals at (z, y, w).
KktResiduals kkt_residuals(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                           const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                           const Eigen::VectorXd& u, const Eigen::VectorXd& zl,
                           const Eigen::VectorXd& zu, const Eigen::VectorXd& z,
                           const Eigen::VectorXd& y, const Eigen::VectorXd& w);

/// Farkas check of an infeasibility certificate (y, w): returns ‖Cᵀy + w‖∞ relative to the
/// certificate's size and σ = Σ max(u_i y_i, l_i y_i) + Σ max(zu_j w_j, zl_j w_j) relative to it
/// (σ < 0 proves that no z is feasible).
std::pair<double, double> farkas(const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                                 const Eigen::VectorXd& u, const Eigen::VectorXd& zl,
                                 const Eigen::VectorXd& zu, const Eigen::VectorXd& y,
                                 const Eigen::VectorXd& w);

}  // namespace ctrl_test
