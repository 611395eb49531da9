#pragma once
// A depth image as the sensor wrote it: 16-bit units with a scale (0 = invalid), or 32-bit float
// metres (0 or NaN = invalid). Kept in its own encoding; depth_m() converts one pixel.
#include <cstdint>
#include <limits>
#include <vector>

namespace tablegrasp {

enum class DepthEncoding { kUint16, kFloat32 };

class DepthImage {
 public:
  DepthImage() = default;
  // Throws InvalidArgument when data.size() != width * height, a size is not positive, or the
  // scale is not a positive finite number.
  static DepthImage from_uint16(int width, int height, std::vector<std::uint16_t> data, double depth_scale_m);
  static DepthImage from_float(int width, int height, std::vector<float> data_m);

  int width() const { return width_; }
  int height() const { return height_; }
  int size() const { return width_ * height_; }
  bool empty() const { return size() == 0; }
  DepthEncoding encoding() const { return encoding_; }
  double depth_scale_m() const { return depth_scale_m_; }
  const std::vector<std::uint16_t>& uint16_data() const { return uint16_; }
  const std::vector<float>& float_data() const { return float_; }

  // Depth of pixel `index` (row-major) in metres, NaN when invalid.
  float depth_m(int index) const {
    if (encoding_ == DepthEncoding::kUint16) {
      const std::uint16_t raw = uint16_[index];
      return raw == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(raw * depth_scale_m_);
    }
    const float d = float_[index];
    return (d > 0.0f) ? d : std::numeric_limits<float>::quiet_NaN();  // 0, negative and NaN invalid
  }

 private:
  int width_ = 0, height_ = 0;
  DepthEncoding encoding_ = DepthEncoding::kUint16;
  double depth_scale_m_ = 0.001;
  std::vector<std::uint16_t> uint16_;
  std::vector<float> float_;
};

struct DepthStats {
  int num_pixels = 0;
  int num_valid = 0;
  double min_m = 0.0, max_m = 0.0, median_m = 0.0;  // over valid pixels; 0 when none
  double valid_fraction() const { return num_pixels ? double(num_valid) / num_pixels : 0.0; }
};

DepthStats depth_stats(const DepthImage& depth);

}  // namespace tablegrasp
