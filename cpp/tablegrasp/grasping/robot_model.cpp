#include "tablegrasp/grasping/robot_model.hpp"
#include "tablegrasp/core/math.hpp"

#include <algorithm>

namespace tablegrasp::grasping {

namespace {}

const char* arm_name(Arm arm) { return arm == Arm::kRight ? "right" : "left"; }

void GripperParams::visit(ParamVisitor& v) {
  v.field("max_opening_m", max_opening_m, "widest the fingers open");
  v.field("preferred_width_m", preferred_width_m, "ranking favours object widths near this");
  v.field("finger_clearance_m", finger_clearance_m, "the open fingers stay this far from the object on each side");
  v.field("gripper_height_m", gripper_height_m, "vertical size of the fingers in a side grasp");
  v.field("finger_length_m", finger_length_m, "from the palm (wrist) to the finger tips");
  v.field("finger_thickness_m", finger_thickness_m, "of one finger, along the closing axis");
  v.field("open_gripper_diameter_m", open_gripper_diameter_m,
          "the open gripper's footprint: the collision circle at the grasp");
}

void GripperParams::validate() const {
  check::in_range("robot.gripper.max_opening_m", max_opening_m, 0.005, 0.5);
  check::positive("robot.gripper.preferred_width_m", preferred_width_m);
  check::less("robot.gripper.preferred_width_m", preferred_width_m, "robot.gripper.max_opening_m",
              max_opening_m + 1e-12);
  check::non_negative("robot.gripper.finger_clearance_m", finger_clearance_m);
  check::less("2 * robot.gripper.finger_clearance_m", 2 * finger_clearance_m, "robot.gripper.max_opening_m",
              max_opening_m);
  check::in_range("robot.gripper.gripper_height_m", gripper_height_m, 0.001, 0.5);
  check::in_range("robot.gripper.finger_length_m", finger_length_m, 0.005, 0.5);
  check::in_range("robot.gripper.finger_thickness_m", finger_thickness_m, 0.001, 0.1);
  check::in_range("robot.gripper.open_gripper_diameter_m", open_gripper_diameter_m, 0.0, 1.0);
}

void ArmParams::visit(ParamVisitor& v) {
  v.field("shoulder_forward_m", shoulder_forward_m, "shoulder x in the base frame");
  v.field("shoulder_lateral_m", shoulder_lateral_m,
          "the shoulders' distance from the centre line: the right at -y, the left at +y");
  v.field("shoulder_above_surface_m", shoulder_above_surface_m,
          "the torso lifts the shoulders this far above the support surface...");
  v.field("min_shoulder_height_m", min_shoulder_height_m, "...within its lift range (base z)");
  v.field("max_shoulder_height_m", max_shoulder_height_m, "upper end of the lift range (base z)");
  v.field("upper_arm_length_m", upper_arm_length_m, "r_u: no obstacle within this of the shoulder");
  v.field("forearm_length_m", forearm_length_m, "r_f: length of the collision cone behind the gripper");
  v.field("min_reach_m", min_reach_m, "least shoulder-to-wrist distance");
  v.field("max_reach_m", max_reach_m, "most shoulder-to-wrist distance");
  v.field("min_yaw_deg", min_yaw_deg, "yaw range of the approach axis for the right arm (left: mirrored)...");
  v.field("max_yaw_deg", max_yaw_deg, "...upper end");
  v.field("rest_forward_m", rest_forward_m, "start/end pose of the gripper: this far ahead of the shoulder...");
  v.field("rest_below_shoulder_m", rest_below_shoulder_m, "...and this far below it, pointing forward");
  v.field("right_arm", right_arm, "the right arm may grasp");
  v.field("left_arm", left_arm, "the left arm may grasp");
}

void ArmParams::validate() const {
  check::in_range("robot.arm.shoulder_forward_m", shoulder_forward_m, -2.0, 2.0);
  check::in_range("robot.arm.shoulder_lateral_m", shoulder_lateral_m, 0.0, 2.0);
  check::in_range("robot.arm.shoulder_above_surface_m", shoulder_above_surface_m, -2.0, 2.0);
  check::in_range("robot.arm.min_shoulder_height_m", min_shoulder_height_m, 0.0, 3.0);
  check::in_range("robot.arm.max_shoulder_height_m", max_shoulder_height_m, 0.0, 3.0);
  if (max_shoulder_height_m < min_shoulder_height_m)
    check::fail("robot.arm.max_shoulder_height_m", max_shoulder_height_m, "must be >= robot.arm.min_shoulder_height_m");
  check::in_range("robot.arm.upper_arm_length_m", upper_arm_length_m, 0.01, 2.0);
  check::in_range("robot.arm.forearm_length_m", forearm_length_m, 0.01, 2.0);
  check::non_negative("robot.arm.min_reach_m", min_reach_m);
  check::less("robot.arm.min_reach_m", min_reach_m, "robot.arm.max_reach_m", max_reach_m);
  if (max_reach_m > upper_arm_length_m + forearm_length_m + 1e-9)
    check::fail("robot.arm.max_reach_m", max_reach_m, "must be <= upper_arm_length_m + forearm_length_m");
  check::in_range("robot.arm.min_yaw_deg", min_yaw_deg, -180.0, 180.0);
  check::in_range("robot.arm.max_yaw_deg", max_yaw_deg, -180.0, 180.0);
  if (max_yaw_deg < min_yaw_deg) check::fail("robot.arm.max_yaw_deg", max_yaw_deg, "must be >= robot.arm.min_yaw_deg");
  check::finite("robot.arm.rest_forward_m", rest_forward_m);
  check::finite("robot.arm.rest_below_shoulder_m", rest_below_shoulder_m);
  if (!right_arm && !left_arm)
    throw InvalidArgument("robot.arm: right_arm and left_arm are both false: no arm to grasp with");
}

void RobotParams::visit(ParamVisitor& v) {
  v.section("arm", "the right arm (the left one mirrored)", [this](ParamVisitor& s) { arm.visit(s); });
  v.section("gripper", "the parallel gripper", [this](ParamVisitor& s) { gripper.visit(s); });
  v.field("centre_x_m", centre_x_m, "the robot's centre in the base frame; the forearm cone extends to it");
  v.field("centre_y_m", centre_y_m, "...its y");
}

void RobotParams::validate() const {
  arm.validate();
  gripper.validate();
  check::in_range("robot.centre_x_m", centre_x_m, -2.0, 2.0);
  check::in_range("robot.centre_y_m", centre_y_m, -2.0, 2.0);
}

RobotParams RobotParams::cosero() { return RobotParams{}; }

RobotParams RobotParams::single_arm() {
  // A Fetch-like base: one arm on the centre line, a torso lift, a wide yaw range, a small gripper.
  RobotParams r;
  r.name = "single_arm";
  r.arm.shoulder_forward_m = 0.12;
  r.arm.shoulder_lateral_m = 0.0;
  r.arm.shoulder_above_surface_m = 0.3;
  r.arm.min_shoulder_height_m = 0.73;
  r.arm.max_shoulder_height_m = 1.11;
  r.arm.upper_arm_length_m = 0.35;
  r.arm.forearm_length_m = 0.32;
  r.arm.min_reach_m = 0.2;
  r.arm.max_reach_m = 0.65;
  r.arm.min_yaw_deg = -90.0;
  r.arm.max_yaw_deg = 90.0;
  r.arm.rest_forward_m = 0.15;
  r.arm.rest_below_shoulder_m = 0.25;
  r.arm.left_arm = false;
  r.gripper.max_opening_m = 0.1;
  r.gripper.preferred_width_m = 0.06;
  r.gripper.gripper_height_m = 0.03;
  r.gripper.finger_length_m = 0.06;
  r.gripper.finger_thickness_m = 0.012;
  r.gripper.open_gripper_diameter_m = 0.13;
  return r;
}

const std::vector<std::string>& RobotParams::preset_names() {
  static const std::vector<std::string> names = {"cosero", "single_arm"};
  return names;
}

RobotParams RobotParams::preset(const std::string& name) {
  if (name == "cosero") return cosero();
  if (name == "single_arm") return single_arm();
  throw InvalidArgument("unknown robot preset '" + name + "' (choices: cosero, single_arm)");
}

ArmList RobotParams::arms() const {
  ArmList out;
  if (arm.right_arm) out.arms[std::size_t(out.count++)] = Arm::kRight;
  if (arm.left_arm) out.arms[std::size_t(out.count++)] = Arm::kLeft;
  return out;
}

Vec3d RobotParams::shoulder(Arm which, double surface_height_m) const {
  const double z =
      std::clamp(surface_height_m + arm.shoulder_above_surface_m, arm.min_shoulder_height_m, arm.max_shoulder_height_m);
  const double side = which == Arm::kRight ? -1.0 : 1.0;
  return {arm.shoulder_forward_m, side * arm.shoulder_lateral_m, z};
}

Vec2d RobotParams::yaw_range_rad(Arm which) const {
  if (which == Arm::kRight) return {deg_to_rad(arm.min_yaw_deg), deg_to_rad(arm.max_yaw_deg)};
  return {-deg_to_rad(arm.max_yaw_deg), -deg_to_rad(arm.min_yaw_deg)};
}

Pose RobotParams::rest_pose(Arm which, double surface_height_m) const {
  Pose T = Pose::Identity();
  T.translation() = shoulder(which, surface_height_m) + Vec3d(arm.rest_forward_m, 0, -arm.rest_below_shoulder_m);
  return T;
}

}  // namespace tablegrasp::grasping
