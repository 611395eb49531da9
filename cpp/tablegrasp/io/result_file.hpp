#pragma once
// The result JSON that the CLI, the Python module and the ROS node write alike (schema:
// docs/formats.md): one frame's segmentation, optionally its planned grasps, and the tracks.
#include <string>
#include <vector>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::io {

// The segmentation: plane (hull in 3D, open edges), objects, camera pose, image, timings.
std::string result_to_json(const SegmentationResult& result);
// The same plus "grasps" (every feasible grasp, per object best first, the chosen one flagged, with
// its waypoints), "grasp_planning" (per object: counts, rejections per filter, reason), "robot" and
// the planner's timings. `plans` are the planner's answers for this frame.
std::string result_to_json(const SegmentationResult& result, const grasping::GraspPlanner& planner,
                           const std::vector<grasping::ObjectGrasps>& plans);
void write_result_json(const std::string& path, const SegmentationResult& result);
void write_result_json(const std::string& path, const SegmentationResult& result, const grasping::GraspPlanner& planner,
                       const std::vector<grasping::ObjectGrasps>& plans);

// One frame's tracks (confirmed and coasting; tentative ones are left out) with the id of the
// object of `objects` that updated each, as `tablegrasp track --out` writes them.
std::string tracks_to_json(int frame, const std::vector<tracking::Track>& tracks,
                           const std::vector<perception::ObjectSegment>& objects);
void write_tracks_json(const std::string& path, int frame, const std::vector<tracking::Track>& tracks,
                       const std::vector<perception::ObjectSegment>& objects);

}  // namespace tablegrasp::io
