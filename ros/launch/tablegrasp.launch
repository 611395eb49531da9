<!-- tablegrasp on a depth camera. Point the camera arguments at your driver's topics, e.g.
       roslaunch tablegrasp.launch depth:=/camera/depth/image_rect_raw info:=/camera/depth/camera_info
     and for an organized cloud instead:  input:=cloud points:=/camera/depth/points -->
<launch>
  <arg name="depth" default="camera/depth/image_raw"/>
  <arg name="info" default="camera/depth/camera_info"/>
  <arg name="points" default="camera/depth/points"/>
  <arg name="input" default="depth"/>
  <arg name="robot" default="cosero"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="plan_every_frame" default="false"/>
  <arg name="params" default="$(dirname)/../config/tablegrasp.yaml"/>
  <arg name="rviz" default="false"/>

  <node name="tablegrasp" pkg="tablegrasp" type="tablegrasp_node" output="screen">
    <rosparam command="load" file="$(arg params)"/>
    <param name="input" value="$(arg input)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="plan_every_frame" value="$(arg plan_every_frame)"/>
    <remap from="camera/depth/image_raw" to="$(arg depth)"/>
    <remap from="camera/depth/camera_info" to="$(arg info)"/>
    <remap from="camera/depth/points" to="$(arg points)"/>
  </node>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(dirname)/../rviz/tablegrasp.rviz"/>
</launch>
