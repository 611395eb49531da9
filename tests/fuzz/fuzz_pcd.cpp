// The PCD reader (ascii, binary, binary_compressed) on any bytes, then what the CLI does with an
// organized cloud: the cloud and the intrinsics that explain it.
#include "fuzz_common.hpp"
#include "tablegrasp/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  const std::string path = fuzz::write_input(data, size, "input.pcd");
  fuzz::refused_or_done([&] {
    const io::PcdCloud cloud = io::read_pcd(path);
    if (cloud.points.size() != std::size_t(cloud.width) * std::size_t(cloud.height)) __builtin_trap();
    fuzz::refused_or_done([&] { io::to_organized_cloud(cloud); });
    fuzz::refused_or_done([&] { io::estimate_intrinsics(cloud).validate(); });
  });
  return 0;
}
