#include "tablegrasp/grasping/grasp_planner.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nanoflann.hpp>
#include <numbers>

#include "tablegrasp/perception/plane.hpp"

namespace tablegrasp::grasping {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Vec2d perpendicular(const Vec2d& v) { return {-v.y(), v.x()}; }  // 90 degrees counter-clockwise

// Gripper frame with approach yaw `yaw` and pitch `pitch` (down positive): x = approach, y = closing axis
// (horizontal, to the left of x), z = x cross y.
Mat3d gripper_rotation(double yaw, double pitch) {
  return (Eigen::AngleAxisd(yaw, Vec3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3d::UnitY())).toRotationMatrix();
}

Pose make_gripper_pose(const Vec3d& position, double yaw, double pitch) {
  Pose T = Pose::Identity();
  T.linear() = gripper_rotation(yaw, pitch);
  T.translation() = position;
  return T;
}

double wrap_angle(double a) { return std::remainder(a, 2 * kPi); }

// Extent of 2D points along a unit direction: [min, max] of the projections.
Vec2d projected_span(const std::vector<Vec2d>& points, const Vec2d& direction) {
  Vec2d span(HUGE_VAL, -HUGE_VAL);
  for (const Vec2d& p : points) {
    const double t = p.dot(direction);
    span.x() = std::min(span.x(), t);
    span.y() = std::max(span.y(), t);
  }
  return span;
}

struct PointAdaptor {
  const std::vector<Vec3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointAdaptor>, PointAdaptor, 3,
                                                   std::uint32_t>;

// Voxel-grid thinning: the centroid of each occupied voxel, in the order the points first reach
// them (deterministic). A dense grid over the points' bounds that stays zeroed between calls
// (only touched cells are visited and cleared); `cells` and `cell_of` are reused scratch.
void voxel_centroids(const std::vector<Vec3f>& points, double voxel_m, double voxel_z_m,
                     std::vector<Eigen::Vector4f>& cells, std::vector<std::uint32_t>& cell_of, std::vector<Vec3f>& out) {
  out.clear();
  if (points.empty()) return;
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : points) box.extend(p);
  const Eigen::Array3f inv(float(1.0 / voxel_m), float(1.0 / voxel_m), float(1.0 / voxel_z_m));
  const Eigen::Array3i dims = ((box.max() - box.min()).array() * inv).floor().cast<int>() + 1;
  const std::size_t num_cells = std::size_t(dims.x()) * dims.y() * dims.z();
  if (num_cells > (std::size_t(1) << 24)) {  // a huge segment: every point stands for itself
    out = points;
    return;
  }
  if (cells.size() < num_cells) cells.resize(num_cells, Eigen::Vector4f::Zero());
  cell_of.resize(points.size());
  // Offsets from the box's corner are >= 0, so truncation is the floor.
  const float x0 = box.min().x(), y0 = box.min().y(), z0 = box.min().z(), ix = inv.x(), iz = inv.z();
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    const int cx = std::min(int((p.x() - x0) * ix), nx - 1), cy = std::min(int((p.y() - y0) * ix), ny - 1);
    const int cz = std::min(int((p.z() - z0) * iz), nz - 1);
    const std::uint32_t c = std::uint32_t((cz * ny + cy) * nx + cx);
    cell_of[i] = c;
    cells[c] += Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
  }
  for (std::uint32_t c : cell_of) {
    Eigen::Vector4f& cell = cells[c];
    if (cell.w() > 0) out.push_back(cell.head<3>() / cell.w());
    cell.setZero();
  }
}

