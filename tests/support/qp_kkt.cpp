#include "support/qp_kkt.hpp"

#include <cmath>

namespace ctrl_test {

namespace {

// Adds the residuals of one block of constraints lo ≤ v ≤ hi with multipliers mult.
void add_block(KktResiduals& r, const Eigen::VectorXd& v, const Eigen::VectorXd& lo,
               const Eigen::VectorXd& hi, const Eigen::VectorXd& mult, double mult_scale) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double low_miss = std::isfinite(lo(i)) ? (lo(i) - v(i)) / (1 + std::abs(lo(i))) : 0.0;
    const double high_miss = std::isfinite(hi(i)) ? (v(i) - hi(i)) / (1 + std::abs(hi(i))) : 0.0;
    r.primal = std::max({r.primal, low_miss, high_miss});
    const double m = mult(i) / (1 + mult_scale);
    if (m > 0) {
      const double gap =
          std::isfinite(hi(i)) ? std::abs(hi(i) - v(i)) / (1 + std::abs(hi(i))) : 1.0;
      r.complementarity = std::max(r.complementarity, m * gap);
      if (!std::isfinite(hi(i))) r.dual_sign = std::max(r.dual_sign, m);
    } else if (m < 0) {
      const double gap =
          std::isfinite(lo(i)) ? std::abs(v(i) - lo(i)) / (1 + std::abs(lo(i))) : 1.0;
      r.complementarity = std::max(r.complementarity, -m * gap);
      if (!std::isfinite(lo(i))) r.dual_sign = std::max(r.dual_sign, -m);
    }
  }
}

}  // namespace

KktResiduals kkt_residuals(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                           const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                           const Eigen::VectorXd& u, const Eigen::VectorXd& zl,
                           const Eigen::VectorXd& zu, const Eigen::VectorXd& z,
                           const Eigen::VectorXd& y, const Eigen::VectorXd& w) {
  KktResiduals r;
  const Eigen::VectorXd hz = H * z, cty = C.transpose() * y;
  const double scale = 1 + hz.lpNorm<Eigen::Infinity>() + g.lpNorm<Eigen::Infinity>() +
                       (y.size() ? cty.lpNorm<Eigen::Infinity>() : 0.0) +
                       w.lpNorm<Eigen::Infinity>();
  r.stationarity = (hz + g + cty + w).lpNorm<Eigen::Infinity>() / scale;
  const double mult_scale =
      std::max(y.size() ? y.lpNorm<Eigen::Infinity>() : 0.0, w.lpNorm<Eigen::Infinity>());
  add_block(r, C * z, l, u, y, mult_scale);
  add_block(r, z, zl, zu, w, mult_scale);
  return r;
}

std::pair<double, double> farkas(const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                                 const Eigen::VectorXd& u, const Eigen::VectorXd& zl,
                                 const Eigen::VectorXd& zu, const Eigen::VectorXd& y,
                                 const Eigen::VectorXd& w) {
  const double size =
      std::max(y.size() ? y.lpNorm<Eigen::Infinity>() : 0.0, w.lpNorm<Eigen::Infinity>());
  const Eigen::VectorXd combo = C.transpose() * y + w;
  double sigma = 0;
  auto support = [&](double lo, double hi, double m) {
    if (m > 0) sigma += hi * m;  // hi = +inf with m > 0 makes sigma +inf: no certificate
    if (m < 0) sigma += lo * m;
  };
  for (Eigen::Index i = 0; i < y.size(); ++i)
    support(l(i), u(i), y(i));
  for (Eigen::Index j = 0; j < w.size(); ++j)
    support(zl(j), zu(j), w(j));
  return {combo.lpNorm<Eigen::Infinity>() / size, sigma / size};
}

}  // namespace ctrl_test
