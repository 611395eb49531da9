#pragma once
// A depth image as the sensor wrote it: 16-bit units with a scale (0 = invalid), or 32-bit float
// metres (0 or NaN = invalid). Kept in its own encoding; depth_m() converts one pixel.
#include <cstdint>
#include <limits>
#include <vector>

#include "tablegrasp/core/view.hpp"

namespace tablegrasp {

enum class DepthEncoding { kUint16, kFloat32 };

class DepthImage {
 public:
  DepthImage() = default;
  // Throws InvalidArgument when data.size() != width * height, a size is not positive, or the
  // scale is not a positive finite number.
  static DepthImage from_uint16(int width, int height, std::vector<std::uint16_t> data, double depth_scale_m);
  static DepthImage from_float(int width, int height, std::vector<float> data_m);
  // The same over pixels someone else owns (a numpy array, a ROS message): no copy; the data must
  // outlive the image. Same checks.
  static DepthImage view_uint16(int width, int height, View<std::uint16_t> data, double depth_scale_m);
  static DepthImage view_float(int width, int height, View<float> data_m);

  int width() const { return width_; }
  int height() const { return height_; }
  int size() const { return width_ * height_; }
  bool empty() const { return size() == 0; }
  DepthEncoding encoding() const { return encoding_; }
  double depth_scale_m() const { return depth_scale_m_; }
  // The pixels of the image's encoding (empty for the other), row-major.
  View<std::uint16_t> uint16_data() const {
    return encoding_ == DepthEncoding::kUint16 ? View<std::uint16_t>(u16(), std::size_t(size()))
                                               : View<std::uint16_t>();
  }
  View<float> float_data() const {
    return encoding_ == DepthEncoding::kFloat32 ? View<float>(f32(), std::size_t(size())) : View<float>();
  }

  // Depth of pixel `index` (row-major) in metres, NaN when invalid.
  float depth_m(int index) const {
    if (encoding_ == DepthEncoding::kUint16) {
      const std::uint16_t raw = u16()[index];
      return raw == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(raw * depth_scale_m_);
    }
    const float d = f32()[index];
    return (d > 0.0f) ? d : std::numeric_limits<float>::quiet_NaN();  // 0, negative and NaN invalid
  }

 private:
  // An image of this size and encoding without pixels yet; InvalidArgument for a bad size.
  static DepthImage sized(int width, int height, std::size_t num_pixels, DepthEncoding encoding, double depth_scale_m);
  const std::uint16_t* u16() const { return u16_view_ ? u16_view_ : uint16_.data(); }
  const float* f32() const { return f32_view_ ? f32_view_ : float_.data(); }

  int width_ = 0, height_ = 0;
  DepthEncoding encoding_ = DepthEncoding::kUint16;
  double depth_scale_m_ = 0.001;
  std::vector<std::uint16_t> uint16_;
  std::vector<float> float_;
  const std::uint16_t* u16_view_ = nullptr;  // set for a view: the pixels live elsewhere
  const float* f32_view_ = nullptr;
};

struct DepthStats {
  int num_pixels = 0;
  int num_valid = 0;
  double min_m = 0.0, max_m = 0.0, median_m = 0.0;  // over valid pixels; 0 when none
  double valid_fraction() const { return num_pixels ? double(num_valid) / num_pixels : 0.0; }
};

DepthStats depth_stats(const DepthImage& depth);

}  // namespace tablegrasp
