#pragma once
// Pinhole camera of a depth sensor. Optical frame: z forward, x right, y down.
#include <optional>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp {

struct CameraIntrinsics {
  int width = 0;              // pixels
  int height = 0;             // pixels
  double fx = 0.0, fy = 0.0;  // focal lengths, pixels
  double cx = 0.0, cy = 0.0;  // principal point, pixels

  // Throws InvalidArgument for a zero-sized image, non-positive or non-finite focal lengths, or a
  // non-finite principal point.
  void validate() const;
};

struct Camera {
  CameraIntrinsics intrinsics;
  double depth_scale_m = 0.001;  // metres per unit of a 16-bit depth image
  // Camera pose in the base frame (x forward, y left, z up). Absent when the data set was recorded
  // without robot kinematics; perception then estimates it from the scene.
  std::optional<Pose> T_base_camera;

  void validate() const;
};

}  // namespace tablegrasp
