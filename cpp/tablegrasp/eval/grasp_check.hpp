#pragma once
// A geometric check of a planned grasp against a synthetic scene's true shapes: does the grasp,
// executed as planned, close on the object without running the gripper or arm into anything?
#include <string>
#include <vector>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/scene.hpp"

namespace tablegrasp::eval {

struct GraspCheck {
  bool plausible = false;
  std::string failure;  // the first failed condition, empty when plausible
};

// The grasp is plausible when
// - the gripper centre lies inside the target's true bounding box (5 mm slack);
// - the closing segment between the finger tips at full opening passes through the true target;
// - the open fingers (boxes of finger length x thickness x gripper height at the full opening)
//   do not cut into the target at the grasp pose: its true width fits the opening;
// - on the straight approach from the pre-grasp to the grasp the fingers and the palm stay clear
//   of the other true objects, the environment (support surface, walls) and, fingers, the target;
// - at the grasp the forearm (a 3 cm radius segment of forearm length behind the wrist) clears the
//   other objects and the walls.
GraspCheck check_grasp(const sim::Scene& scene, int target, const grasping::GraspCandidate& grasp,
                       const grasping::RobotParams& robot);

// The true object a segment belongs to: the most frequent true object label among its pixels
// (`truth_labels`: the rendering's labels), as an index into scene.objects, or -1.
int true_object_of(const sim::Scene& scene, const std::vector<std::uint16_t>& truth_labels,
                   const std::vector<int>& pixels);

// One true object's grasp trial: was it segmented, did it get a grasp, is the chosen grasp plausible.
struct GraspTrial {
  int truth_index = -1;
  std::string object_type;
  bool detected = false;  // some segment belongs to it (the largest such is used)
  int segment_id = 0;     // ... its id
  bool has_grasp = false;
  grasping::GraspType grasp_type = grasping::GraspType::kSide;
  grasping::Arm arm = grasping::Arm::kRight;
  GraspCheck check;  // of the chosen grasp
  std::string no_grasp_reason;
};

// A trial per true object of `scene` with at least `min_visible_pixels` rendered pixels.
std::vector<GraspTrial> grasp_trials(const sim::Scene& scene, const std::vector<std::uint16_t>& truth_labels,
                                     const SegmentationResult& segmentation,
                                     const std::vector<grasping::ObjectGrasps>& plans,
                                     const grasping::RobotParams& robot, int min_visible_pixels = 30);

}  // namespace tablegrasp::eval
