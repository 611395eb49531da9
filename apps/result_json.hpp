#pragma once
// The result JSON every subcommand writes (schema: docs/formats.md).
#include <nlohmann/json.hpp>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::app {

nlohmann::json segmentation_to_json(const SegmentationResult& result);
// Adds "grasps" (every feasible grasp, per object best first, the chosen one flagged, with its
// waypoints), "grasp_planning" (per object: counts, rejections per filter, reason) and the timing.
void add_grasps_to_json(const grasping::GraspPlanner& planner, const std::vector<grasping::ObjectGrasps>& plans,
                        nlohmann::json& result);

}  // namespace tablegrasp::app
