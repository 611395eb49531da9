#pragma once
// The grasp planner (article section 5.2): side grasps sampled on an ellipse around the object,
// top grasps on its voxel-downsampled top band aligned with the local ridge (kd-tree PCA), then
// filters for width, height, yaw range, reach and the 2D collision test (shoulder circle, forearm
// cone extended to the robot's centre, gripper circle), ranking by four criteria, the choice of
// side or top by the object's shape, and the motion-primitive waypoints of the chosen grasp.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/thread_pool.hpp"
#include "tablegrasp/core/view.hpp"
#include "tablegrasp/grasping/frame.hpp"
#include "tablegrasp/grasping/obstacle_map.hpp"
#include "tablegrasp/grasping/robot_model.hpp"

namespace tablegrasp::grasping {

struct GraspParams {
  int num_side_samples = 36;            // pre-grasp poses on the ellipse, equal angular steps
  double pre_grasp_distance_m = 0.1;    // side: pre-grasp this far outside the object; top: above the sample
  double side_height_padding_m = 0.03;  // side grasp height: half the gripper height plus this above the surface
  double side_min_height_above_grasp_m = 0.01;  // side grasps need the object's top this far above the grasp height
  double side_grasp_depth_m =
      0.02;                         // side: the finger tips this far past the object's centre (at most to its far side)
  double top_band_m = 0.02;         // top samples: points within this below the object's highest point...
  double top_voxel_m = 0.01;        // ...one per voxel of this size
  double top_grasp_depth_m = 0.02;  // the finger tips close this far below a top sample (at most half its height)
  double top_pitch_deg = 45.0;      // top grasps: the gripper pitched down by this
  double top_max_yaw_clamp_deg = 20.0;  // top grasps turned further than this to the arm's yaw limit are refused
  double object_voxel_m = 0.005;        // the object's points are thinned to this grid for the kd-tree
  double cone_opening_deg = 30.0;       // alpha: opening angle of the forearm collision cone
  double obstacle_min_height_m = 0.02;  // points between these heights above the plane are obstacles
  double obstacle_max_height_m = 0.6;   // (objects always are), the target's own excepted
  double target_margin_m = 0.03;        // unlabelled points this close to the target's box belong to it
  double collision_cell_m = 0.01;       // cell size of the 2D obstacle grid
  double lift_m = 0.1;                  // waypoint: lift the grasped object this far
  int reach_waypoints = 3;              // intermediate waypoints from the rest pose to the pre-grasp
  double weight_centre = 1.0;           // ranking: distance of the grasp to the object centre
  double weight_width = 1.0;            // ranking: width against the preferred width
  double weight_orientation = 1.0;      // ranking: angle between the approach and the line from the shoulder
  double weight_distance = 1.0;         // ranking: distance from the shoulder
  double side_bias = 1.2;               // side grasp scores are scaled up by this (they are faster)

  void visit(ParamVisitor& v);
  void validate() const;
};

enum class GraspType : std::uint8_t { kSide, kTop };
const char* grasp_type_name(GraspType type);

// A gripper pose's horizontal approach heading (cos yaw, sin yaw), from its closing axis, which
// is horizontal: defined also for a straight-down top grasp, whose approach x is vertical.
Vec2d approach_heading(const Pose& gripper);

// Why a candidate was rejected, in the order the filters run.
enum class Rejection : std::uint8_t {
  kNone,
  kWidth,              // the object is too wide for the open gripper across the closing axis
  kContact,            // top grasp at an end of the object: the pitched fingers' lower edges close beside it
  kHeight,             // side grasp on an object too low
  kYawRange,           // the approach yaw is outside the arm's range
  kReach,              // wrist at the grasp or pre-grasp outside the arm's reach
  kGripperCollision,   // an obstacle inside the gripper circle at the grasp
  kForearmCollision,   // an obstacle inside the forearm cone or its extension to the robot
  kShoulderCollision,  // an obstacle within the upper-arm length of the shoulder
};
constexpr int kNumRejections = 9;
const char* rejection_name(Rejection r);

struct GraspCandidate {
  GraspType type = GraspType::kSide;
  Arm arm = Arm::kRight;
  Pose pose = Pose::Identity();       // gripper frame at the grasp (x approach, y closing axis), base frame
  Pose pre_grasp = Pose::Identity();  // gripper frame at the pre-grasp
  double width_m = 0.0;               // object width across the closing axis
  double score = 0.0;                 // ranking score in [0, 1]
  double choice_value = 0.0;          // score weighted for the side/top choice; the ranking key
  bool yaw_clamped = false;           // top grasp turned to the arm's yaw limit
  Rejection rejected = Rejection::kNone;
};

struct Waypoint {
  std::string_view name;  // start, reach, pre_grasp, pre_grasp_pitched, grasp, close, lift, retreat (static)
  Pose pose = Pose::Identity();
  double opening_m = 0.0;  // gripper opening at this waypoint
};

struct ObjectGrasps {
  int object_id = 0;
  std::vector<GraspCandidate> candidates;        // every sampled candidate, rejected ones included
  std::vector<int> ranked;                       // feasible candidates, best first (indices into candidates)
  std::array<int, kNumRejections> rejections{};  // count per Rejection (index 0 unused)
  std::vector<Waypoint> waypoints;               // of the chosen grasp (see GraspPlanner::waypoints)
  std::string reason;                            // when there is no grasp: why
  const GraspCandidate* chosen() const { return ranked.empty() ? nullptr : &candidates[ranked.front()]; }
};

struct PlanTimings {
  double obstacles_ms = 0.0;  // projecting the frame's obstacles
  double planning_ms = 0.0;   // all objects
};

class GraspPlanner {
 public:
  GraspPlanner(const RobotParams& robot = RobotParams::cosero(), const GraspParams& params = {});
  ~GraspPlanner();
  GraspPlanner(GraspPlanner&&) noexcept;
  GraspPlanner& operator=(GraspPlanner&&) noexcept;

