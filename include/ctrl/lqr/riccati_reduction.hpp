#pragma once
/// \file
/// The reduced form of an algebraic Riccati equation: the cross weight S and the input weight R
/// folded into Ā = A − B R⁻¹ Sᵀ, Q̄ = Q − S R⁻¹ Sᵀ and G = B R⁻¹ Bᵀ, after which the CARE and the
/// DARE are the S = 0 equations in (Ā, G, Q̄). With an ill-conditioned R the original data are
/// also kept in the next wider floating-point type, for the residuals.

#include <limits>

#include "ctrl/core/types.hpp"
#include "ctrl/linalg/cholesky.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/symmetric.hpp"
#include "ctrl/lqr/are_options.hpp"

namespace ctrl::detail {

/// The next wider floating-point type: double for float, long double for double (which is
/// double itself on compilers without an extended type); the type itself otherwise.
template <typename Scalar>
struct Wider {
  using type = Scalar;
};
template <>
struct Wider<float> {
  using type = double;
};
template <>
struct Wider<double> {
  using type = long double;
};

/// Ā, Q̄ and G of one equation, with what the CARE residual needs: the original data A, B, Q, S
/// (pointers to the caller's matrices, which outlive the solve) and the Cholesky factor L of R.
/// That residual is evaluated from them, never from G: PGP carries G's rounding times ‖P‖²,
/// which is not small next to PGP itself where PB cancels (B = (−2.06, 0, 1000) against
/// P₁₁ = 1.5e11, P₁₃ = 3.1e8: a residual of 3.4e-6 of its terms computed from G, 6.8e-5 in exact
/// arithmetic), and that stalls the defect correction while the residual looks small. With an
/// ill-conditioned R, forming L⁻¹ products (CARE) or Ā, Q̄ and R + BᵀPB (DARE) in working
/// precision still costs about cond(R)·ε relative; then `wide` is set and the data, R and L are
/// also kept in the wider type, where both residuals are evaluated.
template <typename Scalar, int Nx, int Nu>
struct ReducedRiccati {
  using Wide = typename Wider<Scalar>::type;
  SquareMatrix<Scalar, Nx> A, Q, G;
  const SquareMatrix<Scalar, Nx>* A_data = nullptr;
  const Matrix<Scalar, Nx, Nu>* B_data = nullptr;
  const SquareMatrix<Scalar, Nx>* Q_data = nullptr;
  const Matrix<Scalar, Nx, Nu>* S_data = nullptr;  // null without a cross term
  SquareMatrix<Scalar, Nu> L;
  bool wide = false;        // the residuals are evaluated in the wider type
  bool wide_ready = false;  // the wider type's copies below are set (they may be used once)
  SquareMatrix<Wide, Nx> A_wide, Q_wide;
  Matrix<Wide, Nx, Nu> B_wide, S_wide;
  SquareMatrix<Wide, Nu> R_wide, L_wide;
};

/// With R = LLᵀ (L the lower triangle of `factor`, in the type T of the outputs), Y = L⁻¹Bᵀ and
/// Z = L⁻¹Sᵀ: G = YᵀY, Ā = A − YᵀZ and Q̄ = Q − ZᵀZ (exactly symmetric). S may be null. Plain
/// loops, unrolled for fixed sizes.
template <typename T, int Nx, int Nu, typename Real>
void fold_in(const SquareMatrix<Real, Nx>& A, const Matrix<Real, Nx, Nu>& B,
             const SquareMatrix<Real, Nx>& Q, const Matrix<Real, Nx, Nu>* S,
             const SquareMatrix<T, Nu>& factor, SquareMatrix<T, Nx>& Abar,
             SquareMatrix<T, Nx>& Qbar, SquareMatrix<T, Nx>& G) {
  const Index n = A.rows(), m = B.cols();
  Matrix<T, Nu, Nx> Y = B.transpose().template cast<T>();
  lower_solve_in_place(factor, Y);
  Abar = A.template cast<T>();
  Qbar = Q.template cast<T>();
  Matrix<T, Nu, Nx> Z(m, n);
  if (S != nullptr) {
    Z = S->transpose().template cast<T>();
    lower_solve_in_place(factor, Z);
  }
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      T g = T(0), a = T(0), q = T(0);
      for (Index k = 0; k < m; ++k) {
        g += Y(k, i) * Y(k, j);
        if (S != nullptr) {
          a += Y(k, i) * Z(k, j);
          q += Z(k, i) * Z(k, j);
        }
      }
      G(i, j) = g;
      Abar(i, j) -= a;
      Qbar(i, j) -= q;
    }
  symmetrize(Qbar);
}

