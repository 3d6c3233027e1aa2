#pragma once
/// The CAREX and DAREX benchmark collections (Benner, Laub and Mehrmann 1995; Abels and Benner
/// 1999) as written by tests/data/make_are_benchmarks.py, with the residuals of both Riccati
/// equations evaluated in long double by plain loops (one compilation for every test that uses
/// them, and no Eigen expression of long double to compile).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "support/test_data.hpp"

namespace ctrl_test {

using Eigen::MatrixXd;

/// One example of a collection with scipy's solution X and the residual scipy reported.
struct Case {
  int group = 0, number = 0;
  MatrixXd A, B, Q, R, N, X;
  double scipy_residual = 0;
};

/// Parses the flat number stream written by make_are_benchmarks.py.
inline std::vector<Case> read_cases(const std::string& file) {
  const std::vector<double> v = ctrl_test::read_numbers(file);
  std::vector<Case> cases;
  if (v.empty()) return cases;
  std::size_t at = 0;
  const auto next = [&] { return at < v.size() ? v[at++] : 0.0; };
  const auto matrix = [&](Eigen::Index rows, Eigen::Index cols) {
    MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        m(i, j) = next();
    return m;
  };
  const int count = static_cast<int>(next());
  for (int c = 0; c < count; ++c) {
    Case k;
    k.group = static_cast<int>(next());
    k.number = static_cast<int>(next());
    const auto n = static_cast<Eigen::Index>(next());
    const auto m = static_cast<Eigen::Index>(next());
    const bool has_n = next() != 0;
    k.A = matrix(n, n);
    k.B = matrix(n, m);
    k.Q = matrix(n, n);
    k.R = matrix(m, m);
    k.N = has_n ? matrix(n, m) : MatrixXd::Zero(n, m);
    k.X = matrix(n, n);
    k.scipy_residual = next();
    cases.push_back(k);
  }
  return cases;
}

using Real = long double;

/// A dense matrix of long double, column-major.
struct Wide {
  Eigen::Index rows = 0, cols = 0;
  std::vector<Real> v;
  Wide(Eigen::Index r, Eigen::Index c) : rows(r), cols(c), v(static_cast<std::size_t>(r * c), 0) {}
  explicit Wide(const MatrixXd& m) : Wide(m.rows(), m.cols()) {
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i)
        (*this)(i, j) = m(i, j);
  }
  Real& operator()(Eigen::Index i, Eigen::Index j) {
    return v[static_cast<std::size_t>(i + j * rows)];
  }
  Real operator()(Eigen::Index i, Eigen::Index j) const {
    return v[static_cast<std::size_t>(i + j * rows)];
  }
};

/// op(a)·op(b), op(x) = xᵀ when its flag is set.
inline Wide product(const Wide& a, bool ta, const Wide& b, bool tb) {
  const Eigen::Index n = ta ? a.cols : a.rows, m = tb ? b.rows : b.cols, k = ta ? a.rows : a.cols;
  Wide c(n, m);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      Real s = 0;
      for (Eigen::Index l = 0; l < k; ++l)
        s += (ta ? a(l, i) : a(i, l)) * (tb ? b(j, l) : b(l, j));
      c(i, j) = s;
    }
  return c;
}

/// aᵀ.
inline Wide transpose(const Wide& a) {
  Wide t(a.cols, a.rows);
  for (Eigen::Index j = 0; j < a.cols; ++j)
    for (Eigen::Index i = 0; i < a.rows; ++i)
      t(j, i) = a(i, j);
  return t;
}

/// α·a + β·b.
inline Wide combine(Real alpha, const Wide& a, Real beta, const Wide& b) {
  Wide c(a.rows, a.cols);
  for (std::size_t i = 0; i < c.v.size(); ++i)
    c.v[i] = alpha * a.v[i] + beta * b.v[i];
  return c;
}

/// Frobenius norm.
inline Real norm(const Wide& a) {
  Real s = 0;
  for (const Real x : a.v)
    s += x * x;
  return std::sqrt(s);
}

/// F H⁻¹ Fᵀ for H symmetric positive definite: ZᵀZ with Z = L⁻¹Fᵀ, L the Cholesky factor of H.
inline Wide inverse_form(const Wide& F, Wide H) {
  const Eigen::Index m = H.rows;
  for (Eigen::Index k = 0; k < m; ++k) {
    for (Eigen::Index j = 0; j < k; ++j)
      H(k, k) -= H(k, j) * H(k, j);
    H(k, k) = std::sqrt(H(k, k));
    for (Eigen::Index i = k + 1; i < m; ++i) {
      for (Eigen::Index j = 0; j < k; ++j)
        H(i, k) -= H(i, j) * H(k, j);
      H(i, k) /= H(k, k);
    }
  }
  Wide Z(m, F.rows);  // Z = L⁻¹Fᵀ
  for (Eigen::Index c = 0; c < F.rows; ++c)
    for (Eigen::Index i = 0; i < m; ++i) {
      Real s = F(c, i);
      for (Eigen::Index j = 0; j < i; ++j)
        s -= H(i, j) * Z(j, c);
      Z(i, c) = s / H(i, i);
    }
  return product(Z, true, Z, false);
}

struct Residual {
  double norm;   // ‖residual‖_F, evaluated in long double
  double terms;  // sum of the Frobenius norms of its terms
};

/// ‖AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q‖_F.
inline Residual care_residual(const Case& k, const MatrixXd& Xd) {
  const Wide A(k.A), B(k.B), Q(k.Q), R(k.R), N(k.N), X(Xd);
  const Wide F = combine(1, product(X, false, B, false), 1, N);
  const Wide AX = product(A, true, X, false);
  const Wide FRF = inverse_form(F, R);
  const Wide res = combine(1, combine(1, AX, 1, transpose(AX)), 1, combine(-1, FRF, 1, Q));
  return {double(norm(res)), double(2 * norm(AX) + norm(FRF) + norm(Q))};
}

/// ‖AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q‖_F.
inline Residual dare_residual(const Case& k, const MatrixXd& Xd) {
  const Wide A(k.A), B(k.B), Q(k.Q), R(k.R), N(k.N), X(Xd);
  const Wide XB = product(X, false, B, false);
  const Wide F = combine(1, product(A, true, XB, false), 1, N);
  const Wide H = combine(1, R, 1, product(B, true, XB, false));
  const Wide AXA = product(A, true, product(X, false, A, false), false);
  const Wide FHF = inverse_form(F, H);
  const Wide res = combine(1, combine(1, AXA, -1, X), 1, combine(-1, FHF, 1, Q));
  return {double(norm(res)), double(norm(AXA) + norm(X) + norm(FHF) + norm(Q))};
}
}  // namespace ctrl_test
