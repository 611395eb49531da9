#pragma once
// The robot the grasp planner plans for (article section 5): arms with shoulders, link lengths,
// reach and yaw limits, a torso that lifts the shoulders to the surface, and a parallel gripper.
// Two presets: Cosero (the article's anthropomorphic two-armed robot) and a common single-arm
// mobile manipulator. All positions are in the robot's base frame (x forward, y left, z up).
#include <array>
#include <string>
#include <vector>

#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/types.hpp"

namespace tablegrasp::grasping {

enum class Arm { kRight, kLeft };
const char* arm_name(Arm arm);

struct GripperParams {
  double max_opening_m = 0.11;            // widest the fingers open
  double preferred_width_m = 0.08;        // ranking favours object widths near this
  double finger_clearance_m = 0.01;       // the open fingers stay this far from the object on each side
  double gripper_height_m = 0.03;         // vertical size of the fingers in a side grasp
  double finger_length_m = 0.08;          // from the palm (wrist) to the finger tips
  double finger_thickness_m = 0.015;      // of one finger, along the closing axis
  double open_gripper_diameter_m = 0.15;  // the open gripper's footprint; the gripper circle's diameter

  void visit(ParamVisitor& v);
  void validate() const;
};

// The right arm; the left one is its mirror image in the base's x-z plane.
struct ArmParams {
  double shoulder_forward_m = 0.05;       // shoulder x in the base frame
  double shoulder_lateral_m = 0.2;        // |shoulder y|: the right shoulder at -y, the left at +y
  double shoulder_above_surface_m = 0.3;  // the torso lifts the shoulders this far above the support surface...
  double min_shoulder_height_m = 0.6;     // ...within its lift range
  double max_shoulder_height_m = 1.3;
  double upper_arm_length_m = 0.3;  // r_u, the collision circle around the shoulder
  double forearm_length_m = 0.3;    // r_f, the collision cone behind the grasp
  double min_reach_m = 0.15;        // shoulder-to-wrist distance limits
  double max_reach_m = 0.58;
  double min_yaw_deg = 0.0;            // yaw range of the gripper's approach axis (right arm;
  double max_yaw_deg = 90.0;           // the left arm's is [-max, -min])
  double rest_forward_m = 0.2;         // start and end pose of the gripper: ahead of the shoulder...
  double rest_below_shoulder_m = 0.3;  // ...and below it, pointing forward
  bool right_arm = true;               // which arms may grasp
  bool left_arm = true;

  void visit(ParamVisitor& v);
  void validate() const;
};

// The arms that grasp, right first: `for (Arm arm : robot.arms())` (no allocation).
struct ArmList {
  std::array<Arm, 2> arms{};
  int count = 0;
  const Arm* begin() const { return arms.data(); }
  const Arm* end() const { return arms.data() + count; }
  std::size_t size() const { return std::size_t(count); }
};

struct RobotParams {
  std::string name = "cosero";  // informative; set by the presets
  ArmParams arm;
  GripperParams gripper;
  double centre_x_m = 0.0;  // the robot's centre: the forearm cone extends to it (swept reach)
  double centre_y_m = 0.0;

  void visit(ParamVisitor& v);
  void validate() const;

  static RobotParams cosero();                         // the defaults above
  static RobotParams single_arm();                     // one centred arm, wide yaw range, a smaller parallel gripper
  static RobotParams preset(const std::string& name);  // "cosero" or "single_arm"; throws naming the choices
  static const std::vector<std::string>& preset_names();

  ArmList arms() const;
  // Shoulder of `arm` for a support surface at `surface_height_m` (torso lift clamped to its range).
  Vec3d shoulder(Arm arm, double surface_height_m) const;
  // Yaw limits of `arm`'s approach axis, radians, [lo, hi].
  Vec2d yaw_range_rad(Arm arm) const;
  // The rest pose of `arm`'s gripper (x forward, y left, z up).
  Pose rest_pose(Arm arm, double surface_height_m) const;
};

}  // namespace tablegrasp::grasping
