#include "tablegrasp/core/organized_cloud.hpp"

#include <string>

#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

using detail::FloatLanes, detail::IntLanes, detail::Uint16Lanes, detail::load_lanes, detail::select,
    detail::store_interleaved, detail::store_lanes;
static_assert(sizeof(Vec3f) == 3 * sizeof(float), "back_project writes the points as packed floats");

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
  // One loop per encoding: `metres(k)` gives pixel k's depth or NaN, `metres4(k)` those of pixels
  // k..k+3. Four pixels at a time without a branch: an invalid pixel's NaN depth makes its point
  // NaN by itself. The row's last width % 4 pixels go one by one, by the same arithmetic.
  const auto project_all = [&](auto metres4, auto metres) {
    for_each_row_band(pool, height, [&, width, cx, inv_fx](int first_row, int end_row, int band) {
      // Plain pointers and copies: through references every store would force reloads.
      const float ox = t.x(), oy = t.y(), oz = t.z(), ax = col_axis.x(), ay = col_axis.y(), az = col_axis.z();
      float* const points = cloud.points.data()->data();
      float* const depths = cloud.depth_m.data();
      IntLanes valid_lanes = {};
      int num_valid = 0;
      for (int v = first_row; v < end_row; ++v) {
        const Vec3f row_term = R.col(1) * float((v - intrinsics.cy) / intrinsics.fy) + R.col(2);
        const float rx = row_term.x(), ry = row_term.y(), rz = row_term.z();
        const int row = v * width;
        float* const out_z = depths + row;
        float* const out = points + 3 * std::size_t(row);
        int u = 0;
        for (; u + 4 <= width; u += 4) {
          const FloatLanes z = metres4(row + u);
          valid_lanes -= z == z;
          store_lanes(out_z + u, z);
          const FloatLanes a = (FloatLanes{0, 1, 2, 3} + float(u) - cx) * inv_fx;
          store_interleaved(out + 3 * u, ox + z * (a * ax + rx), oy + z * (a * ay + ry), oz + z * (a * az + rz));
        }
        for (; u < width; ++u) {
          const float z = out_z[u] = metres(row + u), a = (float(u) - cx) * inv_fx;
          num_valid += z == z;
          out[3 * u] = ox + z * (a * ax + rx);
          out[3 * u + 1] = oy + z * (a * ay + ry);
          out[3 * u + 2] = oz + z * (a * az + rz);
        }
      }
      valid_per_band[band] = num_valid + valid_lanes[0] + valid_lanes[1] + valid_lanes[2] + valid_lanes[3];
    });
  };
  if (depth.encoding() == DepthEncoding::kUint16) {
    const std::uint16_t* raw = depth.uint16_data().data();
    const float scale = float(depth.depth_scale_m());
    project_all(
        [raw, scale, nan](int k) {
          const IntLanes units = __builtin_convertvector(load_lanes<Uint16Lanes>(raw + k), IntLanes);
          return select(units != 0, __builtin_convertvector(units, FloatLanes) * scale, FloatLanes{} + nan);
        },
        [raw, scale, nan](int k) { return raw[k] ? float(raw[k]) * scale : nan; });
  } else {
    const float* metres = depth.float_data().data();
    project_all(
        [metres, nan](int k) {
          const FloatLanes m = load_lanes<FloatLanes>(metres + k);
          return select(m > 0.0f, m, FloatLanes{} + nan);
        },
        [metres, nan](int k) { return metres[k] > 0.0f ? metres[k] : nan; });
  }
  cloud.num_valid = 0;
  for (int n : valid_per_band) cloud.num_valid += n;
}

}  // namespace tablegrasp
