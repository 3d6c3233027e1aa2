// ctrl::dare at four fixed sizes in one translation unit: each size after the first is the
// per-size cost.
#include <ctrl/lqr/are.hpp>

template <int N, int M>
double one() {
  const Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Identity();
  const Eigen::Matrix<double, N, M> B = Eigen::Matrix<double, N, M>::Ones();
  return ctrl::dare(A, B, Eigen::Matrix<double, N, N>::Identity(),
                    Eigen::Matrix<double, M, M>::Identity())
      .value()(0, 0);
}

double probe() {
  return one<2, 1>() + one<4, 1>() + one<6, 2>() + one<8, 2>();
}
