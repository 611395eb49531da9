#pragma once
// Eigen aliases used across tablegrasp. Points are float (contiguous, cache friendly); poses and
// accumulations are double.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tablegrasp {

using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;
using Quatd = Eigen::Quaterniond;
using Pose = Eigen::Isometry3d;  // T_a_b maps points of frame b into frame a

// Throws InvalidArgument naming `what` unless T is finite and its linear part a proper rotation.
void check_rigid(const Pose& T, const char* what);

// Pose from a position and a (w, x, y, z) quaternion. The quaternion must be finite and of unit
// norm within 1e-3 (it is then normalized exactly); otherwise InvalidArgument naming `what`.
Pose make_pose(const Vec3d& position, const Eigen::Vector4d& orientation_wxyz, const char* what);

// Pose from a 4x4 homogeneous matrix: finite, a proper rotation, bottom row (0, 0, 0, 1);
// otherwise InvalidArgument naming `what`.
Pose pose_from_matrix(const Eigen::Matrix4d& matrix, const char* what);

// A pose in the horizontal plane: translation (x, y, z) and a rotation by `yaw_rad` about z.
Pose planar_pose(double x, double y, double z, double yaw_rad);

}  // namespace tablegrasp
