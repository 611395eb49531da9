#pragma once
// PCD files as PCL writes them (ASCII, binary, binary_compressed). Fields x y z are required;
// rgb/rgba and label are kept when present. Organized clouds keep width x height.
#include <cstdint>
#include <string>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/types.hpp"

namespace tablegrasp::io {

struct PcdCloud {
  int width = 0, height = 0;
  std::vector<Vec3f> points;            // sensor frame as stored; NaN when invalid
  std::vector<std::uint32_t> rgba;      // packed 0xAARRGGBB as PCL stores it; empty when absent
  std::vector<std::uint32_t> labels;    // empty when absent
  Pose sensor_pose = Pose::Identity();  // the VIEWPOINT line
};

PcdCloud read_pcd(const std::string& path);
// Binary PCD with x y z (and rgb, label when present).
void write_pcd(const std::string& path, const PcdCloud& cloud);

// The cloud as an organized cloud with the camera at the origin of the base frame: points in the
// sensor frame, depth = z. Throws InvalidArgument for an unorganized cloud (height 1).
OrganizedCloud to_organized_cloud(const PcdCloud& cloud);

// Pinhole intrinsics that best explain an organized cloud's points (least squares of the pixel
// coordinates against x/z and y/z). Throws InvalidArgument when too few points are valid.
CameraIntrinsics estimate_intrinsics(const PcdCloud& cloud);

}  // namespace tablegrasp::io
