// The PNG readers on any bytes: a 16-bit depth or label image, an 8-bit one widened, or a clear error.
#include "fuzz_common.hpp"
#include "tablegrasp/io/png.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  const std::string path = fuzz::write_input(data, size, "input.png");
  fuzz::refused_or_done([&] {
    const Image16 image = io::read_png_gray16(path);
    if (image.data.size() != std::size_t(image.width) * image.height * image.channels) __builtin_trap();
  });
  fuzz::refused_or_done([&] { io::read_png_labels(path); });
  return 0;
}
