// Eigen aliases used across roasweep. Fixed-size objects are passed by const reference.
#pragma once
#include <Eigen/Dense>

namespace roasweep {
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using RowVec4 = Eigen::Matrix<double, 1, 4>;

// The eigenvalues of a general real matrix (engine/linalg.cpp), the same numbers as
// A.eigenvalues(): call these instead, so the solver is compiled once.
Eigen::VectorXcd eigenvalues(const Mat& A);
Eigen::Vector4cd eigenvalues(const Mat4& A);
// The eigenvalues of a symmetric matrix (its lower triangle is read), in ascending order:
// the same numbers as Eigen::SelfAdjointEigenSolver's, compiled once.
Eigen::VectorXd symmetric_eigenvalues(const Mat& A);
Eigen::Vector4d symmetric_eigenvalues(const Mat4& A);
// The matrix exponential e^A (Eigen's MatrixFunctions: Padé approximant with scaling and
// squaring), compiled once.
Mat4 expm(const Mat4& A);
}  // namespace roasweep
