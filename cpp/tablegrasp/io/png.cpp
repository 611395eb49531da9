#include "tablegrasp/io/png.hpp"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::io {
namespace {

// libpng reports errors through a callback that must not return; we record the message and
// longjmp back to the setjmp in `guarded`, whose caller then throws. Only plain C state is
// touched between setjmp and longjmp.
struct ErrorContext {
  char message[256] = "";
};

// Runs `libpng_calls` under a setjmp of its own; false when libpng reported an error. Its own
// frame holds the setjmp, so that no C++ object of the caller lives across it (GCC warns that
// such locals might be clobbered). Every libpng call that may fail runs in one.
template <class Calls>
__attribute__((noinline)) bool guarded(png_structp png, const Calls& libpng_calls) {
  if (setjmp(png_jmpbuf(png))) return false;
  libpng_calls();
  return true;
}

void on_error(png_structp png, png_const_charp message) {
  auto* context = static_cast<ErrorContext*>(png_get_error_ptr(png));
  std::snprintf(context->message, sizeof(context->message), "%s", message);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}  // warnings are not errors; the library never prints

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_file(const std::string& path, const char* mode) {
  File file(std::fopen(path.c_str(), mode));
  if (!file) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  return file;
}

enum class Want { kGray16, kGrayAny, kRgb8 };

struct Header {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
};

// Reads the file into `out`, converting as `want` says. T is uint16_t or uint8_t.
template <class T>
Image<T> read_png(const std::string& path, Want want) {
  File file = open_file(path, "rb");
  unsigned char signature[8] = {};
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    throw IoError(path + ": not a PNG file");

  ErrorContext context;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &context, on_error, on_warning);
  if (!png) throw IoError(path + ": out of memory creating the PNG reader");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw IoError(path + ": out of memory creating the PNG reader");
  }
  const auto corrupt = [&] {
    png_destroy_read_struct(&png, &info, nullptr);
    throw IoError(path + ": corrupt or truncated PNG (" + context.message + ")");
  };
  Header header;
  if (!guarded(png, [&] {
        png_init_io(png, file.get());
        png_set_sig_bytes(png, 8);
        png_read_info(png, info);
        header.width = png_get_image_width(png, info);
        header.height = png_get_image_height(png, info);
        header.bit_depth = png_get_bit_depth(png, info);
        header.color_type = png_get_color_type(png, info);
      }))
    corrupt();
  const bool gray = header.color_type == PNG_COLOR_TYPE_GRAY;

  const char* problem = nullptr;
  int channels = 1;
  const auto choose_transforms = [&] {
    if (want == Want::kGray16) {
      if (!gray)
        problem = "expected a single-channel (grayscale) PNG";
      else if (header.bit_depth != 16)
        problem = "expected 16 bits per pixel";
      else
        png_set_swap(png);  // PNG is big-endian
    } else if (want == Want::kGrayAny) {
      if (!gray)
        problem = "expected a single-channel (grayscale) PNG";
      else if (header.bit_depth == 16)
        png_set_swap(png);
      else if (header.bit_depth < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    } else {
      channels = 3;
      if (header.bit_depth == 16) png_set_strip_16(png);
      if (header.color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
      if (gray || header.color_type == PNG_COLOR_TYPE_GRAY_ALPHA) {
        if (header.bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
        png_set_gray_to_rgb(png);
      }
      png_set_strip_alpha(png);
    }
  };
  if (!guarded(png, choose_transforms)) corrupt();
  if (problem) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw IoError(path + ": " + problem + " (file has color type " + std::to_string(header.color_type) + ", " +
                  std::to_string(header.bit_depth) + " bits)");
  }
  if (header.width == 0 || header.height == 0 || header.width > 65535 || header.height > 65535) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw IoError(path + ": implausible PNG size");
  }
  if (!guarded(png, [&] { png_read_update_info(png, info); })) corrupt();
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  // Deflate packs at most 1032 bytes into one: a size no file this long can hold is refused before
  // a buffer is sized by it (a 100-byte file claiming 65535 x 65535).
  const long position = std::ftell(file.get());
  std::fseek(file.get(), 0, SEEK_END);
  const std::size_t file_bytes = std::size_t(std::max(0L, std::ftell(file.get())));
  std::fseek(file.get(), position, SEEK_SET);
  if ((row_bytes + 1) * header.height > 1032 * file_bytes + 4096) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw IoError(path + ": PNG claims " + std::to_string(header.width) + " x " + std::to_string(header.height) +
                  " pixels, more than its " + std::to_string(file_bytes) + " bytes can hold");
  }
  const bool widen = want == Want::kGrayAny && header.bit_depth <= 8;  // 8-bit labels into uint16

  Image<T> image;
  image.width = int(header.width);
  image.height = int(header.height);
  image.channels = channels;
  image.data.resize(std::size_t(header.width) * header.height * channels);
  std::vector<unsigned char> staging(widen ? row_bytes * header.height : 0);
  std::vector<png_bytep> rows(header.height);
  for (png_uint_32 y = 0; y < header.height; ++y)
    rows[y] = widen ? staging.data() + y * row_bytes
                    : reinterpret_cast<png_bytep>(image.data.data() + std::size_t(y) * header.width * channels);
  if (!guarded(png, [&] {
        png_read_image(png, rows.data());
        png_read_end(png, nullptr);
      }))
    corrupt();
  png_destroy_read_struct(&png, &info, nullptr);
  if (widen)
    for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = staging[i];
  return image;
}

template <class T>
void write_png_impl(const std::string& path, const Image<T>& image, int bit_depth) {
  if (image.width <= 0 || image.height <= 0 ||
      image.data.size() != std::size_t(image.width) * image.height * image.channels)
    throw InvalidArgument(path + ": cannot write an image of " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + "x" + std::to_string(image.channels) + " with " +
                          std::to_string(image.data.size()) + " samples");
  if (image.channels != 1 && image.channels != 3)
    throw InvalidArgument(path + ": PNG writer takes 1 or 3 channels, not " + std::to_string(image.channels));
  File file = open_file(path, "wb");
  ErrorContext context;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &context, on_error, on_warning);
  if (!png) throw IoError(path + ": out of memory creating the PNG writer");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw IoError(path + ": out of memory creating the PNG writer");
  }
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y)
    rows[y] = const_cast<png_bytep>(
        reinterpret_cast<const unsigned char*>(image.data.data() + std::size_t(y) * image.width * image.channels));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw IoError(path + ": cannot write PNG (" + context.message + ")");
  }
  png_init_io(png, file.get());
  png_set_compression_level(png, 3);  // fast; depth images compress well anyway
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), bit_depth,
               image.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0) throw IoError(path + ": write failed (" + std::strerror(errno) + ")");
}

}  // namespace

Image16 read_png_gray16(const std::string& path) { return read_png<std::uint16_t>(path, Want::kGray16); }
Image16 read_png_labels(const std::string& path) { return read_png<std::uint16_t>(path, Want::kGrayAny); }
Image8 read_png_rgb8(const std::string& path) { return read_png<std::uint8_t>(path, Want::kRgb8); }

void write_png(const std::string& path, const Image16& image) {
  if (image.channels != 1) throw InvalidArgument(path + ": 16-bit PNGs are written with one channel");
  write_png_impl(path, image, 16);
}
void write_png(const std::string& path, const Image8& image) { write_png_impl(path, image, 8); }

}  // namespace tablegrasp::io
