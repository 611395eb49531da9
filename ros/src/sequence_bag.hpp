#pragma once
// A depth sequence (sequence.json or TUM folder, io::read_sequence) written as a ROS bag: depth
// images and camera_info as a camera driver publishes them, and tf (odom -> base -> camera) as a
// robot does, so the node can replay it. No ROS types here: the C++20 CLI calls it.
#include <string>

namespace tablegrasp::ros_bridge {

struct SequenceBagOptions {
  std::string depth_topic = "/camera/depth/image_raw";
  std::string info_topic = "/camera/depth/camera_info";
  std::string points_topic = "/camera/depth/points";
  bool cloud = false;  // write organized PointCloud2 frames (camera frame) instead of depth images
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string camera_frame = "camera_depth_optical_frame";
  double start_time_s = 1.0e9;  // stamp of time 0 (ROS time 0 means "latest" to tf, so never use it)
  double frame_rate_hz = 0.0;   // > 0: frame k at k / rate instead of the sequence's times
};

struct SequenceBagSummary {
  int frames = 0;
  bool camera_pose = false;  // base -> camera transforms written (the camera files have a pose)
  bool odometry = false;     // odom -> base transforms written (the sequence has odometry)
  double duration_s = 0.0;
};

// Writes `dir`'s frames to the bag `out`. Throws IoError / InvalidArgument naming the file.
SequenceBagSummary write_sequence_bag(const std::string& dir, const std::string& out,
                                      const SequenceBagOptions& options = {});

}  // namespace tablegrasp::ros_bridge