// Points whose convex hull in x-y is (within `column_m`) that of all: per column of x the lowest
// and highest y, per row of y the lowest and highest x. Cuts the hull's sort from thousands of
// points to a few hundred.
void hull_candidates(const std::vector<Vec2d>& points, double column_m, std::vector<Vec2d>& extremes,
                     std::vector<Vec2d>& out) {
  out.clear();
  if (points.size() < 64) {
    out = points;
    return;
  }
  Eigen::AlignedBox2d box;
  for (const Vec2d& p : points) box.extend(p);
  const int nx = int((box.max().x() - box.min().x()) / column_m) + 1, ny = int((box.max().y() - box.min().y()) / column_m) + 1;
  if (nx > 4096 || ny > 4096) {
    out = points;
    return;
  }
  // extremes: [column lo y, column hi y] then [row lo x, row hi x]; NaN marks an empty slot.
  extremes.assign(std::size_t(2 * (nx + ny)), Vec2d::Constant(NAN));
  for (const Vec2d& p : points) {
    const int cx = int((p.x() - box.min().x()) / column_m), cy = int((p.y() - box.min().y()) / column_m);
    Vec2d& lo_y = extremes[std::size_t(2 * cx)];
    Vec2d& hi_y = extremes[std::size_t(2 * cx + 1)];
    Vec2d& lo_x = extremes[std::size_t(2 * nx + 2 * cy)];
    Vec2d& hi_x = extremes[std::size_t(2 * nx + 2 * cy + 1)];
    if (!(p.y() >= lo_y.y())) lo_y = p;
    if (!(p.y() <= hi_y.y())) hi_y = p;
    if (!(p.x() >= lo_x.x())) lo_x = p;
    if (!(p.x() <= hi_x.x())) hi_x = p;
  }
  for (const Vec2d& e : extremes)
    if (e.x() == e.x()) out.push_back(e);
}

}  // namespace

// ---- parameters ------------------------------------------------------------------------------

void GraspParams::visit(ParamVisitor& v) {
  v.field("num_side_samples", num_side_samples, "side grasps: pre-grasp poses on the ellipse around the object, equal angular steps");
  v.field("pre_grasp_distance_m", pre_grasp_distance_m, "side: pre-grasp this far outside the object along the approach; top: this far above the sample");
  v.field("side_height_padding_m", side_height_padding_m, "side grasp height above the surface: half the gripper height plus this");
  v.field("side_min_height_above_grasp_m", side_min_height_above_grasp_m, "side grasps need the object's top this far above the grasp height");
  v.field("top_band_m", top_band_m, "top samples: object points within this below its highest point...");
  v.field("top_voxel_m", top_voxel_m, "...one sample per voxel of this size");
  v.field("top_grasp_depth_m", top_grasp_depth_m, "top grasps close the finger tips this far below the sample (at most half its height)");
  v.field("top_pitch_deg", top_pitch_deg, "top grasps: the gripper pitched down by this");
  v.field("object_voxel_m", object_voxel_m, "the object's points are thinned to this grid for the kd-tree");
  v.field("cone_opening_deg", cone_opening_deg, "alpha: opening angle of the forearm collision cone");
  v.field("obstacle_min_height_m", obstacle_min_height_m, "points this high above the plane or higher are obstacles (objects always are)...");
  v.field("obstacle_max_height_m", obstacle_max_height_m, "...up to this height");
  v.field("target_margin_m", target_margin_m, "unlabelled points this close to the target's box count as the target's");
  v.field("collision_cell_m", collision_cell_m, "cell size of the 2D obstacle grid");
  v.field("lift_m", lift_m, "waypoint: lift the grasped object this far");
  v.field("reach_waypoints", reach_waypoints, "intermediate waypoints on the line from the rest pose to the pre-grasp");
  v.field("weight_centre", weight_centre, "ranking weight: distance of the grasp to the object centre");
  v.field("weight_width", weight_width, "ranking weight: object width against the gripper's preferred width");
  v.field("weight_orientation", weight_orientation, "ranking weight: angle between the approach and the line from the shoulder");
  v.field("weight_distance", weight_distance, "ranking weight: distance from the shoulder");
  v.field("side_bias", side_bias, "side grasp scores are scaled by this in the side/top choice (side grasps are faster)");
}