  // Takes one segmented frame (Pipeline::grasp_frame(), or one filled by hand) and projects its
  // obstacles once. Copies what plan() needs (plane, objects, their points), so the frame's buffers
  // may change afterwards. Throws InvalidArgument for views that do not fill the image, an object
  // id outside [1, 65535] or an object pixel outside the image. With a pool
  // (Pipeline::thread_pool()), the obstacles are projected on its threads; the same either way.
  void set_frame(const Frame& frame, ThreadPool* pool = nullptr);
  // Plans for the object at `index` in the frame's objects.
  ObjectGrasps plan(int index);
  // The same into `out`, reusing its buffers: a stream of frames allocates nothing once warm.
  void plan(int index, ObjectGrasps& out);
  // Plans for the object with id `object_id`; InvalidArgument naming the frame's ids when none has it.
  ObjectGrasps plan_object(int object_id);
  // Plans for every object; with a pool (Pipeline::thread_pool()), objects in parallel on its
  // threads. The plans are the same either way.
  std::vector<ObjectGrasps> plan_all(ThreadPool* pool = nullptr);
  // The same into `out`, reusing its elements' buffers.
  void plan_all(std::vector<ObjectGrasps>& out, ThreadPool* pool = nullptr);

  const RobotParams& robot() const { return robot_; }
  const GraspParams& params() const { return params_; }
  const ObstacleMap& obstacles() const { return obstacles_; }
  const PlanTimings& timings() const { return timings_; }
  double surface_height_m() const { return surface_height_; }
  // The motion primitive for a candidate: rest pose, reach (yaw interpolated), pre-grasp (pitch set
  // there for top grasps), grasp, close, lift, retreat to the rest pose.
  std::vector<Waypoint> waypoints(const GraspCandidate& candidate) const;
  void waypoints(const GraspCandidate& candidate, std::vector<Waypoint>& out) const;  // `out` reused
  // The points that are not obstacles when planning for `object`: its own, unlabelled ones within
  // target_margin_m of its box, and for an object standing on another those below obstacle_min_height_m
  // above its base.
  TargetExclusion target_exclusion(const perception::ObjectSegment& object) const;
  // The 2D regions the collision test checks for a candidate (base x-y), for pictures.
  struct CollisionRegions {
    Vec2d shoulder, grasp;
    double shoulder_radius = 0, gripper_radius = 0;
    std::vector<Vec2d> forearm;       // convex polygon, counter-clockwise
    std::vector<Vec2d> cone_corners;  // the forearm cone's corners before the hull (reused)
  };
  CollisionRegions collision_regions(const GraspCandidate& candidate) const;
  void collision_regions(const GraspCandidate& candidate, CollisionRegions& out) const;  // `out` reused

 private:
  struct Work;
  struct Target;
  // The steps of plan(): the target's points and measures, side and top sampling (the samplers
  // set the width, contact, height and yaw rejections), the reach and collision filters, the score,
  // the ranking with the no-grasp reason.
  void plan(int index, ObjectGrasps& out, Work& work);
  Target make_target(int index, Work& work);
  void sample_side_grasps(Target& target, ObjectGrasps& out);
  void sample_top_grasps(Target& target, ObjectGrasps& out);
  Rejection measure_top_width(const Target& target, const Vec2d& sample_xy, double yaw, double grasp_z, double pitch,
                              double& width_m) const;
  void filter_and_score(Target& target, GraspCandidate& candidate);
  Rejection reach_rejection(const GraspCandidate& candidate) const;
  Rejection collision_rejection(Target& target, const GraspCandidate& candidate) const;
  void score(const Target& target, GraspCandidate& candidate) const;
  static void rank(ObjectGrasps& out);
  View<float> frame_heights(const Frame& frame);
  Vec2d workspace_centre() const;
  double workspace_radius() const;

  RobotParams robot_;
  GraspParams params_;
  ObstacleMap obstacles_;
  PlanTimings timings_;
  bool has_frame_ = false;
  perception::SupportPlane plane_;                  // copies of the frame's
  std::vector<perception::ObjectSegment> objects_;  // their shapes (pixels left empty)
  std::vector<Vec3f> object_points_;                // every object's points, object after object...
  std::vector<std::size_t> object_start_;           // ...object i's from object_start_[i]
  std::vector<float> heights_;                      // heights computed when the frame has none
  double surface_height_ = 0.0;
  std::vector<std::unique_ptr<Work>> works_;  // per-object buffers (samples, grids), reused; plan() uses the first
  std::vector<int> plan_order_;               // plan_all's objects, the larger first
};

}  // namespace tablegrasp::grasping
