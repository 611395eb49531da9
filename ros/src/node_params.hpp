#pragma once
// The node's parameters: its own (topics, frames, when to plan) and every tablegrasp parameter as
// a private ROS parameter under the names of the CLI's parameter files (~support_plane/max_tilt_deg).
// Defaults, ranges and error messages are the library's: the ROS parameters go through the same
// reader as a parameter file.
#include <ros/node_handle.h>

#include <string>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::ros_bridge {

// The node's own settings (not tablegrasp parameters).
struct NodeOptions {
  std::string input = "depth";  // "depth": image_raw + camera_info; "cloud": an organized PointCloud2
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  bool plan_every_frame = false;  // plan grasps for every frame (else only on ~plan_grasps)
  double tf_timeout_s = 0.1;      // wait this long (wall clock) for a frame's transforms
  int queue_size = 5;             // input messages buffered while a frame is processed
};

// The library's parameters the node uses. The robot is a preset (~robot: cosero) or a preset with
// overrides (~robot: {preset: single_arm, max_reach_m: 0.8}).
struct LibraryParams {
  PipelineParams pipeline;
  tracking::TrackerParams tracker;
  grasping::RobotParams robot;
  grasping::GraspParams grasping;

  // Every section but the robot's, under the parameter files' names.
  void visit(ParamVisitor& v);
  void validate() const;
};

// Reads the node's private parameters. Throws InvalidArgument naming a bad or unknown one.
void read_node_params(const ros::NodeHandle& private_node, NodeOptions& options, LibraryParams& params);

// The default parameter file (ros/config/tablegrasp.yaml), for rosparam load: every parameter with
// its default and meaning, generated from the structs.
std::string default_params_yaml();

}  // namespace tablegrasp::ros_bridge
