#include "ros_convert.hpp"

#include <sensor_msgs/PointField.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::ros_bridge {
namespace {

bool host_is_big_endian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// Copies `rows` rows of `row_bytes` bytes, `step` apart in `source`, packed into `out`, swapping
// the bytes of each `value_bytes`-sized value when `swap`.
void pack_rows(const std::uint8_t* source, int rows, std::size_t row_bytes, std::size_t step, std::size_t value_bytes,
               bool swap, std::vector<std::uint8_t>& out) {
  out.resize(rows * row_bytes);
  for (int r = 0; r < rows; ++r) {
    std::uint8_t* row = out.data() + r * row_bytes;
    std::memcpy(row, source + r * step, row_bytes);
    if (!swap) continue;
    for (std::size_t i = 0; i < row_bytes; i += value_bytes)
      for (std::size_t a = 0, b = value_bytes - 1; a < b; ++a, --b) std::swap(row[i + a], row[i + b]);
  }
}

}  // namespace

Camera camera_from_info(const sensor_msgs::CameraInfo& info) {
  Camera camera;
  camera.intrinsics.width = int(info.width);
  camera.intrinsics.height = int(info.height);
  camera.intrinsics.fx = info.K[0];
  camera.intrinsics.fy = info.K[4];
  camera.intrinsics.cx = info.K[2];
  camera.intrinsics.cy = info.K[5];
  camera.depth_scale_m = kMillimetre;
  try {
    camera.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("camera_info: ") + e.what());
  }
  return camera;
}

bool has_distortion(const sensor_msgs::CameraInfo& info) {
  return std::any_of(info.D.begin(), info.D.end(), [](double d) { return d != 0.0; });
}

void info_from_camera(const CameraIntrinsics& c, sensor_msgs::CameraInfo& info) {
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
}

DepthImage depth_from_image(const sensor_msgs::Image& image, const CameraIntrinsics& intrinsics,
                            std::vector<std::uint8_t>& scratch) {
  const bool is_u16 = image.encoding == "16UC1" || image.encoding == "mono16";
  const bool is_f32 = image.encoding == "32FC1";
  if (!is_u16 && !is_f32)
    throw InvalidArgument("depth image encoding '" + image.encoding + "' is not 16UC1 (mm), mono16 or 32FC1 (m)");
  if (int(image.width) != intrinsics.width || int(image.height) != intrinsics.height)
    throw InvalidArgument("depth image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                          ", its camera_info says " + std::to_string(intrinsics.width) + " x " +
                          std::to_string(intrinsics.height));
  const std::size_t value_bytes = is_u16 ? 2 : 4, row_bytes = std::size_t(image.width) * value_bytes;
  if (image.step < row_bytes || image.data.size() < std::size_t(image.step) * image.height)
    throw InvalidArgument("depth image data holds " + std::to_string(image.data.size()) + " bytes, step " +
                          std::to_string(image.step) + ": too few for " + std::to_string(image.width) + " x " +
                          std::to_string(image.height) + " " + image.encoding);
  const bool swap = bool(image.is_bigendian) != host_is_big_endian();
  const std::uint8_t* pixels = image.data.data();
  if (swap || image.step != row_bytes) {
    pack_rows(pixels, int(image.height), row_bytes, image.step, value_bytes, swap, scratch);
    pixels = scratch.data();
  }
  const std::size_t count = std::size_t(image.width) * image.height;
  if (is_u16)
    return DepthImage::view_uint16(int(image.width), int(image.height),
                                   View<std::uint16_t>(reinterpret_cast<const std::uint16_t*>(pixels), count),
                                   kMillimetre);
  return DepthImage::view_float(int(image.width), int(image.height),
                                View<float>(reinterpret_cast<const float*>(pixels), count));
}

void image_from_depth(const DepthImage& depth, sensor_msgs::Image& image) {
  image.width = depth.width();
  image.height = depth.height();
  image.is_bigendian = host_is_big_endian();
  if (depth.encoding() == DepthEncoding::kUint16 && depth.depth_scale_m() == kMillimetre) {
    image.encoding = "16UC1";
    image.step = image.width * 2;
    const View<std::uint16_t> data = depth.uint16_data();
    image.data.resize(data.size() * 2);
    std::memcpy(image.data.data(), data.data(), image.data.size());
    return;
  }
  image.encoding = "32FC1";
  image.step = image.width * 4;
  image.data.resize(std::size_t(depth.size()) * 4);
  for (int i = 0; i < depth.size(); ++i) {
    const float d = depth.depth_m(i);
    const float metres = std::isnan(d) ? 0.0f : d;
    std::memcpy(image.data.data() + std::size_t(i) * 4, &metres, 4);
  }
}

void image_from_labels(const std::vector<std::uint16_t>& labels, int width, int height, sensor_msgs::Image& image) {
  image.width = width;
  image.height = height;
  image.encoding = "mono16";
  image.is_bigendian = host_is_big_endian();
  image.step = width * 2;
  image.data.resize(labels.size() * 2);
  std::memcpy(image.data.data(), labels.data(), image.data.size());
}

