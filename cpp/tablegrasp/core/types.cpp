#include "tablegrasp/core/types.hpp"

#include <cmath>
#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

void check_rigid(const Pose& T, const char* what) {
  if (!T.matrix().allFinite()) throw InvalidArgument(std::string(what) + " contains NaN or infinite values");
  const Mat3d R = T.linear();
  const double orthonormality_error = (R.transpose() * R - Mat3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality_error > 1e-6 || R.determinant() < 0.0)
    throw InvalidArgument(std::string(what) + " is not a rigid transform (rotation not orthonormal, error " +
                          std::to_string(orthonormality_error) + ")");
  const Eigen::RowVector4d last_row = T.matrix().row(3);
  if ((last_row - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throw InvalidArgument(std::string(what) + " is not a rigid transform (last row is not 0 0 0 1)");
}

Pose pose_from_matrix(const Eigen::Matrix4d& matrix, const char* what) {
  if (!matrix.allFinite()) throw InvalidArgument(std::string(what) + " contains NaN or infinite values");
  if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throw InvalidArgument(std::string(what) + " is not a rigid transform: its bottom row must be 0 0 0 1");
  Pose T = Pose::Identity();
  T.matrix() = matrix;
  check_rigid(T, what);
  return T;
}

Pose make_pose(const Vec3d& position, const Eigen::Vector4d& orientation_wxyz, const char* what) {
  if (!position.allFinite() || !orientation_wxyz.allFinite())
    throw InvalidArgument(std::string(what) + " contains NaN or infinite values");
  const double norm = orientation_wxyz.norm();
  if (std::abs(norm - 1.0) > 1e-3)
    throw InvalidArgument(std::string(what) + ".orientation_wxyz has norm " + std::to_string(norm) +
                          ", must be a unit quaternion");
  const Quatd q(orientation_wxyz[0], orientation_wxyz[1], orientation_wxyz[2], orientation_wxyz[3]);
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = position;
  return T;
}

Pose planar_pose(double x, double y, double z, double yaw_rad) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vec3d::UnitZ()).toRotationMatrix();
  T.translation() = Vec3d(x, y, z);
  return T;
}

}  // namespace tablegrasp
