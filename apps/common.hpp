#pragma once
// What the subcommands share: parameter options, input loading, error reporting, the median.
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app_params.hpp"
#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/organized_cloud.hpp"

namespace tablegrasp::app {

// Exit codes: 0 success, 2 bad input (a clear one-line message), 1 anything unexpected.
constexpr int kExitBadInput = 2;

struct ParamOptions {
  std::string params_file;
  bool dump_params = false;
  std::vector<std::string> set;  // --set section.name=value overrides
};
void add_param_options(CLI::App& command, ParamOptions& options);
// Defaults, then the file, then --set overrides; validated. Prints and returns true for --dump-params.
bool resolve_params(const ParamOptions& options, AppParams& params);

// A frame to work on: a depth PNG with its camera file, or an organized PCD.
struct InputOptions {
  std::string depth_file, camera_file, pcd_file;
  std::vector<double> pose;    // x y z qw qx qy qz, for a camera_info YAML or to override the file's pose
  bool estimate_pose = false;  // ignore the camera file's pose: the pipeline estimates it
};
void add_input_options(CLI::App& command, InputOptions& options);

struct Frame {
  std::string name;
  Camera camera;                        // for a PCD: intrinsics estimated from the points, pose identity
  std::optional<DepthImage> depth;      // absent for a PCD input
  std::optional<OrganizedCloud> cloud;  // present for a PCD input (camera at the origin)
};
Frame load_frame(const InputOptions& options);

// The median (the upper one of an even count); NaN for none.
double median(std::vector<double> values);

// Runs `body`, turning library errors into "tablegrasp CMD: error: ..." and the exit codes above.
int run_command(const std::string& name, const std::function<void()>& body);

}  // namespace tablegrasp::app
