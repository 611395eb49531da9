#pragma once
// PNG files through libpng: 16-bit depth and label images, 8-bit labels and RGB pictures.
// Every error (missing, truncated or non-PNG file, wrong bit depth or channels) throws IoError
// naming the file.
#include <string>

#include "tablegrasp/core/image.hpp"

namespace tablegrasp::io {

// A single-channel 16-bit PNG (depth, labels). 8-bit or colour files are refused.
Image16 read_png_gray16(const std::string& path);
// A single-channel 8- or 16-bit PNG, widened to 16 bits (label images).
Image16 read_png_labels(const std::string& path);
// Any 8-bit PNG expanded to RGB (palette and gray expanded, alpha dropped).
Image8 read_png_rgb8(const std::string& path);

void write_png(const std::string& path, const Image16& image);  // 1 channel, 16 bit
void write_png(const std::string& path, const Image8& image);   // 1 or 3 channels, 8 bit

}  // namespace tablegrasp::io
