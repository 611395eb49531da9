#include "tablegrasp/io/camera_file.hpp"

#include <cmath>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/detail/json_util.hpp"
#include "tablegrasp/io/png.hpp"

namespace tablegrasp::io {

using detail::get_number;
using detail::json;

namespace {

int get_size(const json& object, const char* key, const std::string& where) {
  const double value = get_number(object, key, where);
  if (value != std::floor(value) || value < 1 || value > 65535)
    throw IoError(where + ": \"" + key + "\" = " + std::to_string(value) +
                  " must be a positive whole number of pixels");
  return int(value);
}

Camera camera_from_json(const json& root, const std::string& where) {
  if (!root.is_object()) throw IoError(where + ": the camera file must hold a JSON object");
  Camera camera;
  camera.intrinsics.width = get_size(root, "width", where);
  camera.intrinsics.height = get_size(root, "height", where);
  camera.intrinsics.fx = get_number(root, "fx", where);
  camera.intrinsics.fy = get_number(root, "fy", where);
  camera.intrinsics.cx = get_number(root, "cx", where);
  camera.intrinsics.cy = get_number(root, "cy", where);
  if (root.contains("depth_scale_m")) camera.depth_scale_m = get_number(root, "depth_scale_m", where);
  if (root.contains("T_base_camera") && !root["T_base_camera"].is_null())
    camera.T_base_camera = detail::pose_from_json(root["T_base_camera"], where + ": T_base_camera");
  try {
    camera.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + ": " + e.what());
  }
  return camera;
}

}  // namespace

Camera read_camera_json(const std::string& path) { return camera_from_json(detail::parse_json_file(path), path); }

std::string camera_to_json_string(const Camera& camera) {
  const auto& k = camera.intrinsics;
  json root = {{"width", k.width},
               {"height", k.height},
               {"fx", k.fx},
               {"fy", k.fy},
               {"cx", k.cx},
               {"cy", k.cy},
               {"depth_scale_m", camera.depth_scale_m}};
  if (camera.T_base_camera) root["T_base_camera"] = detail::pose_to_json(*camera.T_base_camera);
  return root.dump(2) + "\n";
}

void write_camera_json(const std::string& path, const Camera& camera) {
  camera.validate();
  detail::write_text_file(path, camera_to_json_string(camera));
}

Camera read_camera_info_yaml(const std::string& path) {
  const json root = detail::parse_json_or_yaml_file(path);
  if (!root.is_object()) throw IoError(path + ": not a camera_info YAML mapping");
  Camera camera;
  camera.intrinsics.width = get_size(root, "image_width", path);
  camera.intrinsics.height = get_size(root, "image_height", path);
  const auto matrix = root.find("camera_matrix");
  if (matrix == root.end() || !matrix->is_object() || !matrix->contains("data") || !(*matrix)["data"].is_array() ||
      (*matrix)["data"].size() != 9)
    throw IoError(path + ": camera_matrix.data must be a list of 9 numbers");
  const json& K = (*matrix)["data"];
  for (const auto& value : K)
    if (!value.is_number()) throw IoError(path + ": camera_matrix.data must hold numbers only");
  camera.intrinsics.fx = K[0].get<double>();
  camera.intrinsics.cx = K[2].get<double>();
  camera.intrinsics.fy = K[4].get<double>();
  camera.intrinsics.cy = K[5].get<double>();
  try {
    camera.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(path + ": " + e.what());
  }
  return camera;
}

Camera read_camera_file(const std::string& path) {
  const bool yaml = path.size() > 5 && (path.ends_with(".yaml") || path.ends_with(".yml"));
  return yaml ? read_camera_info_yaml(path) : read_camera_json(path);
}

DepthImage read_depth_png(const std::string& path, const Camera& camera) {
  Image16 png = read_png_gray16(path);
  if (png.width != camera.intrinsics.width || png.height != camera.intrinsics.height)
    throw InvalidArgument(path + ": depth image is " + std::to_string(png.width) + "x" + std::to_string(png.height) +
                          " but the camera file says " + std::to_string(camera.intrinsics.width) + "x" +
                          std::to_string(camera.intrinsics.height));
  return DepthImage::from_uint16(png.width, png.height, std::move(png.data), camera.depth_scale_m);
}

void write_depth_png(const std::string& path, const DepthImage& depth) {
  Image16 png;
  png.width = depth.width();
  png.height = depth.height();
  if (depth.encoding() == DepthEncoding::kUint16) {
    png.data.assign(depth.uint16_data().begin(), depth.uint16_data().end());
  } else {
    png.data.resize(depth.size());
    for (int i = 0; i < depth.size(); ++i) {
      const float d = depth.depth_m(i);
      png.data[i] = (d == d && d * 1000.0f < 65535.0f) ? std::uint16_t(std::lround(d * 1000.0f)) : 0;
    }
  }
  write_png(path, png);
}

}  // namespace tablegrasp::io
