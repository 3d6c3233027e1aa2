#pragma once
/// \file
/// The matrix products and the norm of the doubling iterations (Riccati, Lyapunov, stability
/// certificate), chosen for the small fixed sizes of control problems.

#include <Eigen/Core>

#include "ctrl/core/types.hpp"

namespace ctrl {

/// 1-norm (largest absolute column sum) of a matrix; 0 for an empty one.
template <typename Derived>
typename Derived::RealScalar norm1(const Eigen::MatrixBase<Derived>& m) {
  using Real = typename Derived::RealScalar;
  return m.size() == 0 ? Real(0) : m.cwiseAbs().colwise().sum().maxCoeff();
}

/// dst = a·b, or dst += a·b with Accumulate, without aliasing. Fixed sizes up to 16 use Eigen's
/// coefficient-based (lazy) product: at these sizes the blocked GEMM Eigen otherwise picks spends
/// most of its time packing, and the lazy product makes the doubling step about twice as fast.
/// Dynamic sizes keep the blocked product.
template <bool Accumulate = false, class Dst, class Lhs, class Rhs>
void multiply(Dst& dst, const Lhs& a, const Rhs& b) {
  constexpr int rows = Dst::RowsAtCompileTime;
  if constexpr (rows != Dynamic && rows <= 16) {
    if constexpr (Accumulate)
      dst.noalias() += a.lazyProduct(b);
    else
      dst.noalias() = a.lazyProduct(b);
  } else if constexpr (Accumulate) {
    dst.noalias() += a * b;
  } else {
    dst.noalias() = a * b;
  }
}

}  // namespace ctrl
