// tablegrasp bench: the pipeline run many times on one frame; medians per stage.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"

namespace tablegrasp::app {
namespace {

struct BenchOptions {
  ParamOptions params;
  InputOptions input;
  int repeat = 200;
};

void run_bench(const BenchOptions& options) {
  AppParams params;
  if (resolve_params(options.params, params)) return;
  if (options.repeat < 1 || options.repeat > 1000000) throw InvalidArgument("--repeat must be in [1, 1000000]");
  const Frame frame = load_frame(options.input);
  Pipeline pipeline(params.pipeline);
  const auto once = [&]() -> const SegmentationResult& {
    return frame.depth ? pipeline.segment(*frame.depth, frame.camera)
                       : pipeline.segment_cloud(*frame.cloud, frame.camera.T_base_camera, frame.camera.intrinsics.fx);
  };
  for (int k = 0; k < 5; ++k) once();  // warm-up: buffers sized, caches filled
  std::vector<double> cloud, normals, pose, plane, objects, total;
  for (int k = 0; k < options.repeat; ++k) {
    const StageTimings& t = once().timing;
    cloud.push_back(t.cloud_ms), normals.push_back(t.normals_ms), pose.push_back(t.pose_ms);
    plane.push_back(t.plane_ms), objects.push_back(t.objects_ms), total.push_back(t.total_ms);
  }
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "stage_ms_median cloud " << median(cloud) << "\n";
  std::cout << "stage_ms_median normals " << median(normals) << "\n";
  if (!frame.camera.T_base_camera) std::cout << "stage_ms_median pose " << median(pose) << "\n";
  std::cout << "stage_ms_median plane " << median(plane) << "\n";
  std::cout << "stage_ms_median objects " << median(objects) << "\n";
  std::cout << "total_ms_median " << median(total) << "\n";
}

}  // namespace

std::function<int()> add_bench_command(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* command = app.add_subcommand("bench", "time the pipeline on one frame: median milliseconds per stage");
  add_input_options(*command, options->input);
  command->add_option("--repeat", options->repeat, "timed runs after a warm-up")->capture_default_str();
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("bench", [&] { run_bench(*options); });
  };
}

}  // namespace tablegrasp::app
