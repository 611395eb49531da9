#pragma once
// Between ROS messages and the library's types. Every check lives in the library: these functions
// map fields and encodings, and throw tablegrasp::InvalidArgument naming what does not fit.
#include <geometry_msgs/Point.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/Vector3.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/types.hpp"

namespace tablegrasp::ros_bridge {

// Metres per unit of a 16UC1 depth image (REP 118: millimetres).
constexpr double kMillimetre = 0.001;

// The pinhole camera of a camera_info (K and the image size); the pose stays unset.
Camera camera_from_info(const sensor_msgs::CameraInfo& info);
// True when the camera_info has a non-zero distortion coefficient: the pinhole model then does not
// fit the raw image (a rectified one, image_rect, does).
bool has_distortion(const sensor_msgs::CameraInfo& info);
// The camera_info of a camera (plumb_bob, no distortion, K, P and R filled in).
void info_from_camera(const CameraIntrinsics& intrinsics, sensor_msgs::CameraInfo& info);

// The depth image of a sensor_msgs/Image: 16UC1 (or mono16) millimetres, 32FC1 metres. A view
// of the message's pixels when its rows are packed in this machine's byte order, else a copy into
// `scratch`. The message (and `scratch`) must outlive the image. The image must match `intrinsics`.
DepthImage depth_from_image(const sensor_msgs::Image& image, const CameraIntrinsics& intrinsics,
                            std::vector<std::uint8_t>& scratch);
// A depth image as a message: 16UC1 when its scale is one millimetre, else 32FC1 metres.
void image_from_depth(const DepthImage& depth, sensor_msgs::Image& image);
// A 16-bit label image (0 none, i object i) as a mono16 message.
void image_from_labels(const std::vector<std::uint16_t>& labels, int width, int height, sensor_msgs::Image& image);

// An organized PointCloud2 (float32 x, y, z; any other fields ignored) as an organized cloud in
// the sensor frame (depth = z; NaN, infinite or z <= 0: invalid), reusing `cloud`'s buffers.
// Throws for an unorganized cloud (height 1), missing or non-float coordinates, too little data.
void cloud_from_points(const sensor_msgs::PointCloud2& message, OrganizedCloud& cloud);
// An organized cloud (its points, NaN where invalid) as a PointCloud2 of float32 x, y, z.
void points_from_cloud(const OrganizedCloud& cloud, sensor_msgs::PointCloud2& message);

// Poses and vectors. A transform's quaternion is normalised (tf carries rounding errors);
// InvalidArgument when it is far from unit length or not finite.
Pose pose_from_transform(const geometry_msgs::Transform& transform, const char* what);
void transform_from_pose(const Pose& pose, geometry_msgs::Transform& transform);
void pose_to_msg(const Pose& pose, geometry_msgs::Pose& out);
void point_to_msg(const Vec3d& p, geometry_msgs::Point& out);
void vector_to_msg(const Vec3d& v, geometry_msgs::Vector3& out);

}  // namespace tablegrasp::ros_bridge
