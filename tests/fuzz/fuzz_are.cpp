// care, dare, lqr and dlqr on run-time-sized data of up to 5 states and 3 inputs. A success must
// give a finite symmetric P with a small residual, a stabilizing gain, and a pair (A, B) that is
// stabilizable by an SVD rank test; the checks use Eigen's own decompositions, not ctrl's.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>

#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/lqr.hpp"
#include "fuzz_input.hpp"

namespace {

using Eigen::MatrixXd;

constexpr const char* kTarget = "fuzz_are";

/// True when some eigenvalue λ of A outside the stable region leaves [A − λI, B] clearly rank
/// deficient: an uncontrollable unstable mode, so no stabilizing solution exists.
bool clearly_unstabilizable(const MatrixXd& A, const MatrixXd& B, bool discrete) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::EigenSolver<MatrixXd> eig(A, false);
  if (eig.info() != Eigen::Success) return false;
  const double scale = std::max(1.0, std::max(A.cwiseAbs().maxCoeff(), B.cwiseAbs().maxCoeff()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = eig.eigenvalues()(i);
    const bool unstable = discrete ? std::abs(lambda) >= 1.0 - 1e-12 : lambda.real() >= -1e-12;
    if (!unstable) continue;
    // [A − λI, B] for λ = a + ib as the real matrix [[A − aI, bI, B, 0], [−bI, A − aI, 0, B]],
    // whose singular values are those of the complex one, each twice.
    const double a = lambda.real(), b = lambda.imag();
    const MatrixXd I = MatrixXd::Identity(n, n);
    MatrixXd pbh = MatrixXd::Zero(2 * n, 2 * (n + m));
    pbh.block(0, 0, n, n) = A - a * I;
    pbh.block(0, n, n, n) = b * I;
    pbh.block(n, 0, n, n) = -b * I;
    pbh.block(n, n, n, n) = A - a * I;
    pbh.block(0, 2 * n, n, m) = B;
    pbh.block(n, 2 * n + m, n, m) = B;
    const Eigen::JacobiSVD<MatrixXd> svd(pbh);
    if (svd.singularValues()(2 * n - 1) <= 1e-13 * scale) return true;
  }
  return false;
}

void check_solution(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd& S, const MatrixXd& P, bool discrete) {
  if (!P.allFinite()) ctrl_fuzz::wrong_success(kTarget, "P is not finite");
  const double p_scale = std::max(1e-300, P.cwiseAbs().maxCoeff());
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-8 * p_scale)
    ctrl_fuzz::wrong_success(kTarget, "P is not symmetric");
  MatrixXd K, closed, residual;
  double terms;
  if (discrete) {
    const MatrixXd gain_lhs = R + B.transpose() * P * B;
    K = gain_lhs.fullPivLu().solve(B.transpose() * P * A + S.transpose());
    residual = A.transpose() * P * A - P - (A.transpose() * P * B + S) * K + Q;
    terms = (A.transpose() * P * A).cwiseAbs().maxCoeff() + p_scale + Q.cwiseAbs().maxCoeff() +
            ((A.transpose() * P * B + S) * K).cwiseAbs().maxCoeff();
  } else {
    K = R.fullPivLu().solve(B.transpose() * P + S.transpose());
    residual = A.transpose() * P + P * A - (P * B + S) * K + Q;
    terms = 2 * (P * A).cwiseAbs().maxCoeff() + Q.cwiseAbs().maxCoeff() +
            ((P * B + S) * K).cwiseAbs().maxCoeff();
  }
  if (!K.allFinite() || !residual.allFinite())
    ctrl_fuzz::wrong_success(kTarget, "the gain or the residual is not finite");
  if (residual.cwiseAbs().maxCoeff() > 1e-6 * std::max(terms, 1e-300))
    ctrl_fuzz::wrong_success(kTarget, "the Riccati residual is large");
  closed = A - B * K;
  const Eigen::EigenSolver<MatrixXd> eig(closed, false);
  if (eig.info() == Eigen::Success) {
    const auto& poles = eig.eigenvalues();
    const bool stable =
        discrete ? poles.cwiseAbs().maxCoeff() < 1.0 : poles.real().maxCoeff() < 0.0;
    if (!stable) ctrl_fuzz::wrong_success(kTarget, "the closed loop is not stable");
  }
  if (clearly_unstabilizable(A, B, discrete))
    ctrl_fuzz::wrong_success(kTarget, "solved a pair with an uncontrollable unstable mode");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctrl_fuzz::FuzzInput in(data, size);
  const int mode = in.byte();
  const bool discrete = (mode & 1) != 0;
  const bool cross = (mode & 2) != 0;
  const bool through_lqr = (mode & 4) != 0;
  const Eigen::Index n = in.integer(1, 5), m = in.integer(1, 3);
  const MatrixXd A = in.matrix(n, n);
  const MatrixXd B = in.matrix(n, m);
  const MatrixXd Q = in.weight(n, 1e-3);
  const MatrixXd R = in.weight(m, 1.0);
  const MatrixXd S = cross ? in.matrix(n, m) : MatrixXd::Zero(n, m);

  MatrixXd P;
  bool ok = false;
  if (through_lqr) {
    const auto r = discrete ? (cross ? ctrl::dlqr(A, B, Q, R, S) : ctrl::dlqr(A, B, Q, R))
                            : (cross ? ctrl::lqr(A, B, Q, R, S) : ctrl::lqr(A, B, Q, R));
    ok = r.ok();
    if (ok) P = r.value().P;
  } else {
    const auto r = discrete ? (cross ? ctrl::dare(A, B, Q, R, S) : ctrl::dare(A, B, Q, R))
                            : (cross ? ctrl::care(A, B, Q, R, S) : ctrl::care(A, B, Q, R));
    ok = r.ok();
    if (ok) P = r.value();
  }
  if (ok) check_solution(A, B, Q, R, S, P, discrete);
  return 0;
}
