#pragma once
// What the grasp planner needs of a segmented frame, from any segmentation: the organized cloud in
// the robot's base frame, the support plane, the objects with their pixels, the label image and
// (optionally) every point's height above the plane. Pipeline::grasp_frame() gives one ready-made;
// a user with their own segmentation fills it by hand (perception::ObjectExtractor::describe gives
// an object's shape from its pixels; LabelledFrame below does it from a label image). The big
// arrays are views: the planner copies what it keeps in set_frame(), so the frame's owner may
// reuse its buffers afterwards.
#include <cstdint>
#include <optional>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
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

// A frame from a segmentation made elsewhere, owning its data: the organized points in the base
// frame (NaN where there is no depth), a label image (0 none, i > 0 the pixels of object i) and
// the support plane (normal up). Each object's shape is described from its pixels with depth
// (perception::ObjectExtractor::describe); the plane's height is taken under the objects' mean
// centroid unless given. Throws InvalidArgument for sizes that do not match or a plane that is not
// horizontal enough to stand on (normal z < 0.5).
class LabelledFrame {
 public:
  LabelledFrame(int width, int height, std::vector<Vec3f> points, std::vector<std::uint16_t> labels,
                const perception::Plane& plane, std::optional<double> plane_height_m = std::nullopt);
  Frame view() const;  // for GraspPlanner::set_frame
  const std::vector<perception::ObjectSegment>& objects() const { return objects_; }
  const perception::SupportPlane& plane() const { return plane_; }

 private:
  OrganizedCloud cloud_;
  std::vector<std::uint16_t> labels_;
  perception::SupportPlane plane_;
  std::vector<perception::ObjectSegment> objects_;
};

}  // namespace tablegrasp::grasping
