#pragma once
// An organized point cloud: one point per depth pixel, in the base frame, row-major. Invalid
// pixels stay in place with NaN coordinates and NaN depth, so image neighbours stay neighbours.
#include <limits>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/thread_pool.hpp"
#include "tablegrasp/core/types.hpp"

namespace tablegrasp {

struct OrganizedCloud {
  int width = 0, height = 0;
  std::vector<Vec3f> points;        // base frame, metres; NaN when invalid
  std::vector<float> depth_m;       // depth along the optical axis, metres; NaN when invalid
  Vec3d viewpoint = Vec3d::Zero();  // camera centre in the base frame
  int num_valid = 0;

  int size() const { return width * height; }
  bool valid(int index) const { return depth_m[index] == depth_m[index]; }  // false for NaN
};

// Back-projects every pixel into the base frame: p_base = T_base_camera * (z (u-cx)/fx, z (v-cy)/fy, z).
// Reuses `cloud`'s buffers, so a stream of same-sized frames allocates nothing. Throws
// InvalidArgument when the image size differs from the intrinsics or the pose is not rigid. With a
// pool, row bands run on its threads.
void back_project(const DepthImage& depth, const CameraIntrinsics& intrinsics, const Pose& T_base_camera,
                  OrganizedCloud& cloud, ThreadPool* pool = nullptr);

}  // namespace tablegrasp
