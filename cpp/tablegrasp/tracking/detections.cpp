#include "tablegrasp/tracking/detections.hpp"

namespace tablegrasp::tracking {

void detections_of(const std::vector<perception::ObjectSegment>& objects, std::vector<Detection>& out) {
  out.clear();
  for (const auto& o : objects) out.push_back(detection_of_box(o.box_pose, o.extent_m));
}

std::vector<Detection> detections_of(const std::vector<perception::ObjectSegment>& objects) {
  std::vector<Detection> out;
  detections_of(objects, out);
  return out;
}

}  // namespace tablegrasp::tracking
