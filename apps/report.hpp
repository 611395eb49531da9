#pragma once
// Console summaries shared by the subcommands: the plane and objects of a frame, and the chosen
// grasp (or why there is none) per object.
#include <ostream>
#include <vector>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::app {

void print_segmentation_summary(const SegmentationResult& result, std::ostream& out);
void print_grasp_summary(const std::vector<grasping::ObjectGrasps>& plans, std::ostream& out);

}  // namespace tablegrasp::app
