#include "tablegrasp/core/organized_cloud.hpp"

#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

void back_project(const DepthImage& depth, const CameraIntrinsics& intrinsics, const Pose& T_base_camera,
                  OrganizedCloud& cloud) {
  intrinsics.validate();
  check_rigid(T_base_camera, "T_base_camera");
  if (depth.width() != intrinsics.width || depth.height() != intrinsics.height)
    throw InvalidArgument("depth image is " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()) +
                          " but the camera is " + std::to_string(intrinsics.width) + "x" +
                          std::to_string(intrinsics.height));
  const int width = depth.width(), height = depth.height();
  cloud.width = width;
  cloud.height = height;
  cloud.points.resize(std::size_t(width) * height);
  cloud.depth_m.resize(std::size_t(width) * height);
  cloud.viewpoint = T_base_camera.translation();

  // The ray of pixel (u, v) in the base frame is R (a_u, b_v, 1) = a_u R.col(0) + row_term[v]; a
  // point is then t + z * ray.
  const Eigen::Matrix3f R = T_base_camera.linear().cast<float>();
  const Vec3f t = T_base_camera.translation().cast<float>();
  const Vec3f col_axis = R.col(0);
  const float inv_fx = float(1.0 / intrinsics.fx), cx = float(intrinsics.cx);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float scale = float(depth.depth_scale_m());
  const bool u16 = depth.encoding() == DepthEncoding::kUint16;
  int num_valid = 0;
  for (int v = 0; v < height; ++v) {
    const Vec3f row_term = R.col(1) * float((v - intrinsics.cy) / intrinsics.fy) + R.col(2);
    const int row = v * width;
    for (int u = 0; u < width; ++u) {
      // Depth of the pixel in metres; NaN when invalid (0, or NaN/negative float).
      float z;
      if (u16) {
        const std::uint16_t raw = depth.uint16_data()[row + u];
        z = raw ? float(raw) * scale : nan;
      } else {
        const float d = depth.float_data()[row + u];
        z = d > 0.0f ? d : nan;
      }
      cloud.depth_m[row + u] = z;
      if (z == z) {
        cloud.points[row + u] = t + z * (((float(u) - cx) * inv_fx) * col_axis + row_term);
        ++num_valid;
      } else {
        cloud.points[row + u] = Vec3f::Constant(nan);
      }
    }
  }
  cloud.num_valid = num_valid;
}

}  // namespace tablegrasp
