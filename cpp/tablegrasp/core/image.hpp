#pragma once
// A plain row-major image with interleaved channels: label images, pictures, raw PNG content.
#include <cstdint>
#include <vector>

namespace tablegrasp {

template <class T>
struct Image {
  int width = 0, height = 0, channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c, T fill = T{}) : width(w), height(h), channels(c), data(std::size_t(w) * h * c, fill) {}
  T* at(int x, int y) { return data.data() + (std::size_t(y) * width + x) * channels; }
  const T* at(int x, int y) const { return data.data() + (std::size_t(y) * width + x) * channels; }
};
using Image16 = Image<std::uint16_t>;
using Image8 = Image<std::uint8_t>;

}  // namespace tablegrasp