void cloud_from_points(const sensor_msgs::PointCloud2& message, OrganizedCloud& cloud) {
  static_assert(sizeof(Vec3f) == 12, "points are copied as packed x, y, z floats");
  if (message.height <= 1)
    throw InvalidArgument("point cloud is unorganized (height " + std::to_string(message.height) +
                          "): an organized cloud from a depth camera is needed");
  int offset[3] = {-1, -1, -1};
  for (const sensor_msgs::PointField& f : message.fields) {
    const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
    if (axis < 0) continue;
    if (f.datatype != sensor_msgs::PointField::FLOAT32 || f.count != 1)
      throw InvalidArgument("point cloud field '" + f.name + "' is not one float32");
    if (f.offset + 4 > message.point_step)
      throw InvalidArgument("point cloud field '" + f.name + "' lies past point_step");
    offset[axis] = int(f.offset);
  }
  for (int axis = 0; axis < 3; ++axis)
    if (offset[axis] < 0) throw InvalidArgument(std::string("point cloud has no '") + "xyz"[axis] + "' field");
  const std::size_t width = message.width, height = message.height;
  if (message.row_step < width * message.point_step || message.data.size() < message.row_step * height)
    throw InvalidArgument("point cloud data holds " + std::to_string(message.data.size()) + " bytes: too few for " +
                          std::to_string(width) + " x " + std::to_string(height) + " points");
  const bool swap = bool(message.is_bigendian) != host_is_big_endian();
  cloud.width = int(width);
  cloud.height = int(height);
  cloud.points.resize(width * height);
  cloud.depth_m.resize(width * height);
  cloud.viewpoint = Vec3d::Zero();
  const bool packed_xyz = !swap && offset[0] == 0 && offset[1] == 4 && offset[2] == 8;  // the usual layout
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int valid = 0;
  for (std::size_t r = 0; r < height; ++r) {
    const std::uint8_t* row = message.data.data() + r * message.row_step;
    Vec3f* out = cloud.points.data() + r * width;
    if (packed_xyz && message.point_step == 12) {
      std::memcpy(static_cast<void*>(out), row, width * 12);  // Vec3f: three packed floats
    } else {
      for (std::size_t c = 0; c < width; ++c) {
        const std::uint8_t* point = row + c * message.point_step;
        for (int axis = 0; axis < 3; ++axis) {
          std::uint8_t bytes[4];
          std::memcpy(bytes, point + offset[axis], 4);
          if (swap) std::swap(bytes[0], bytes[3]), std::swap(bytes[1], bytes[2]);
          std::memcpy(&out[c][axis], bytes, 4);
        }
      }
    }
    // Valid: finite and in front of the camera (as io::to_organized_cloud has it for a PCD); the
    // row is checked while it is in the cache.
    float* depth = cloud.depth_m.data() + r * width;
    for (std::size_t c = 0; c < width; ++c) {
      Vec3f& p = out[c];
      const bool ok = p.allFinite() && p.z() > 0.0f;
      if (!ok) p = Vec3f::Constant(nan);
      depth[c] = ok ? p.z() : nan;
      valid += ok;
    }
  }
  cloud.num_valid = valid;
}

void points_from_cloud(const OrganizedCloud& cloud, sensor_msgs::PointCloud2& message) {
  message.width = cloud.width;
  message.height = cloud.height;
  message.fields.resize(3);
  for (int axis = 0; axis < 3; ++axis) {
    message.fields[axis].name = std::string(1, "xyz"[axis]);
    message.fields[axis].offset = 4 * axis;
    message.fields[axis].datatype = sensor_msgs::PointField::FLOAT32;
    message.fields[axis].count = 1;
  }
  message.is_bigendian = host_is_big_endian();
  message.point_step = 12;
  message.row_step = 12 * cloud.width;
  message.is_dense = false;
  message.data.resize(std::size_t(message.row_step) * cloud.height);
  std::memcpy(message.data.data(), cloud.points.data(), message.data.size());  // packed x, y, z floats
}

Pose pose_from_transform(const geometry_msgs::Transform& t, const char* what) {
  Eigen::Vector4d q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (q.allFinite() && q.norm() > 0.5) q.normalize();  // far from unit: make_pose says so
  return make_pose(Vec3d(t.translation.x, t.translation.y, t.translation.z), q, what);
}

void transform_from_pose(const Pose& pose, geometry_msgs::Transform& t) {
  const Quatd q(pose.linear());
  t.translation.x = pose.translation().x();
  t.translation.y = pose.translation().y();
  t.translation.z = pose.translation().z();
  t.rotation.w = q.w();
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
}

void pose_to_msg(const Pose& pose, geometry_msgs::Pose& out) {
  const Quatd q(pose.linear());
  point_to_msg(pose.translation(), out.position);
  out.orientation.w = q.w();
  out.orientation.x = q.x();
  out.orientation.y = q.y();
  out.orientation.z = q.z();
}

void point_to_msg(const Vec3d& p, geometry_msgs::Point& out) {
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
}

void vector_to_msg(const Vec3d& v, geometry_msgs::Vector3& out) {
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
}

}  // namespace tablegrasp::ros_bridge
