// sequence.json on any bytes: a list of frames with their files and poses, or a clear error.
#include <filesystem>

#include "fuzz_common.hpp"
#include "tablegrasp/io/sequence_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  static const std::string dir = [] {
    const std::string d = fuzz::input_path("sequence");
    std::filesystem::create_directories(d);
    return d;
  }();
  std::ofstream(dir + "/sequence.json", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  fuzz::refused_or_done([&] {
    for (const io::SequenceEntry& e : io::read_sequence(dir))
      if (e.depth.empty() || e.camera.empty()) __builtin_trap();
  });
  return 0;
}
