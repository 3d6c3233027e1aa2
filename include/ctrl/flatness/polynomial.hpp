#pragma once
/// \file
/// Flat-output trajectories as polynomials (section 3.1.2, exercise 5): z(t) = Σ_i c_i ψ_i(t)
/// with the monomial basis ψ_i(t) = t^i, i = 0 … Nc−1, and the coefficients c_i ∈ ℝ^Nz found
/// from boundary conditions on z and its derivatives by solving one linear system.

#include <algorithm>
#include <cmath>
#include <iterator>
#include <type_traits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/lu.hpp"

namespace ctrl {

/// One boundary condition: the derivative of order `order` (0 for z itself) of the flat
/// outputs at time t equals `value`.
template <typename Scalar, int Nz>
struct FlatBoundaryCondition {
  Scalar t = 0;              ///< time of the condition [s]
  Index order = 0;           ///< derivative order, 0 for z itself
  Vector<Scalar, Nz> value;  ///< the value of that derivative of the Nz flat outputs
};

/// A polynomial trajectory z(t) = Σ_{i<Nc} c_i t^i of Nz flat outputs (degree Nc − 1; Nc may be
/// `Dynamic`). Row i of the coefficient matrix is c_iᵀ. Evaluation allocates nothing with fixed
/// sizes.
template <typename Scalar, int Nc, int Nz>
class PolynomialTrajectory {
 public:
  using Coefficients = Matrix<Scalar, Nc, Nz>;  ///< row i multiplies t^i

  /// An empty trajectory (no coefficients).
  PolynomialTrajectory() = default;
  /// The trajectory with the given coefficients (row i multiplies t^i).
  explicit PolynomialTrajectory(const Coefficients& c) : c_(c) {}

  /// The coefficients, row i multiplying t^i.
  const Coefficients& coefficients() const noexcept { return c_; }

  /// The derivative of order k ≥ 0 of z at t, Σ_{i≥k} c_i i!/(i−k)! t^{i−k} by Horner's rule;
  /// zero when k exceeds the degree.
  Vector<Scalar, Nz> derivative(Scalar t, Index k) const {
    Vector<Scalar, Nz> acc = Vector<Scalar, Nz>::Zero(c_.cols());
    for (Index i = c_.rows() - 1; i >= k && i >= 0; --i) {
      Scalar falling = 1;
      for (Index j = 0; j < k; ++j)
        falling *= Scalar(i - j);
      acc = acc * t + falling * c_.row(i).transpose();
    }
    return acc;
  }

  /// z(t).
  Vector<Scalar, Nz> value(Scalar t) const { return derivative(t, 0); }

  /// z, ż, …, z^{(Nd−1)} at t, as the columns of an Nz × Nd matrix (the shape a flat system's
  /// reference takes, see flat_system.hpp).
  template <int Nd>
  Matrix<Scalar, Nz, Nd> derivatives(Scalar t) const {
    Matrix<Scalar, Nz, Nd> d(c_.cols(), Nd);
    for (Index k = 0; k < Nd; ++k)
      d.col(k) = derivative(t, k);
    return d;
  }

 private:
  Coefficients c_;
};

/// The polynomial with Nc coefficients (use `Dynamic` to take Nc from the number of
/// conditions) that meets the boundary conditions: for each condition (t_j, k_j, v_j) the row
/// Σ_i c_i dᵏʲ/dtᵏʲ t^i |_{t_j} = v_j of a square linear system, solved by full-pivoting LU in
/// the scaled time τ = t/T (T the largest |t_j|, at least 1) for conditioning.
/// `conditions` is any sized range of `FlatBoundaryCondition<Scalar, Nz>` (std::array keeps it
/// allocation-free). Exercise 5 uses Nc = 4 with z and ż given at 0 and tf.
///
/// InvalidInput when the number of conditions differs from Nc, an order is negative, a time or
/// value is not finite, or the conditions do not determine the coefficients (a singular system:
/// a repeated condition, or a derivative order the degree cannot meet); NumericalFailure when
/// the solution is not finite.
template <int Nc, class Conditions>
auto fit_polynomial(const Conditions& conditions) {
  using Condition = std::decay_t<decltype(*std::begin(conditions))>;
  using Scalar = std::decay_t<decltype(Condition::t)>;
  constexpr int Nz = decltype(Condition::value)::RowsAtCompileTime;
  using Poly = PolynomialTrajectory<Scalar, Nc, Nz>;
  using R = Result<Poly>;
  const Index n = static_cast<Index>(std::size(conditions));
  if (n == 0 || (Nc != Dynamic && n != Nc))
    return R(Status::InvalidInput, "need exactly one boundary condition per coefficient");
  const Index nz = std::begin(conditions)->value.size();
  Scalar scale = 1;
  for (const auto& bc : conditions) {
    if (!std::isfinite(bc.t) || !bc.value.allFinite())
      return R(Status::InvalidInput, "boundary condition time or value is not finite");
    if (bc.order < 0) return R(Status::InvalidInput, "boundary condition order is negative");
    if (bc.value.size() != nz)
      return R(Status::InvalidInput, "boundary condition values differ in size");
    scale = std::max(scale, Scalar(std::abs(bc.t)));
  }
  Matrix<Scalar, Nc, Nc> m(n, n);
  Matrix<Scalar, Nc, Nz> rhs(n, nz);
  Index row = 0;
  for (const auto& bc : conditions) {
    const Scalar tau = bc.t / scale;
    for (Index i = 0; i < n; ++i) {
      // dᵏ/dτᵏ τ^i = i!/(i−k)! τ^{i−k}, zero for i < k.
      Scalar entry = i >= bc.order ? Scalar(1) : Scalar(0);
      for (Index j = 0; j < bc.order && i >= bc.order; ++j)
        entry *= Scalar(i - j);
      if (i >= bc.order) entry *= std::pow(tau, Scalar(i - bc.order));
      m(row, i) = entry;
    }
    // dᵏz/dτᵏ = Tᵏ dᵏz/dtᵏ.
    rhs.row(row) = std::pow(scale, Scalar(bc.order)) * bc.value.transpose();
    ++row;
  }
  // The conditions determine the coefficients when no pivot of the LU factorization is
  // negligible against the matrix scale (n·ε relative, the rank threshold of a pivoted LU).
  const Scalar floor = Scalar(n) * std::numeric_limits<Scalar>::epsilon() * m.cwiseAbs().maxCoeff();
  Vector<Index, Nc> pivots(n);
  bool determined = lu_in_place(m, pivots);
  for (Index i = 0; determined && i < n; ++i)
    determined = std::abs(m(i, i)) > floor;
  if (!determined)
    return R(Status::InvalidInput, "boundary conditions do not determine the coefficients");
  Matrix<Scalar, Nc, Nz> c = rhs;
  lu_solve_in_place(m, pivots, c);
  for (Index i = 0; i < n; ++i)
    c.row(i) /= std::pow(scale, Scalar(i));  // back to t
  if (!c.allFinite()) return R(Status::NumericalFailure, "polynomial coefficients not finite");
  return R(Poly(c));
}

}  // namespace ctrl
