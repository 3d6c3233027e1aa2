// Algorithm 3.2.1: infinite-horizon LQR of the double integrator ẍ = u with Q = I, R = 1, whose
// closed form is P = [[√3, 1], [1, √3]], K = [1, √3]. Prints care's P, K = R⁻¹BᵀP (eq. 3.12) and
// the eigenvalues of A − BK; then solves the finite-horizon problem (eqs. 3.15–3.16, Qf = 0, tf =
// 10) by the differential Riccati equation, shows K(t) approaching K as t moves away from tf, and
// simulates both policies from x0 = (1, 0). Writes double_integrator_lqr.csv and prints its path.

#include <Eigen/LU>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>

#include "ctrl/linalg/eigenvalues.hpp"
#include "ctrl/lqr/are.hpp"
#include "ctrl/lqr/finite_horizon.hpp"
#include "ctrl/model/simulate.hpp"
#include "ctrl/models/double_integrator.hpp"

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : ".";
  using M2 = ctrl::Matrix<double, 2, 2>;
  const M2 A = (M2() << 0.0, 1.0, 0.0, 0.0).finished();
  const ctrl::Matrix<double, 2, 1> B(0.0, 1.0);
  const M2 Q = M2::Identity();
  const ctrl::Matrix<double, 1, 1> R = ctrl::Matrix<double, 1, 1>::Identity();

  const auto care = ctrl::care(A, B, Q, R);
  if (!care.ok()) {
    std::printf("care failed: %s (%s)\n", ctrl::to_string(care.status()), care.message());
    return 1;
  }
  struct {
    M2 P;
    ctrl::Matrix<double, 1, 2> K;
    Eigen::Matrix<std::complex<double>, 2, 1> eigenvalues;
  } s;
  s.P = care.value();
  s.K = R.inverse() * B.transpose() * s.P;  // eq. 3.12
  s.eigenvalues = ctrl::eigenvalues(M2(A - B * s.K)).value();
  const double r3 = std::sqrt(3.0);
  const M2 P_closed = (M2() << r3, 1.0, 1.0, r3).finished();
  const ctrl::Matrix<double, 1, 2> K_closed(1.0, r3);
  std::printf("care: P = [[%.12f, %.12f], [%.12f, %.12f]]\n", s.P(0, 0), s.P(0, 1), s.P(1, 0),
              s.P(1, 1));
  std::printf("      K = [%.12f, %.12f]   (u = -Kx)\n", s.K(0, 0), s.K(0, 1));
  std::printf(
      "closed form P = [[sqrt3, 1], [1, sqrt3]], K = [1, sqrt3]: max error P %.1e, K %.1e\n",
      (s.P - P_closed).cwiseAbs().maxCoeff(), (s.K - K_closed).cwiseAbs().maxCoeff());
  std::printf(
      "closed-loop eigenvalues of A - BK: %.6f%+.6fi, %.6f%+.6fi (closed form "
      "(-sqrt3 ± i)/2)\n",
      s.eigenvalues(0).real(), s.eigenvalues(0).imag(), s.eigenvalues(1).real(),
      s.eigenvalues(1).imag());

  const double tf = 10.0;
  const auto dre = ctrl::continuous_finite_horizon_lqr(A, B, Q, R, M2::Zero(), tf, 2000);
  if (!dre.ok()) {
    std::printf("DRE failed: %s\n", dre.message());
    return 1;
  }
  std::printf(
      "finite horizon tf = %.0f, Qf = 0: |K(0) - K| = %.1e, K(tf - 1) = [%.4f, %.4f], "
      "K(tf) = [%.1f, %.1f]\n",
      tf, (dre->K(0.0) - s.K).cwiseAbs().maxCoeff(), dre->K(tf - 1)(0, 0), dre->K(tf - 1)(0, 1),
      dre->K(tf)(0, 0), dre->K(tf)(0, 1));

  const ctrl::models::DoubleIntegrator plant;
  const ctrl::Vector<double, 2> x0(1.0, 0.0);
  const double dt = 0.01;
  const auto infinite = ctrl::simulate(
      plant, [&](double, const ctrl::Vector<double, 2>& x) { return (-s.K * x).eval(); }, x0, tf,
      dt, 10);
  const auto finite = ctrl::simulate(plant, dre.value(), x0, tf, dt, 10);
  if (!infinite.ok() || !finite.ok()) {
    std::printf("simulation failed\n");
    return 1;
  }
  const std::string csv_path = out_dir + "/double_integrator_lqr.csv";
  std::ofstream csv(csv_path);
  csv << "t,x_inf,v_inf,u_inf,x_fin,v_fin,u_fin,k1_fin,k2_fin,k1_inf,k2_inf\n";
  const auto& a = infinite.value();
  const auto& b = finite.value();
  for (std::size_t k = 0; k < a.u.size(); ++k) {
    const auto Kt = dre->K(a.t[k]);
    csv << a.t[k] << ',' << a.x[k](0) << ',' << a.x[k](1) << ',' << a.u[k](0) << ',' << b.x[k](0)
        << ',' << b.x[k](1) << ',' << b.u[k](0) << ',' << Kt(0, 0) << ',' << Kt(0, 1) << ','
        << s.K(0, 0) << ',' << s.K(0, 1) << '\n';
  }
  std::printf("from x0 = (1, 0): |x(%.0f)| = %.2e (infinite-horizon K), %.2e (K(t) of the DRE)\n",
              tf, a.x.back().norm(), b.x.back().norm());
  if (!csv) {
    std::printf("could not write %s\n", csv_path.c_str());
    return 1;
  }
  std::printf("wrote %s\n", csv_path.c_str());
  return 0;
}
