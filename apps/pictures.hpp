#pragma once
// The segmentation picture: depth in false colour, the plane tinted with its hull, objects coloured
// with their boxes and ids.
#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/image.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::app {

Image8 segmentation_picture(const OrganizedCloud& cloud, const CameraIntrinsics& intrinsics,
                            const SegmentationResult& result);

// The segmentation picture with every sampled grasp candidate (feasible ones red, longer the
// higher their score; rejected ones faint) and each chosen grasp as an RGB frame, and beside it a
// top-down view of the obstacles, the robot's shoulders, and the chosen grasps' collision circles
// and forearm cones.
Image8 grasp_picture(const OrganizedCloud& cloud, const CameraIntrinsics& intrinsics, const SegmentationResult& result,
                     const grasping::GraspPlanner& planner, const std::vector<grasping::ObjectGrasps>& plans);

}  // namespace tablegrasp::app
