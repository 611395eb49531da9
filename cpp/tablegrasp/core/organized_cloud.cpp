#include "tablegrasp/core/organized_cloud.hpp"

#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

void back_project(const DepthImage& depth, const CameraIntrinsics& intrinsics, const Pose& T_base_camera,
                  OrganizedCloud& cloud, ThreadPool* pool) {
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
  int valid_per_band[ThreadPool::kMaxThreads] = {};
  // One loop per encoding; `metres(k)` gives pixel k's depth or NaN.
  const auto project_all = [&](auto metres) {
    for_each_row_band(pool, height, [&, width, cx, inv_fx](int first_row, int end_row, int band) {
      // Plain pointers and copies: through references every store would force reloads.
      const Vec3f origin = t, axis = col_axis;
      Vec3f* const points = cloud.points.data();
      float* const depths = cloud.depth_m.data();
      int num_valid = 0;
      for (int v = first_row; v < end_row; ++v) {
        const Vec3f row_term = R.col(1) * float((v - intrinsics.cy) / intrinsics.fy) + R.col(2);
        const int row = v * width;
        Vec3f* out = points + row;
        float* out_z = depths + row;
        for (int u = 0; u < width; ++u) {
          const float z = metres(row + u);
          out_z[u] = z;
          const bool ok = z == z;
          num_valid += ok;
          out[u] = ok ? Vec3f(origin + z * (((float(u) - cx) * inv_fx) * axis + row_term)) : Vec3f::Constant(nan);
        }
      }
      valid_per_band[band] = num_valid;
    });
  };
  if (depth.encoding() == DepthEncoding::kUint16) {
    const std::uint16_t* raw = depth.uint16_data().data();
    const float scale = float(depth.depth_scale_m());
    project_all([&](int k) { return raw[k] ? float(raw[k]) * scale : nan; });
  } else {
    const float* metres = depth.float_data().data();
    project_all([&](int k) { return metres[k] > 0.0f ? metres[k] : nan; });
  }
  cloud.num_valid = 0;
  for (int n : valid_per_band) cloud.num_valid += n;
}

}  // namespace tablegrasp
