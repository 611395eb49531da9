// The camera readers on any bytes: the camera JSON and the ROS camera_info YAML (one file, both
// readers), and the depth PNG check against what they read.
#include "fuzz_common.hpp"
#include "tablegrasp/io/camera_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  const std::string json = fuzz::write_input(data, size, "camera.json");
  const std::string yaml = fuzz::write_input(data, size, "camera_info.yaml");
  for (const std::string& path : {json, yaml})
    fuzz::refused_or_done([&] {
      const Camera camera = io::read_camera_file(path);
      camera.validate();  // what a reader returns is valid
    });
  return 0;
}
