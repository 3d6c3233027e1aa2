#pragma once
/// \file
/// The Jacobians A = ∂f/∂x, B = ∂f/∂u of a model or discrete map f: its own closed-form
/// `jacobians` member when it has one, otherwise `linearize` (AutoDiff or central differences).
/// Closed-form derivatives are cheaper to run and to compile than AutoDiff.

#include <type_traits>

#include "ctrl/core/types.hpp"
#include "ctrl/model/integrate.hpp"
#include "ctrl/model/linearize.hpp"
#include "ctrl/model/model.hpp"

namespace ctrl {

/// A = ∂f/∂x and B = ∂f/∂u at (x, u) (eq. 3.42): f's closed-form `jacobians` when it has one
/// (see `ctrl/model/model.hpp`), otherwise `linearize(f, x, u, method)`. f is a model or a plain
/// map f(x, u), and x and u may be Eigen expressions; a functor that declares `nx` or `nu` must
/// satisfy the model concept (`check_model`). With fixed sizes nothing allocates. Cannot fail:
/// non-finite inputs give non-finite Jacobians.
template <class F, class DerivedX, class DerivedU, typename Scalar, int Nx, int Nu>
void jacobians(const F& f, const Eigen::MatrixBase<DerivedX>& x_in,
               const Eigen::MatrixBase<DerivedU>& u_in, Differentiation method,
               Matrix<Scalar, Nx, Nx>& A, Matrix<Scalar, Nx, Nu>& B) {
  static_assert(detail::check_if_model<F>());
  static_assert(std::is_same_v<typename DerivedX::Scalar, Scalar> &&
                    std::is_same_v<typename DerivedU::Scalar, Scalar>,
                "jacobians: x, u, A and B must have the same scalar type");
  const auto& x = detail::as_plain<Vector<Scalar, Nx>>(x_in);
  const auto& u = detail::as_plain<Vector<Scalar, Nu>>(u_in);
  if constexpr (is_detected_v<detail::jacobians_call, F, Vector<Scalar, Nx>, Vector<Scalar, Nu>,
                              Matrix<Scalar, Nx, Nx>, Matrix<Scalar, Nx, Nu>>) {
    (void)method;
    f.jacobians(x, u, A, B);
  } else {
    const LinearModel<Scalar, Nx, Nu> J = linearize(f, x, u, method);
    A = J.A;
    B = J.B;
  }
}

}  // namespace ctrl
