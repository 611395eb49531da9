#include "tablegrasp/core/organized_cloud.hpp"

#include <string>

#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/errors.hpp"

namespace tablegrasp {

using detail::FloatLanes, detail::IntLanes, detail::Uint16Lanes, detail::load_lanes, detail::select,
    detail::store_lanes;
static_assert(sizeof(Vec3f) == 3 * sizeof(float), "back_project writes the points as packed floats");

namespace {
// One reader per depth encoding: `one(k)` gives pixel k's depth in metres or NaN, `four(k)` those
// of pixels k..k+3 without a branch (an invalid pixel's NaN depth makes its point NaN by itself).
struct Uint16Depth {
  const std::uint16_t* raw;
  float scale;
  FloatLanes four(int k) const {
    const IntLanes units = __builtin_convertvector(load_lanes<Uint16Lanes>(raw + k), IntLanes);
    return select(units != 0, __builtin_convertvector(units, FloatLanes) * scale,
                  FloatLanes{} + std::numeric_limits<float>::quiet_NaN());
  }
  float one(int k) const { return raw[k] ? float(raw[k]) * scale : std::numeric_limits<float>::quiet_NaN(); }
};
struct FloatDepth {
  const float* metres;
  FloatLanes four(int k) const {
    const FloatLanes m = load_lanes<FloatLanes>(metres + k);
    return select(m > 0.0f, m, FloatLanes{} + std::numeric_limits<float>::quiet_NaN());
  }
  float one(int k) const { return metres[k] > 0.0f ? metres[k] : std::numeric_limits<float>::quiet_NaN(); }
};
}  // namespace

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

  int valid_per_band[ThreadPool::kMaxThreads] = {};
  // One loop per encoding, four pixels at a time; the row's last width % 4 pixels one by one, by
  // the same arithmetic.
  const auto project_all = [&](const auto& encoding) {
    for_each_row_band(pool, height, [&](int first_row, int end_row, int band) {
      // Locals only in the loop (the encoding's constants and the pointers copied too): through
      // references every store would force the compiler to reload and broadcast them.
      const auto depth_of = encoding;
      const int W = width;
      const float ox = t.x(), oy = t.y(), oz = t.z(), ax = col_axis.x(), ay = col_axis.y(), az = col_axis.z();
      const float centre = cx, inverse_f = inv_fx;
      const FloatLanes lane_u = FloatLanes{0, 1, 2, 3};
      // Four points are written as three vectors x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3, each
      // computed in that order, lane by lane the same arithmetic as one point's.
      const auto spread = [](float x, float y, float z, FloatLanes(&out)[3]) {
        out[0] = FloatLanes{x, y, z, x}, out[1] = FloatLanes{y, z, x, y}, out[2] = FloatLanes{z, x, y, z};
      };
      FloatLanes origin[3], axis[3], row_lanes[3];
      spread(ox, oy, oz, origin);
      spread(ax, ay, az, axis);
      float* const points = cloud.points.data()->data();
      float* const depths = cloud.depth_m.data();
      IntLanes valid_lanes = {};
      int num_valid = 0;
      for (int v = first_row; v < end_row; ++v) {
        const Vec3f row_term = R.col(1) * float((v - intrinsics.cy) / intrinsics.fy) + R.col(2);
        const float rx = row_term.x(), ry = row_term.y(), rz = row_term.z();
        spread(rx, ry, rz, row_lanes);
        const int row = v * W;
        float* const out_z = depths + row;
        float* const out = points + 3 * std::size_t(row);
        int u = 0;
        for (; u + 4 <= W; u += 4) {
          const FloatLanes z = depth_of.four(row + u);
          valid_lanes -= z == z;
          store_lanes(out_z + u, z);
          const FloatLanes a = (lane_u + float(u) - centre) * inverse_f;
          const FloatLanes a_of[3] = {__builtin_shufflevector(a, a, 0, 0, 0, 1),
                                      __builtin_shufflevector(a, a, 1, 1, 2, 2),
                                      __builtin_shufflevector(a, a, 2, 3, 3, 3)};
          const FloatLanes z_of[3] = {__builtin_shufflevector(z, z, 0, 0, 0, 1),
                                      __builtin_shufflevector(z, z, 1, 1, 2, 2),
                                      __builtin_shufflevector(z, z, 2, 3, 3, 3)};
          for (int k = 0; k < 3; ++k)
            store_lanes(out + 3 * u + 4 * k, origin[k] + z_of[k] * (a_of[k] * axis[k] + row_lanes[k]));
        }
        for (; u < W; ++u) {
          const float z = out_z[u] = depth_of.one(row + u), a = (float(u) - centre) * inverse_f;
          num_valid += z == z;
          out[3 * u] = ox + z * (a * ax + rx);
          out[3 * u + 1] = oy + z * (a * ay + ry);
          out[3 * u + 2] = oz + z * (a * az + rz);
        }
      }
      valid_per_band[band] = num_valid + valid_lanes[0] + valid_lanes[1] + valid_lanes[2] + valid_lanes[3];
    });
  };
  if (depth.encoding() == DepthEncoding::kUint16)
    project_all(Uint16Depth{depth.uint16_data().data(), float(depth.depth_scale_m())});
  else
    project_all(FloatDepth{depth.float_data().data()});
  cloud.num_valid = 0;
  for (int n : valid_per_band) cloud.num_valid += n;
}

}  // namespace tablegrasp