void GraspParams::validate() const {
  if (num_side_samples < 0 || num_side_samples > 3600)
    check::fail("grasping.num_side_samples", num_side_samples, "must be in [0, 3600]");
  check::in_range("grasping.pre_grasp_distance_m", pre_grasp_distance_m, 0.0, 1.0);
  check::in_range("grasping.side_height_padding_m", side_height_padding_m, 0.0, 1.0);
  check::in_range("grasping.side_min_height_above_grasp_m", side_min_height_above_grasp_m, 0.0, 1.0);
  check::in_range("grasping.top_band_m", top_band_m, 0.001, 1.0);
  check::in_range("grasping.top_voxel_m", top_voxel_m, 0.001, 0.5);
  check::in_range("grasping.top_grasp_depth_m", top_grasp_depth_m, 0.0, 0.5);
  check::in_range("grasping.top_pitch_deg", top_pitch_deg, 0.0, 90.0);
  check::in_range("grasping.object_voxel_m", object_voxel_m, 0.001, 0.1);
  check::in_range("grasping.cone_opening_deg", cone_opening_deg, 0.0, 170.0);
  check::in_range("grasping.obstacle_min_height_m", obstacle_min_height_m, 0.0, 1.0);
  check::less("grasping.obstacle_min_height_m", obstacle_min_height_m, "grasping.obstacle_max_height_m", obstacle_max_height_m);
  check::in_range("grasping.obstacle_max_height_m", obstacle_max_height_m, 0.0, 5.0);
  check::in_range("grasping.target_margin_m", target_margin_m, 0.0, 0.2);
  check::in_range("grasping.collision_cell_m", collision_cell_m, 0.002, 0.2);
  check::in_range("grasping.lift_m", lift_m, 0.0, 1.0);
  if (reach_waypoints < 0 || reach_waypoints > 100) check::fail("grasping.reach_waypoints", reach_waypoints, "must be in [0, 100]");
  for (auto [name, w] : {std::pair{"grasping.weight_centre", weight_centre}, {"grasping.weight_width", weight_width},
                         {"grasping.weight_orientation", weight_orientation}, {"grasping.weight_distance", weight_distance}})
    check::in_range(name, w, 0.0, 100.0);
  if (weight_centre + weight_width + weight_orientation + weight_distance <= 0)
    throw InvalidArgument("grasping: the four ranking weights must not all be 0");
  check::in_range("grasping.side_bias", side_bias, 0.01, 100.0);
}

const char* grasp_type_name(GraspType type) { return type == GraspType::kSide ? "side" : "top"; }

const char* rejection_name(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kWidth: return "width";
    case Rejection::kContact: return "contact";
    case Rejection::kHeight: return "height";
    case Rejection::kYawRange: return "yaw_range";
    case Rejection::kReach: return "reach";
    case Rejection::kGripperCollision: return "gripper_collision";
    case Rejection::kForearmCollision: return "forearm_collision";
    case Rejection::kShoulderCollision: return "shoulder_collision";
  }
  return "?";
}

// ---- planner ---------------------------------------------------------------------------------

struct GraspPlanner::Work {
  std::vector<Vec3f> points;        // the target's points
  std::vector<Vec3f> thinned;       // ... on the object voxel grid (kd-tree input)
  std::vector<Vec3f> top_band;      // points near the top
  std::vector<Vec3f> top_samples;   // ... one per top voxel
  std::vector<Vec2d> band_xy;       // points at the side grasp's finger height (x-y)
  std::vector<Vec2d> hull_xy;       // ... their convex hull
  std::vector<Vec3f> upper;         // ... those high enough to be between top-grasp fingers
  std::vector<Vec3f> coarse;        // the target's points on the top voxel grid (kd-tree for the ridge)
  std::vector<Eigen::Vector4f> cells;  // voxel grid scratch, all zero between uses
  std::vector<std::uint32_t> cell_of;
  std::vector<Vec2d> extremes;
  std::vector<std::pair<std::uint32_t, float>> found;
};

GraspPlanner::GraspPlanner(const RobotParams& robot, const GraspParams& params)
    : robot_(robot), params_(params), work_(std::make_unique<Work>()) {
  robot_.validate();
  params_.validate();
}
GraspPlanner::~GraspPlanner() = default;
GraspPlanner::GraspPlanner(GraspPlanner&&) noexcept = default;
GraspPlanner& GraspPlanner::operator=(GraspPlanner&&) noexcept = default;

