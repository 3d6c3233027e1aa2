#pragma once
/// \file
/// Matrix exponential by scaling and squaring with a diagonal Padé approximant (N. J. Higham,
/// "The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal.
/// Appl. 26, 2005): the degree m ∈ {3, 5, 7, 9, 13} is the lowest whose backward-error bound θ_m
/// covers ‖A‖₁, and beyond θ₁₃ the matrix is scaled by 2⁻ˢ first and the result squared s times.
/// Single precision uses the degrees 3, 5 and 7 with the bounds for its unit roundoff. The
/// exact zero-order-hold discretization uses it. The kernel works on run-time sized views, so
/// it is compiled once per scalar type.

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctrl/core/status.hpp"
#include "ctrl/core/types.hpp"
#include "ctrl/linalg/dense_map.hpp"
#include "ctrl/linalg/lu.hpp"

namespace ctrl {

namespace detail {

/// c = a·b for square views of one order (c distinct from a and b).
template <typename Scalar>
void square_product(const MatrixMap<Scalar>& a, const MatrixMap<Scalar>& b, MatrixMap<Scalar>& c) {
  const Index n = a.rows();
  for (Index j = 0; j < n; ++j) {
    for (Index i = 0; i < n; ++i)
      c(i, j) = Scalar(0);
    for (Index k = 0; k < n; ++k) {
      const Scalar bkj = b(k, j);
      for (Index i = 0; i < n; ++i)
        c(i, j) += a(i, k) * bkj;
    }
  }
}

/// The Padé coefficients b_0 … b_m of degree m (Higham 2005, Table 2.2 and eq. 2.4).
template <typename Scalar>
const Scalar* pade_coefficients(int m) {
  static const Scalar b3[] = {Scalar(120), Scalar(60), Scalar(12), Scalar(1)};
  static const Scalar b5[] = {Scalar(30240), Scalar(15120), Scalar(3360),
                              Scalar(420),   Scalar(30),    Scalar(1)};
  static const Scalar b7[] = {Scalar(17297280), Scalar(8648640), Scalar(1995840), Scalar(277200),
                              Scalar(25200),    Scalar(1512),    Scalar(56),      Scalar(1)};
  static const Scalar b9[] = {Scalar(17643225600.0),
                              Scalar(8821612800.0),
                              Scalar(2075673600.0),
                              Scalar(302702400),
                              Scalar(30270240),
                              Scalar(2162160),
                              Scalar(110880),
                              Scalar(3960),
                              Scalar(90),
                              Scalar(1)};
  static const Scalar b13[] = {Scalar(64764752532480000.0),
                               Scalar(32382376266240000.0),
                               Scalar(7771770303897600.0),
                               Scalar(1187353796428800.0),
                               Scalar(129060195264000.0),
                               Scalar(10559470521600.0),
                               Scalar(670442572800.0),
                               Scalar(33522128640.0),
                               Scalar(1323241920.0),
                               Scalar(40840800),
                               Scalar(960960),
                               Scalar(16380),
                               Scalar(182),
                               Scalar(1)};
  return m == 3 ? b3 : m == 5 ? b5 : m == 7 ? b7 : m == 9 ? b9 : b13;
}

/// Picks the Padé degree m and the number of squarings s for ‖A‖₁ = norm (Higham 2005, Table
/// 2.3 for double; the float bounds are those of the same analysis for u = 2⁻²⁴).
template <typename Scalar>
void pade_degree(Scalar norm, int& m, int& squarings) {
  const bool single = std::numeric_limits<Scalar>::digits <= 24;
  const Scalar theta3 = single ? Scalar(4.258730016922831e-1) : Scalar(1.495585217958292e-2);
  const Scalar theta5 = single ? Scalar(1.880152677804762) : Scalar(2.539398330063230e-1);
  const Scalar theta7 = single ? Scalar(3.925724783138660) : Scalar(9.504178996162932e-1);
  const Scalar theta9 = Scalar(2.097847961257068);
  const Scalar theta13 = Scalar(5.371920351148152);
  squarings = 0;
  const Scalar top = single ? theta7 : theta13;
  if (norm < theta3) {
    m = 3;
  } else if (norm < theta5) {
    m = 5;
  } else if (single || norm < theta7) {
    m = 7;
  } else if (norm < theta9) {
    m = 9;
  } else {
    m = 13;
  }
  if (norm >= top) {
    std::frexp(norm / top, &squarings);
    if (squarings < 0) squarings = 0;
  }
}

/// exp(A) into `result`, A given in `a` (scaled in place). `work` holds 5 n × n blocks side by
/// side and `pivots` n entries. False when the Padé denominator is singular or the result is
/// not finite.
template <typename Scalar>
bool matrix_exponential_in_place(MatrixMap<Scalar> a, MatrixMap<Scalar> work,
                                 Eigen::Map<Vector<Index, Dynamic>> pivots,
                                 MatrixMap<Scalar> result) {
  const Index n = a.rows();
  Scalar norm = Scalar(0);
  for (Index j = 0; j < n; ++j)
    norm = std::max(norm, a.col(j).cwiseAbs().sum());
  int m = 3, s = 0;
  pade_degree(norm, m, s);
  if (s > 0) a *= std::ldexp(Scalar(1), -s);
  const Scalar* b = pade_coefficients<Scalar>(m);
  auto block = [&](int i) { return MatrixMap<Scalar>(work.data() + i * n * n, n, n); };
  MatrixMap<Scalar> A2 = block(0), odd = block(1), even = block(2), power = block(3),
                    next = block(4);
  square_product<Scalar>(a, a, A2);
  // odd = Σ b_{2k+1} A^{2k}, even = Σ b_{2k} A^{2k} for m ≤ 9 by increasing powers; for m = 13
  // by Higham's grouping through A⁶ (eq. 2.4 with fewer products).
  odd.setIdentity();
  odd *= b[1];
  even.setIdentity();
  even *= b[0];
  power = A2;
  const int highest = m == 13 ? 6 : m - 1;
  for (int k = 2; k <= highest; k += 2) {
    odd += b[k + 1] * power;
    even += b[k] * power;
    if (k + 2 <= highest) {
      square_product<Scalar>(power, A2, next);
      power = next;
    }
  }
  if (m == 13) {  // power = A⁶: odd += A⁶ (b13 A⁶ + b11 A⁴ + b9 A²), even likewise with b12 …
    square_product<Scalar>(A2, A2, next);  // A⁴
    result = b[13] * power + b[11] * next + b[9] * A2;
    square_product<Scalar>(power, result, next);
    odd += next;
    square_product<Scalar>(A2, A2, next);
    result = b[12] * power + b[10] * next + b[8] * A2;
    square_product<Scalar>(power, result, next);
    even += next;
  }
  square_product<Scalar>(a, odd, next);  // U = A · odd; V = even
  // exp(A) ≈ (V − U)⁻¹ (V + U).
  power = even - next;
  result = even + next;
  if (!lu_in_place(power, pivots)) return false;
  lu_solve_in_place(power, pivots, result);
  for (int i = 0; i < s; ++i) {
    square_product<Scalar>(result, result, next);
    result = next;
  }
  return result.allFinite();
}

}  // namespace detail

/// exp(M) of a square matrix (fixed or dynamic size). Fails with `InvalidInput` when M is not
/// square or not finite and with `NumericalFailure` when the result overflows. Allocates
/// nothing with fixed sizes.
template <class Derived>
auto matrix_exponential(const Eigen::MatrixBase<Derived>& M) {
  using Scalar = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  constexpr int Work = N == Dynamic ? Dynamic : 5 * N;
  using Square = SquareMatrix<Scalar, N>;
  const Index n = M.rows();
  if (M.cols() != n) return Result<Square>(Status::InvalidInput, "M must be square");
  Square a = M;
  Square result = Square::Zero(n, n);
  if (!a.allFinite())
    return Result<Square>(Status::InvalidInput, "M has a non-finite entry", result);
  Matrix<Scalar, N, Work> work(n, 5 * n);
  Vector<Index, N> pivots(n);
  if (!detail::matrix_exponential_in_place<Scalar>(dynamic_view(a), dynamic_view(work),
                                                   {pivots.data(), n}, dynamic_view(result)))
    return Result<Square>(Status::NumericalFailure, "the matrix exponential overflowed", result);
  return Result<Square>(result);
}

}  // namespace ctrl
