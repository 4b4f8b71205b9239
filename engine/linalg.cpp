#include "engine/linalg.h"

namespace roasweep {

// One instantiation of Eigen's general eigenvalue solver per matrix type for the whole
// library, here: it is the most expensive template the code uses (about 10 CPU seconds of
// compilation per unity batch that instantiates it at -O3; docs/architecture.md).
// Identical to MatrixBase::eigenvalues(), which builds the same solver without vectors.
Eigen::VectorXcd eigenvalues(const Mat& A) { return Eigen::EigenSolver<Mat>(A, false).eigenvalues(); }
Eigen::Vector4cd eigenvalues(const Mat4& A) { return Eigen::EigenSolver<Mat4>(A, false).eigenvalues(); }

}  // namespace roasweep