/// dst = src entry by entry in dst's (wider) type; dst has src's size.
template <typename Wide, typename Scalar>
void widen(ConstMatrixMap<Scalar> src, MatrixMap<Wide> dst) {
  for (Index j = 0; j < src.cols(); ++j)
    for (Index i = 0; i < src.rows(); ++i)
      dst(i, j) = Wide(src(i, j));
}

/// The copies of A, B, Q, S and R in the wider type, with the Cholesky factor L of R in it, on
/// views: they run once per solve, so they are compiled once per pair of types. S is empty
/// (0 × 0) without a cross term, and S_wide is then zero. False when R is not numerically
/// positive definite in the wider type.
template <typename Wide, typename Scalar>
bool widen_riccati_data(ConstMatrixMap<Scalar> A, ConstMatrixMap<Scalar> B,
                        ConstMatrixMap<Scalar> Q, ConstMatrixMap<Scalar> S,
                        ConstMatrixMap<Scalar> R, MatrixMap<Wide> A_wide, MatrixMap<Wide> B_wide,
                        MatrixMap<Wide> Q_wide, MatrixMap<Wide> S_wide, MatrixMap<Wide> R_wide,
                        MatrixMap<Wide> L_wide) {
  widen<Wide, Scalar>(R, R_wide);
  L_wide = R_wide;
  if (!cholesky_in_place(L_wide)) return false;
  widen<Wide, Scalar>(A, A_wide);
  widen<Wide, Scalar>(B, B_wide);
  widen<Wide, Scalar>(Q, Q_wide);
  if (S.size() != 0)
    widen<Wide, Scalar>(S, S_wide);
  else
    S_wide.setZero();
  return true;
}

/// Folds R and S into d (see fold_in) and records the data for the residuals; also keeps the
/// data in the wider type when the Cholesky factor of R shows cond(R) ≥ (max Lᵢᵢ / min Lᵢᵢ)² >
/// AreConstants::wide_residual_condition (10⁴), from where the residuals' rounding in working
/// precision matters. False when R is not numerically positive definite.
template <typename Scalar, int Nx, int Nu>
bool reduce_riccati(const SquareMatrix<Scalar, Nx>& A, const Matrix<Scalar, Nx, Nu>& B,
                    const SquareMatrix<Scalar, Nx>& Q, const SquareMatrix<Scalar, Nu>& R,
                    const Matrix<Scalar, Nx, Nu>* S, ReducedRiccati<Scalar, Nx, Nu>& d) {
  using Wide = typename ReducedRiccati<Scalar, Nx, Nu>::Wide;
  const Index n = A.rows(), m = B.cols();
  d.L = R;
  if (!cholesky_in_place(d.L)) return false;
  d.A.resize(n, n), d.Q.resize(n, n), d.G.resize(n, n);
  fold_in(A, B, Q, S, d.L, d.A, d.Q, d.G);
  d.A_data = &A, d.B_data = &B, d.Q_data = &Q, d.S_data = S;
  d.wide = d.wide_ready = false;
  if constexpr (std::numeric_limits<Wide>::digits <= std::numeric_limits<Scalar>::digits) {
    return true;
  } else {
    d.A_wide.resize(n, n), d.Q_wide.resize(n, n), d.B_wide.resize(n, m), d.S_wide.resize(n, m);
    d.R_wide.resize(m, m), d.L_wide.resize(m, m);
    const ConstMatrixMap<Scalar> cross =
        S != nullptr ? const_view(*S) : ConstMatrixMap<Scalar>(nullptr, 0, 0);
    if (!widen_riccati_data<Wide, Scalar>(
            const_view(A), const_view(B), const_view(Q), cross, const_view(R),
            dynamic_view(d.A_wide), dynamic_view(d.B_wide), dynamic_view(d.Q_wide),
            dynamic_view(d.S_wide), dynamic_view(d.R_wide), dynamic_view(d.L_wide)))
      return true;
    d.wide_ready = true;
    const auto diagonal = d.L.diagonal().cwiseAbs();
    const Scalar ratio = diagonal.maxCoeff() / diagonal.minCoeff();
    d.wide = ratio * ratio > Scalar(AreConstants::wide_residual_condition);
    return true;
  }
}

}  // namespace ctrl::detail
