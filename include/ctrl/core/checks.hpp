#pragma once
/// \file
/// Finiteness and scale of input data, checked by every solver before it starts. (Symmetry and
/// definiteness, which are linear algebra, live in `ctrl/linalg/`.)

#include <Eigen/Core>
#include <type_traits>

namespace ctrl {

namespace detail {

/// Σ 0·x over the entries of m, in m's own scalar type (0 when all are finite, NaN otherwise);
/// for scalars, 0·x. A stored matrix is read through its data, so that the check costs little
/// to compile for each of the many matrix types a solver checks: up to 16 entries known at
/// compile time by a loop with four running sums, more (or a run-time size) by Eigen's
/// vectorized reduction of the data as one run-time-sized vector, compiled once per scalar
/// type. Expressions go through their own reduction.
template <typename Derived>
typename Derived::Scalar zero_times_sum(const Eigen::DenseBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  if constexpr (std::is_base_of_v<Eigen::PlainObjectBase<Derived>, Derived>) {
    const Scalar* data = m.derived().data();
    if constexpr (Derived::SizeAtCompileTime != Eigen::Dynamic &&
                  Derived::SizeAtCompileTime <= 16) {
      Scalar sum[4] = {Scalar(0), Scalar(0), Scalar(0), Scalar(0)};
      for (Eigen::Index i = 0; i < Derived::SizeAtCompileTime; ++i)
        sum[i & 3] += data[i] * Scalar(0);
      return (sum[0] + sum[1]) + (sum[2] + sum[3]);
    } else {
      const Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> entries(data, m.size());
      return (entries.array() * Scalar(0)).sum();
    }
  } else {
    return (m.derived().array() * Scalar(0)).sum();
  }
}
template <typename T, typename = std::enable_if_t<std::is_arithmetic_v<T>>>
T zero_times_sum(T x) {
  return x * T(0);
}

/// 1 when every entry of x is finite, 0 otherwise, compared in x's own scalar type.
template <typename T>
int finite_flag(const T& x) {
  using Sum = decltype(zero_times_sum(x));
  return static_cast<int>(zero_times_sum(x) == Sum(0));
}

}  // namespace detail

/// True when every entry of every argument (Eigen matrices or arithmetic scalars) is finite.
/// Branch-free for hot loops: 0·x is 0 for finite x and NaN for ±∞ and NaN, so the sum of all
/// 0·x is 0 exactly when every entry is finite, and it cannot overflow. Each argument is summed
/// and compared in its own scalar type (a float program does no double arithmetic here, which a
/// microcontroller without a double FPU would emulate). Eigen's `allFinite` gives the same
/// answer with a compare and an early-exit branch per entry.
template <typename... Args>
bool all_finite(const Args&... args) {
  return (1 & ... & detail::finite_flag(args)) == 1;
}

/// Largest absolute entry of m, the scale every relative tolerance refers to; 0 for an empty
/// matrix.
template <typename Derived>
typename Derived::RealScalar scale_of(const Eigen::DenseBase<Derived>& m) {
  using Real = typename Derived::RealScalar;
  return m.size() == 0 ? Real(0) : m.derived().array().abs().maxCoeff();
}

}  // namespace ctrl