void GraspPlanner::set_frame(const OrganizedCloud& cloud, const SegmentationResult& segmentation,
                             const std::vector<float>& height) {
  const double start = now_ms();
  cloud_ = &cloud;
  segmentation_ = &segmentation;
  surface_height_ = segmentation.plane.found ? segmentation.plane.height_m : 0.0;
  if (int(segmentation.labels.size()) != cloud.size())
    throw InvalidArgument("grasp planner: the segmentation does not belong to this cloud (label count differs)");
  // The workspace: everything the arms, the cone to the robot's centre and the gripper can cover.
  const auto& a = robot_.arm;
  const Vec2d centre(robot_.centre_x_m, robot_.centre_y_m);
  const double shoulder_distance = Vec2d(a.shoulder_forward_m - centre.x(), a.shoulder_lateral_m + std::abs(centre.y())).norm();
  const double radius = shoulder_distance + a.upper_arm_length_m + a.forearm_length_m + robot_.gripper.finger_length_m +
                        robot_.gripper.open_gripper_diameter_m + 0.05;
  if (segmentation.plane.found)
    obstacles_.build(cloud, height, segmentation.labels, params_.obstacle_min_height_m, params_.obstacle_max_height_m,
                     centre, radius, params_.collision_cell_m);
  else
    obstacles_ = ObstacleMap{};
  timings_.obstacles_ms = now_ms() - start;
}

TargetExclusion GraspPlanner::target_exclusion(const perception::ObjectSegment& object) const {
  TargetExclusion exclude;
  exclude.label = std::uint16_t(object.id);
  exclude.centre = object.box_pose.translation().head<2>();
  exclude.axis = object.major_axis.head<2>().normalized();
  exclude.half_extent = object.extent_m.head<2>() / 2 + Vec2d::Constant(params_.target_margin_m);
  return exclude;
}

GraspPlanner::CollisionRegions GraspPlanner::collision_regions(const GraspCandidate& c) const {
  CollisionRegions r;
  const Vec3d shoulder = robot_.shoulder(c.arm, surface_height_);
  r.shoulder = shoulder.head<2>();
  r.shoulder_radius = robot_.arm.upper_arm_length_m;
  r.grasp = c.pose.translation().head<2>();
  r.gripper_radius = robot_.gripper.open_gripper_diameter_m / 2;
  // Cone behind the grasp (finger tips back to the elbow), extended to the robot's centre. Its
  // apex is widened to the open gripper, so it covers the fingers' sweep on the approach too.
  const Vec3d x = c.pose.linear().col(0);
  const Vec2d back = -Vec2d(x.x(), x.y()).normalized();
  const Vec2d side = perpendicular(back) * r.gripper_radius;
  const double length = robot_.gripper.finger_length_m + robot_.arm.forearm_length_m;
  const double half = params_.cone_opening_deg * kDeg / 2;
  std::vector<Vec2d> points{r.grasp + side, r.grasp - side, Vec2d(robot_.centre_x_m, robot_.centre_y_m)};
  constexpr int kArcSteps = 4;
  for (int k = 0; k <= kArcSteps; ++k) {
    const double a = -half + 2 * half * k / kArcSteps;
    points.push_back(r.grasp + length * (Eigen::Rotation2Dd(a) * back));
  }
  r.forearm = perception::convex_hull(std::move(points));
  return r;
}

