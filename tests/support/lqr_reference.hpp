#pragma once
// Dense reference arithmetic of the Riccati tests, on run-time sizes through a few non-template
// functions: a reference formula written with `mul` and `tr` compiles one Eigen product however
// long it is, where each chained Eigen product expression compiles a product of its own.
// Compiled once in support/lqr_reference.cpp.

#include <Eigen/Core>
#include <initializer_list>

namespace ctrl_test {

/// a·b.
Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// a·b·c.
Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c);

/// a·b·c·d.
Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                    const Eigen::MatrixXd& d);

/// aᵀ.
Eigen::MatrixXd tr(const Eigen::MatrixXd& a);

/// The largest absolute entry (0 for an empty matrix).
double max_abs(const Eigen::MatrixXd& m);

/// A rows × cols matrix from its entries listed row by row.
Eigen::MatrixXd mat(Eigen::Index rows, Eigen::Index cols, std::initializer_list<double> entries);

/// The inverse of a 2 × 2 matrix by its adjugate.
Eigen::MatrixXd inverse2(const Eigen::MatrixXd& m);

/// A⁻¹B by Gaussian elimination with partial pivoting, in plain loops (a reference solver that
/// shares no code with ctrl's or Eigen's factorizations). A must be square and nonsingular.
Eigen::MatrixXd solve_dense(Eigen::MatrixXd A, Eigen::MatrixXd B);

}  // namespace ctrl_test
