#pragma once
// The console summary of planned grasps, one line per object, shared by plan and the demo.
#include <ostream>
#include <vector>

#include "tablegrasp/grasping/grasp_planner.hpp"

namespace tablegrasp::app {

void print_grasp_summary(const SegmentationResult& seg, const std::vector<grasping::ObjectGrasps>& plans, std::ostream& out);

}  // namespace tablegrasp::app
