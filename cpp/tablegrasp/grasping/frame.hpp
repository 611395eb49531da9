#pragma once
// What the grasp planner needs of a segmented frame, from any segmentation: the organized cloud in
// the robot's base frame, the support plane, the objects with their pixels, the label image and
// (optionally) every point's height above the plane. Pipeline::grasp_frame() gives one ready-made;
// a user with their own segmentation fills it by hand (perception::ObjectExtractor::describe gives
// an object's shape from its pixels). The big arrays are views: the planner copies what it keeps in set_frame(), so the
// frame's owner may reuse its buffers afterwards.
#include <cstdint>

#include "tablegrasp/core/view.hpp"
#include "tablegrasp/perception/objects.hpp"
#include "tablegrasp/perception/support_plane.hpp"

namespace tablegrasp::grasping {

struct Frame {
  int width = 0, height = 0;                // image size; the views below are width x height
  View<Vec3f> points;                       // base frame, row-major, metres; NaN where no depth
  View<std::uint16_t> labels;               // per pixel: 0 none, else the id of an object below
  View<float> heights;                      // per pixel: signed distance to the plane (empty: computed)
  perception::SupportPlane plane;           // base frame, normal up; not found: no obstacles (a copy: small)
  View<perception::ObjectSegment> objects;  // ids 1..65535, pixels row-major indices into points
};

}  // namespace tablegrasp::grasping
