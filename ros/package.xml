<?xml version="1.0"?>
<package format="2">
  <name>tablegrasp</name>
  <version>0.2.0</version>
  <description>tablegrasp_node: support surface, tracked objects and grasps from a depth camera.</description>
  <maintainer email="dev@tablegrasp.invalid">tablegrasp</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>message_filters</depend>
  <depend>tablegrasp_msgs</depend>
</package>
