// tablegrasp to-bag: a depth sequence as a ROS bag (depth images, camera_info, tf) to replay
// through the ROS node.
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "tablegrasp/core/errors.hpp"
#ifdef TABLEGRASP_WITH_ROS
#include "sequence_bag.hpp"
#endif

namespace tablegrasp::app {
namespace {

struct ToBagOptions {
  std::string dir, out;
  double start_time_s = 0, frame_rate_hz = 0;
  bool cloud = false;
};

void run_to_bag(const ToBagOptions& options) {
#ifdef TABLEGRASP_WITH_ROS
  ros_bridge::SequenceBagOptions bag;
  if (options.start_time_s != 0) bag.start_time_s = options.start_time_s;
  bag.frame_rate_hz = options.frame_rate_hz;
  bag.cloud = options.cloud;
  const ros_bridge::SequenceBagSummary s = ros_bridge::write_sequence_bag(options.dir, options.out, bag);
  std::cout << options.out << ": " << s.frames << " frames over " << std::setprecision(3) << s.duration_s << " s on "
            << (bag.cloud ? bag.points_topic : bag.depth_topic + " and " + bag.info_topic)
            << "; tf: " << (s.odometry ? bag.odom_frame + " -> " + bag.base_frame : std::string("no odometry"))
            << (s.camera_pose ? ", " + bag.base_frame + " -> " + bag.camera_frame : std::string(", no camera pose"))
            << "\n";
#else
  (void)options;
  throw InvalidArgument("this tablegrasp was built without ROS (scripts/setup installs it; then rebuild)");
#endif
}

}  // namespace

std::function<int()> add_to_bag_command(CLI::App& app) {
  auto options = std::make_shared<ToBagOptions>();
  CLI::App* command = app.add_subcommand(
      "to-bag", "write a sequence (sequence.json or TUM folder) as a ROS bag: depth, camera_info, tf");
  command->add_option("--dir", options->dir, "the sequence folder")->required();
  command->add_option("--out", options->out, "the bag to write")->required();
  command->add_option("--start-time", options->start_time_s, "ROS time of the first frame, seconds (default 1e9)");
  command->add_option("--frame-rate", options->frame_rate_hz,
                      "stamp frame k at k / RATE seconds instead of the sequence's times");
  command->add_flag("--cloud", options->cloud, "organized PointCloud2 frames (camera frame) instead of depth images");
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("to-bag", [&] { run_to_bag(*options); });
  };
}

}  // namespace tablegrasp::app
