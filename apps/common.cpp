#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/params_file.hpp"
#include "tablegrasp/io/pcd.hpp"

namespace tablegrasp::app {

void add_param_options(CLI::App& command, ParamOptions& options) {
  command.add_option("--params", options.params_file, "parameter file (YAML or JSON); see --dump-params for the keys");
  command.add_option("--set", options.set, "override one parameter: section.name=value (JSON value), repeatable");
  command.add_flag("--dump-params", options.dump_params, "print the effective parameters as JSON and exit");
}

bool resolve_params(const ParamOptions& options, AppParams& params) {
  const auto visit = [&params](ParamVisitor& v) { params.visit(v); };
  if (!options.params_file.empty()) io::load_params_file(options.params_file, visit);
  for (const std::string& assignment : options.set) io::apply_param_assignment(assignment, visit);
  params.validate();
  if (options.dump_params) {
    std::cout << io::params_to_json(visit);
    return true;
  }
  return false;
}

void add_input_options(CLI::App& command, InputOptions& options) {
  command.add_option("--depth", options.depth_file,
                     "depth image: 16-bit PNG, units given by the camera's depth_scale_m");
  command.add_option("--camera", options.camera_file,
                     "camera file: JSON (intrinsics, depth_scale_m, optional T_base_camera) or a ROS camera_info YAML");
  command.add_option("--pcd", options.pcd_file,
                     "organized PCD cloud instead of --depth/--camera (camera at the origin)");
  command
      .add_option("--pose", options.pose,
                  "camera pose T_base_camera: x y z (m) qw qx qy qz; overrides the camera file's")
      ->expected(7);
  command.add_flag("--estimate-pose", options.estimate_pose,
                   "ignore the camera file's T_base_camera and estimate the pose from the support surface, as for a "
                   "camera of unknown mounting");
}

Frame load_frame(const InputOptions& options) {
  Frame frame;
  const bool has_pcd = !options.pcd_file.empty();
  if (has_pcd == (!options.depth_file.empty() || !options.camera_file.empty()))
    throw InvalidArgument("give either --depth and --camera, or --pcd");
  if (options.estimate_pose && !options.pose.empty()) throw InvalidArgument("give either --pose or --estimate-pose");
  std::optional<Pose> pose;
  if (!options.pose.empty()) {
    const auto& p = options.pose;
    pose = make_pose(Vec3d(p[0], p[1], p[2]), Eigen::Vector4d(p[3], p[4], p[5], p[6]), "--pose");
  }
  if (has_pcd) {
    frame.name = options.pcd_file;
    const io::PcdCloud pcd = io::read_pcd(options.pcd_file);
    frame.cloud = io::to_organized_cloud(pcd);
    frame.camera.intrinsics = io::estimate_intrinsics(pcd);
    frame.camera.T_base_camera = pose;
    return frame;
  }
  if (options.depth_file.empty() || options.camera_file.empty())
    throw InvalidArgument("--depth needs --camera, and --camera needs --depth");
  frame.name = options.depth_file;
  frame.camera = io::read_camera_file(options.camera_file);
  if (pose || options.estimate_pose) frame.camera.T_base_camera = pose;
  frame.depth = io::read_depth_png(options.depth_file, frame.camera);
  return frame;
}

int run_command(const std::string& name, const std::function<void()>& body) {
  try {
    body();
    return 0;
  } catch (const Error& e) {
    std::cerr << "tablegrasp " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CLI::Error& e) {
    std::cerr << "tablegrasp " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "tablegrasp " << name << ": unexpected error: " << e.what() << "\n";
    return 1;
  }
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(values.size() / 2), values.end());
  return values[values.size() / 2];
}

}  // namespace tablegrasp::app
