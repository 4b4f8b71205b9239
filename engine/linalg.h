// Eigen aliases used across roasweep. Fixed-size objects are passed by const reference.
#pragma once
#include <Eigen/Dense>

namespace roasweep {
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using RowVec4 = Eigen::Matrix<double, 1, 4>;
}  // namespace roasweep
