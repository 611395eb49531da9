// tablegrasp info: what a depth file and camera file (or a PCD) contain.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "tablegrasp/core/math.hpp"

namespace tablegrasp::app {
namespace {

struct InfoOptions {
  ParamOptions params;
  InputOptions input;
};

void run_info(const InfoOptions& options) {
  AppParams params;
  if (resolve_params(options.params, params)) return;
  const Frame frame = load_frame(options.input);
  const auto& k = frame.camera.intrinsics;
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "file:          " << frame.name << "\n";
  std::cout << "size:          " << k.width << "x" << k.height << " px\n";
  std::cout << "intrinsics:    fx " << k.fx << " fy " << k.fy << " cx " << k.cx << " cy " << k.cy << " px"
            << (frame.cloud ? " (estimated from the points)" : "") << "\n";
  if (frame.depth) {
    const DepthStats stats = depth_stats(*frame.depth);
    std::cout << "encoding:      " << (frame.depth->encoding() == DepthEncoding::kUint16 ? "uint16" : "float32")
              << ", depth scale " << std::setprecision(6) << frame.depth->depth_scale_m() << " m/unit\n"
              << std::setprecision(3);
    std::cout << "valid pixels:  " << stats.num_valid << " of " << stats.num_pixels << " ("
              << 100.0 * stats.valid_fraction() << " %)\n";
    std::cout << "depth range:   " << stats.min_m << " .. " << stats.max_m << " m, median " << stats.median_m << " m\n";
  } else {
    const OrganizedCloud& cloud = *frame.cloud;
    float lo = INFINITY, hi = -INFINITY;
    for (float d : cloud.depth_m)
      if (d == d) lo = std::min(lo, d), hi = std::max(hi, d);
    std::cout << "valid points:  " << cloud.num_valid << " of " << cloud.size() << " ("
              << 100.0 * cloud.num_valid / std::max(1, cloud.size()) << " %)\n";
    if (cloud.num_valid) std::cout << "depth range:   " << lo << " .. " << hi << " m\n";
  }
  if (frame.camera.T_base_camera) {
    const Vec3d t = frame.camera.T_base_camera->translation();
    const Vec3d optical_axis = frame.camera.T_base_camera->linear().col(2);
    std::cout << "camera pose:   position " << t.transpose() << " m, looking "
              << rad_to_deg(std::asin(std::clamp(-optical_axis.z(), -1.0, 1.0))) << " deg down\n";
  } else {
    std::cout << "camera pose:   unknown (estimated from the scene by segment)\n";
  }
}

}  // namespace

std::function<int()> add_info_command(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* command = app.add_subcommand("info", "print what a depth image and camera file (or a PCD) contain");
  add_input_options(*command, options->input);
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("info", [&] { run_info(*options); });
  };
}

}  // namespace tablegrasp::app
