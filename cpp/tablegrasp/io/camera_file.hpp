#pragma once
// The camera file the CLI reads (JSON):
//   {"width":640,"height":480,"fx":525,"fy":525,"cx":319.5,"cy":239.5,"depth_scale_m":0.001,
//    "T_base_camera":{"position":[x,y,z],"orientation_wxyz":[w,x,y,z]}}
// T_base_camera may be absent (pose unknown). A ROS camera_info YAML gives the intrinsics only.
#include <string>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"

namespace tablegrasp::io {

Camera read_camera_json(const std::string& path);
void write_camera_json(const std::string& path, const Camera& camera);
std::string camera_to_json_string(const Camera& camera);

// ROS sensor_msgs/CameraInfo as YAML (camera_calibration's format: image_width, image_height,
// camera_matrix.data). depth_scale_m is the Kinect/OpenNI default, the pose is left unknown.
Camera read_camera_info_yaml(const std::string& path);

// Reads a camera file by extension: .yaml/.yml as camera_info, anything else as camera JSON.
Camera read_camera_file(const std::string& path);

// A 16-bit depth PNG read with the camera's depth scale. Throws when the size differs from the camera.
DepthImage read_depth_png(const std::string& path, const Camera& camera);
void write_depth_png(const std::string& path, const DepthImage& depth);  // 16-bit; float in mm

}  // namespace tablegrasp::io
