// The README's C++ example: segment one frame and print its objects.
// Usage: segment_frame FRAME_depth.png FRAME_camera.json
#include <cstdio>
#include <exception>

#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DEPTH.png CAMERA.json\n", argv[0]);
    return 2;
  }
  try {
    tablegrasp::Camera camera = tablegrasp::io::read_camera_json(argv[2]);
    tablegrasp::DepthImage depth = tablegrasp::io::read_depth_png(argv[1], camera);
    tablegrasp::Pipeline pipeline;  // keep it: it reuses its buffers frame to frame
    const tablegrasp::SegmentationResult& r = pipeline.segment(depth, camera);
    if (r.plane.found)
      for (const auto& object : r.objects)
        std::printf("object %d at %.3f %.3f %.3f, %.3f m high\n", object.id, object.centroid.x(), object.centroid.y(),
                    object.centroid.z(), object.height_m);
    else
      std::printf("no support plane: %s\n", r.plane.reason.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
