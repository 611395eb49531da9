// tablegrasp_node: support surface, tracked objects and grasps from a depth camera, as ROS topics.
//   tablegrasp_node [__name:=NAME] [_param:=value ...]   (see ros/README section in the README)
//   tablegrasp_node --print-params                       the default parameter file (YAML)
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "node.hpp"
#include "node_params.hpp"
#include "tablegrasp/core/errors.hpp"

int main(int argc, char** argv) {
  using namespace tablegrasp::ros_bridge;
  if (argc > 1 && std::strcmp(argv[1], "--print-params") == 0) {
    std::cout << default_params_yaml();
    return 0;
  }
  ros::init(argc, argv, "tablegrasp");
  ros::NodeHandle node, private_node("~");
  NodeOptions options;
  LibraryParams params;
  try {
    read_node_params(private_node, options, params);
  } catch (const tablegrasp::Error& e) {
    ROS_FATAL("tablegrasp: %s", e.what());
    return 2;
  }
  TablegraspNode tablegrasp(node, private_node, options, params);
  ros::spin();
  std::cout << tablegrasp.statistics() << std::endl;
  return 0;
}
