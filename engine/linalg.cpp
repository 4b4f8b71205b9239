#include "engine/linalg.h"

#include <unsupported/Eigen/MatrixFunctions>

namespace roasweep {

// One instantiation of Eigen's general eigenvalue solver per matrix type for the whole
// library, here: it is the most expensive template the code uses (about 10 CPU seconds of
// compilation per unity batch that instantiates it at -O3; docs/architecture.md).
// Identical to MatrixBase::eigenvalues(), which builds the same solver without vectors.
Eigen::VectorXcd eigenvalues(const Mat& A) { return Eigen::EigenSolver<Mat>(A, false).eigenvalues(); }
Eigen::Vector4cd eigenvalues(const Mat4& A) { return Eigen::EigenSolver<Mat4>(A, false).eigenvalues(); }
// The symmetric solver and the exponential likewise (about 5 and 4 CPU seconds per batch).
Eigen::VectorXd symmetric_eigenvalues(const Mat& A) {
  return Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues();
}
Eigen::Vector4d symmetric_eigenvalues(const Mat4& A) {
  return Eigen::SelfAdjointEigenSolver<Mat4>(A, Eigen::EigenvaluesOnly).eigenvalues();
}
Mat4 expm(const Mat4& A) { return A.exp(); }

}  // namespace roasweep
