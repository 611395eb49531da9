#include "report.hpp"

#include <cmath>
#include <iomanip>

#include "tablegrasp/core/math.hpp"

namespace tablegrasp::app {

void print_segmentation_summary(const SegmentationResult& r, std::ostream& out) {
  out << std::fixed << std::setprecision(3);
  if (r.pose_estimated) out << "camera pose: estimated from the support plane\n";
  if (!r.plane.found) {
    out << "plane: not found (" << r.plane.reason << ")\n";
  } else {
    const Vec3d& n = r.plane.plane.normal;
    out << "plane: height " << r.plane.height_m << " m, normal [" << n.x() << ", " << n.y() << ", " << n.z() << "], "
        << r.plane.num_inliers << " inliers, hull of " << r.plane.hull.size() << " vertices\n";
  }
  for (std::size_t k = 1; k < r.planes.size(); ++k)
    out << "surface " << k << ": height " << r.planes[k].height_m << " m, " << r.planes[k].num_inliers
        << " inliers, hull of " << r.planes[k].hull.size() << " vertices\n";
  out << "objects: " << r.objects.size() << "\n";
  for (const auto& o : r.objects) {
    out << "  " << o.id << ": " << o.pixels.size() << " points at [" << o.centroid.x() << ", " << o.centroid.y() << ", "
        << o.centroid.z() << "] m, " << o.extent_m.x() << " x " << o.extent_m.y() << " x " << o.extent_m.z() << " m";
    out << (o.surface > 0 ? " on surface " + std::to_string(o.surface) : "") << "\n";
  }
  out << "time (one cold frame; see tablegrasp bench): " << std::setprecision(2) << r.timing.total_ms << " ms (cloud "
      << r.timing.cloud_ms << ", normals " << r.timing.normals_ms << ", plane " << r.timing.plane_ms << ", objects "
      << r.timing.objects_ms << ")\n";
}

void print_grasp_summary(const std::vector<grasping::ObjectGrasps>& plans, std::ostream& out) {
  using namespace grasping;
  out << std::fixed << std::setprecision(3) << "grasps:\n";
  for (const ObjectGrasps& plan : plans) {
    out << "  object " << plan.object_id << ": ";
    if (const GraspCandidate* c = plan.chosen()) {
      const Vec3d p = c->pose.translation(), x = c->pose.linear().col(0);
      out << grasp_type_name(c->type) << " grasp, " << arm_name(c->arm) << " arm, at [" << p.x() << ", " << p.y()
          << ", " << p.z() << "] m, yaw " << std::setprecision(0) << rad_to_deg(std::atan2(x.y(), x.x()))
          << " deg, width " << std::setprecision(3) << c->width_m << " m, score " << c->score << " ("
          << plan.ranked.size() << " feasible of " << plan.candidates.size() << ")\n";
    } else {
      out << "no grasp: " << plan.reason << " (" << plan.candidates.size() << " candidates";
      for (int r = 1; r < kNumRejections; ++r)
        if (plan.rejections[std::size_t(r)])
          out << ", " << rejection_name(Rejection(r)) << " " << plan.rejections[std::size_t(r)];
      out << ")\n";
    }
  }
}

}  // namespace tablegrasp::app
