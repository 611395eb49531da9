<?xml version="1.0"?>
<package format="2">
  <name>tablegrasp_msgs</name>
  <version>0.2.0</version>
  <description>Messages and services of the tablegrasp ROS node: support surface, objects, tracks, grasps.</description>
  <maintainer email="dev@tablegrasp.invalid">tablegrasp</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
