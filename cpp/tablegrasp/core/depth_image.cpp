#include "tablegrasp/core/depth_image.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/params.hpp"

namespace tablegrasp {
namespace {

void check_size(int width, int height, std::size_t data_size) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("depth image size " + std::to_string(width) + "x" + std::to_string(height) +
                          " must be positive");
  if (data_size != std::size_t(width) * std::size_t(height))
    throw InvalidArgument("depth image of " + std::to_string(width) + "x" + std::to_string(height) + " needs " +
                          std::to_string(std::size_t(width) * height) + " pixels, got " + std::to_string(data_size));
}

}  // namespace

// The owning images are views that then take their pixels over (the vector's buffer moves along).
DepthImage DepthImage::from_uint16(int width, int height, std::vector<std::uint16_t> data, double depth_scale_m) {
  DepthImage image = view_uint16(width, height, data, depth_scale_m);
  image.uint16_ = std::move(data);
  image.u16_view_ = nullptr;
  return image;
}

DepthImage DepthImage::from_float(int width, int height, std::vector<float> data_m) {
  DepthImage image = view_float(width, height, data_m);
  image.float_ = std::move(data_m);
  image.f32_view_ = nullptr;
  return image;
}

DepthImage DepthImage::view_uint16(int width, int height, View<std::uint16_t> data, double depth_scale_m) {
  check::positive("depth_scale_m", depth_scale_m);
  DepthImage image = sized(width, height, data.size(), DepthEncoding::kUint16, depth_scale_m);
  image.u16_view_ = data.data();
  return image;
}

DepthImage DepthImage::view_float(int width, int height, View<float> data_m) {
  DepthImage image = sized(width, height, data_m.size(), DepthEncoding::kFloat32, 1.0);
  image.f32_view_ = data_m.data();
  return image;
}

DepthImage DepthImage::sized(int width, int height, std::size_t num_pixels, DepthEncoding encoding,
                             double depth_scale_m) {
  check_size(width, height, num_pixels);
  DepthImage image;
  image.width_ = width;
  image.height_ = height;
  image.encoding_ = encoding;
  image.depth_scale_m_ = depth_scale_m;
  return image;
}

DepthStats depth_stats(const DepthImage& depth) {
  DepthStats stats;
  stats.num_pixels = depth.size();
  std::vector<float> valid;
  valid.reserve(depth.size());
  for (int i = 0; i < depth.size(); ++i) {
    const float d = depth.depth_m(i);
    if (std::isfinite(d)) valid.push_back(d);
  }
  stats.num_valid = static_cast<int>(valid.size());
  if (valid.empty()) return stats;
  const auto [lo, hi] = std::minmax_element(valid.begin(), valid.end());
  stats.min_m = *lo;
  stats.max_m = *hi;
  std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
  stats.median_m = valid[valid.size() / 2];
  return stats;
}

}  // namespace tablegrasp