ObjectGrasps GraspPlanner::plan(int index) {
  if (!segmentation_ || !cloud_) throw InvalidArgument("grasp planner: set_frame() must come before plan()");
  if (index < 0 || index >= int(segmentation_->objects.size()))
    throw InvalidArgument("grasp planner: no object at index " + std::to_string(index) + " (the frame has " +
                          std::to_string(segmentation_->objects.size()) + ")");
  const perception::ObjectSegment& object = segmentation_->objects[index];
  const perception::Plane& plane = segmentation_->plane.plane;
  const GripperParams& gripper = robot_.gripper;
  Work& w = *work_;
  ObjectGrasps out;
  out.object_id = object.id;

  // The object's points, and the plane's height under its centre.
  w.points.clear();
  for (int pixel : object.pixels) w.points.push_back(cloud_->points[pixel]);
  const Vec3d centre = object.box_pose.translation();
  const Vec2d centre_xy = centre.head<2>();
  const double surface_z = std::abs(plane.normal.z()) > 1e-6
                               ? -(plane.offset + plane.normal.x() * centre.x() + plane.normal.y() * centre.y()) / plane.normal.z()
                               : surface_height_;
  float top_z = -HUGE_VALF;
  for (const Vec3f& p : w.points) top_z = std::max(top_z, p.z());
  const double height = object.height_m;
  const double extent = std::max(object.extent_m.x(), object.extent_m.y());

  const TargetExclusion exclude = target_exclusion(object);

  const std::vector<Arm> arms = robot_.arms();
  const double max_width = gripper.max_opening_m - 2 * gripper.finger_clearance_m;

  // The shoulder circle is the same for every candidate of an arm: tested once per arm.
  std::array<int, 2> shoulder_state{-1, -1};  // -1 untested, 0 blocked, 1 free
  auto shoulder_free = [&](Arm arm, const CollisionRegions& regions) {
    int& state = shoulder_state[arm == Arm::kRight ? 0 : 1];
    if (state < 0) state = obstacles_.circle_free(regions.shoulder, regions.shoulder_radius, exclude);
    return state == 1;
  };

  // Filters shared by both grasp types (width, contact, height and yaw are set by the samplers),
  // cheapest first; the candidate keeps the first failure.
  auto finish = [&](GraspCandidate& c) {
    const Vec3d shoulder = robot_.shoulder(c.arm, surface_height_);
    const Vec3d x = c.pose.linear().col(0);
    if (c.rejected == Rejection::kNone) {
      const double reach = (c.pose.translation() - gripper.finger_length_m * x - shoulder).norm();
      const double pre_reach = (c.pre_grasp.translation() - gripper.finger_length_m * c.pre_grasp.linear().col(0) - shoulder).norm();
      const auto& a = robot_.arm;
      if (reach > a.max_reach_m || reach < a.min_reach_m || pre_reach > a.max_reach_m || pre_reach < a.min_reach_m)
        c.rejected = Rejection::kReach;
    }
    if (c.rejected == Rejection::kNone) {
      const CollisionRegions regions = collision_regions(c);
      if (!obstacles_.circle_free(regions.grasp, regions.gripper_radius, exclude))
        c.rejected = Rejection::kGripperCollision;
      else if (!obstacles_.polygon_free(regions.forearm, exclude))
        c.rejected = Rejection::kForearmCollision;
      else if (!shoulder_free(c.arm, regions))
        c.rejected = Rejection::kShoulderCollision;
    }
    if (c.rejected == Rejection::kNone) {
      // Ranking: each criterion a cost in [0, 1], the score one minus their weighted mean.
      const Vec2d g = c.pose.translation().head<2>();
      const Vec2d approach = Vec2d(x.x(), x.y()).normalized();
      const Vec2d from_shoulder = (g - shoulder.head<2>()).normalized();
      const double cost_centre = std::min(1.0, (g - centre_xy).norm() / std::max(0.01, extent / 2));
      const double cost_width = std::min(1.0, std::abs(c.width_m - gripper.preferred_width_m) / gripper.max_opening_m);
      const double cost_orientation = std::acos(std::clamp(approach.dot(from_shoulder), -1.0, 1.0)) / kPi;
      const double cost_distance = std::min(1.0, (c.pose.translation() - shoulder).norm() / robot_.arm.max_reach_m);
      const double weights = params_.weight_centre + params_.weight_width + params_.weight_orientation + params_.weight_distance;
      c.score = 1.0 - (params_.weight_centre * cost_centre + params_.weight_width * cost_width +
                       params_.weight_orientation * cost_orientation + params_.weight_distance * cost_distance) / weights;
      // The side/top choice: tall objects favour side grasps, flat wide ones top grasps; side grasps get the bias.
      const double tall = height / std::max(1e-6, height + extent);
      c.choice_value = c.type == GraspType::kSide ? c.score * params_.side_bias * tall : c.score * (1.0 - tall);
    }
    out.candidates.push_back(c);
  };

  // ---- side grasps: pre-grasps on the ellipse around the box, approach through its centre ----
  {
    const double grasp_above = gripper.gripper_height_m / 2 + params_.side_height_padding_m;
    const double grasp_z = surface_z + grasp_above;
    const bool tall_enough = height >= grasp_above + params_.side_min_height_above_grasp_m;
    // The object's footprint: all its points from above the fingers' lower edge, projected. The
    // camera sees the lower sides only in part, but the top from above, so this is the safe
    // width (an object wider above the fingers than at them is measured too wide, never too narrow).
    w.band_xy.clear();
    for (const Vec3f& p : w.points)
      if (p.z() >= grasp_z - gripper.gripper_height_m / 2) w.band_xy.emplace_back(p.x(), p.y());
    if (w.band_xy.size() < 3)
      for (const Vec3f& p : w.points) w.band_xy.emplace_back(p.x(), p.y());
    // The far side the camera does not see: the hull mirrored through the centre joins it (the
    // article's objects are symmetric about their vertical axis; for others this errs wide).
    hull_candidates(w.band_xy, 0.002, w.extremes, w.hull_xy);
    w.hull_xy = perception::convex_hull(std::move(w.hull_xy));
    const std::size_t visible = w.hull_xy.size();
    for (std::size_t i = 0; i < visible; ++i) w.hull_xy.push_back(2 * centre_xy - w.hull_xy[i]);
    w.hull_xy = perception::convex_hull(std::move(w.hull_xy));  // widths along any direction come from its vertices
    const Vec2d major = exclude.axis, minor = perpendicular(major);
    const double a = object.extent_m.x() / 2 + params_.pre_grasp_distance_m;
    const double b = object.extent_m.y() / 2 + params_.pre_grasp_distance_m;
    for (int k = 0; k < params_.num_side_samples; ++k) {
      const double theta = 2 * kPi * k / params_.num_side_samples;
      const Vec2d on_ellipse = centre_xy + a * std::cos(theta) * major + b * std::sin(theta) * minor;
      const Vec2d x = (centre_xy - on_ellipse).normalized();
      const Vec2d y = perpendicular(x);
      const Vec2d along = projected_span(w.hull_xy, x), across = projected_span(w.hull_xy, y);
      const Vec2d g = 0.5 * (along.x() + along.y()) * x + 0.5 * (across.x() + across.y()) * y;
      const double yaw = std::atan2(x.y(), x.x());
      const Vec2d pre = g - ((along.y() - along.x()) / 2 + params_.pre_grasp_distance_m) * x;
      for (Arm arm : arms) {
        GraspCandidate c;
        c.type = GraspType::kSide;
        c.arm = arm;
        c.pose = make_gripper_pose(Vec3d(g.x(), g.y(), grasp_z), yaw, 0.0);
        c.pre_grasp = make_gripper_pose(Vec3d(pre.x(), pre.y(), grasp_z), yaw, 0.0);
        c.width_m = across.y() - across.x();
        const Vec2d range = robot_.yaw_range_rad(arm);
        if (c.width_m > max_width) c.rejected = Rejection::kWidth;
        else if (!tall_enough) c.rejected = Rejection::kHeight;
        else if (yaw < range.x() - 1e-9 || yaw > range.y() + 1e-9) c.rejected = Rejection::kYawRange;
        finish(c);
      }
    }
  }

  // ---- top grasps: one per top voxel, x along the local ridge, pitched down ----
  {
    w.top_band.clear();
    for (const Vec3f& p : w.points)
      if (p.z() >= top_z - params_.top_band_m) w.top_band.push_back(p);
    // One sample per top voxel; the band is one voxel high, so grasps stacked in z merge.
    voxel_centroids(w.top_band, params_.top_voxel_m, params_.top_band_m + 1e-6, w.cells, w.cell_of, w.top_samples);
    // The ridge direction comes from the neighbourhood on the (coarse) top voxel grid; the width
    // between the fingers from the finer grid, of the points high enough to be between them.
    voxel_centroids(w.points, params_.object_voxel_m, params_.object_voxel_m, w.cells, w.cell_of, w.thinned);
    voxel_centroids(w.thinned, params_.top_voxel_m, params_.top_voxel_m, w.cells, w.cell_of, w.coarse);
    PointAdaptor adaptor{w.coarse};
    KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    const float radius = float(gripper.max_opening_m);
    const double pitch = params_.top_pitch_deg * kDeg;
    const double lowest_tips = top_z - params_.top_band_m - params_.top_grasp_depth_m;
    // The pitched fingers reach this far below the tips' centre line, and cover this along the
    // approach behind and ahead of the tips.
    const double finger_drop = gripper.gripper_height_m / 2 * std::cos(pitch);
    const double slab_behind = gripper.finger_length_m * std::cos(pitch);
    const double slab_ahead = gripper.gripper_height_m / 2 * std::sin(pitch) + params_.object_voxel_m;
    const double edge_behind = params_.object_voxel_m - gripper.gripper_height_m / 2 * std::sin(pitch);
    // Highest first, so each sample's scan stops at its fingers' lower edge.
    w.upper.clear();
    for (const Vec3f& p : w.thinned)
      if (p.z() >= lowest_tips - finger_drop) w.upper.push_back(p);
    std::sort(w.upper.begin(), w.upper.end(), [](const Vec3f& a, const Vec3f& b) { return a.z() > b.z(); });
    for (const Vec3f& sample : w.top_samples) {
      w.found.clear();
      tree.radiusSearch(sample.data(), radius * radius, w.found, nanoflann::SearchParams(32, 0, false));
      // Principal horizontal direction of the neighbourhood.
      Vec2d mean = Vec2d::Zero();
      for (const auto& [i, d2] : w.found) mean += w.coarse[i].head<2>().cast<double>();
      mean /= double(std::max<std::size_t>(1, w.found.size()));
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (const auto& [i, d2] : w.found) {
        const Vec2d d = w.coarse[i].head<2>().cast<double>() - mean;
        cov += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const Vec2d ridge = eig.eigenvectors().col(1);
      // The tips close top_grasp_depth_m below the sample (at most half its height), but the fingers'
      // lower edges, pitched, stay above the surface.
      const double depth = std::min(params_.top_grasp_depth_m, 0.5 * (double(sample.z()) - surface_z));
      const double grasp_z = std::max(double(sample.z()) - std::max(0.0, depth), surface_z + finger_drop + 0.003);
      const double pre_z = std::max(double(sample.z()) + params_.pre_grasp_distance_m, surface_z + params_.pre_grasp_distance_m);
      for (Arm arm : arms) {
        // Of the ridge's two directions the one nearer the arm's yaw range, clamped into it.
        const Vec2d range = robot_.yaw_range_rad(arm);
        const double mid = 0.5 * (range.x() + range.y());
        double yaw = std::atan2(ridge.y(), ridge.x());
        if (std::abs(wrap_angle(yaw - mid)) > kPi / 2) yaw = wrap_angle(yaw + kPi);
        yaw = mid + wrap_angle(yaw - mid);
        const double clamped = std::clamp(yaw, range.x(), range.y());
        GraspCandidate c;
        c.type = GraspType::kTop;
        c.arm = arm;
        c.yaw_clamped = std::abs(clamped - yaw) > 1e-9;
        const Vec2d x(std::cos(clamped), std::sin(clamped)), y = perpendicular(x);
        // Width across the closing axis of the material between the finger tips' slab, above the tips.
        const Vec2d s(sample.x(), sample.y());
        // The tips close symmetrically about the sample, so the material must fit on both sides of
        // it: the width to fit is twice the farther side (stop as soon as it cannot). Thinned
        // points sit up to half a voxel in.
        const double reach2 = double(radius) * radius, half_fit = (max_width - params_.object_voxel_m) / 2;
        const float lowest = float(grasp_z - finger_drop);
        // Low objects touch the pitched fingers at their lower edges, which sit behind the tips:
        // there must be material there, or the grasp is at the object's end and closes beside it.
        double lo = 0.0, hi = 0.0;
        bool contact = false;
        for (const Vec3f& p : w.upper) {
          if (p.z() < lowest) break;
          const Vec2d d = p.head<2>().cast<double>() - s;
          const double along = d.dot(x);
          if (along < -slab_behind || along > slab_ahead || d.squaredNorm() > reach2) continue;
          const double t = d.dot(y);
          lo = std::min(lo, t), hi = std::max(hi, t);
          contact = contact || along <= edge_behind;
          if (-lo > half_fit || hi > half_fit) break;
        }
        c.width_m = hi - lo + params_.object_voxel_m;
        if (-lo > half_fit || hi > half_fit) c.rejected = Rejection::kWidth;
        else if (!contact) c.rejected = Rejection::kContact;
        c.pose = make_gripper_pose(Vec3d(s.x(), s.y(), grasp_z), clamped, pitch);
        c.pre_grasp = make_gripper_pose(Vec3d(s.x(), s.y(), pre_z), clamped, pitch);
        finish(c);
      }
    }
  }

  for (int i = 0; i < int(out.candidates.size()); ++i) {
    ++out.rejections[std::size_t(out.candidates[i].rejected)];
    if (out.candidates[i].rejected == Rejection::kNone) out.ranked.push_back(i);
  }
  std::stable_sort(out.ranked.begin(), out.ranked.end(), [&](int a, int b) {
    return out.candidates[a].choice_value > out.candidates[b].choice_value;
  });
  out.rejections[0] = 0;
  if (out.ranked.empty()) {
    // The filter that rejected most candidates is the reason.
    int worst = 1;
    for (int r = 2; r < kNumRejections; ++r)
      if (out.rejections[r] > out.rejections[worst]) worst = r;
    out.reason = out.candidates.empty() ? "no candidates (object without points)"
                                        : std::string("no feasible grasp; most candidates failed: ") + rejection_name(Rejection(worst));
    return out;
  }

  out.waypoints = waypoints(out.candidates[out.ranked.front()]);
  return out;
}

std::vector<Waypoint> GraspPlanner::waypoints(const GraspCandidate& chosen) const {
  std::vector<Waypoint> out;
  const Pose rest = robot_.rest_pose(chosen.arm, surface_height_);
  const double open = robot_.gripper.max_opening_m;
  const Vec3d x = chosen.pose.linear().col(0);
  const double yaw = std::atan2(x.y(), x.x());
  const Pose level_pre = make_gripper_pose(chosen.pre_grasp.translation(), yaw, 0.0);
  const Eigen::Quaterniond q_rest(rest.linear()), q_pre(level_pre.linear());
  out.push_back({"start", rest, open});
  for (int k = 1; k <= params_.reach_waypoints; ++k) {
    const double t = double(k) / (params_.reach_waypoints + 1);
    Pose T = Pose::Identity();
    T.linear() = q_rest.slerp(t, q_pre).toRotationMatrix();
    T.translation() = (1 - t) * rest.translation() + t * level_pre.translation();
    out.push_back({"reach", T, open});
  }
  out.push_back({"pre_grasp", level_pre, open});
  if (chosen.type == GraspType::kTop) out.push_back({"pre_grasp_pitched", chosen.pre_grasp, open});
  out.push_back({"grasp", chosen.pose, open});
  out.push_back({"close", chosen.pose, chosen.width_m});
  Pose lifted = chosen.pose;
  lifted.translation().z() += params_.lift_m;
  out.push_back({"lift", lifted, chosen.width_m});
  out.push_back({"retreat", rest, chosen.width_m});
  return out;
}

std::vector<ObjectGrasps> GraspPlanner::plan_all() {
  const double start = now_ms();
  std::vector<ObjectGrasps> out;
  if (segmentation_)
    for (int i = 0; i < int(segmentation_->objects.size()); ++i) out.push_back(plan(i));
  timings_.planning_ms = now_ms() - start;
  return out;
}

}  // namespace tablegrasp::grasping
