#include "tablegrasp/grasping/grasp_planner.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/core/stopwatch.hpp"
#include "tablegrasp/perception/plane.hpp"

namespace tablegrasp::grasping {

namespace {

// The workspace around the robot's centre reaches this far beyond the arm, fingers and gripper.
constexpr double kWorkspaceMargin_m = 0.05;
// Side grasps: the hull of the footprint from column extremes this wide.
constexpr double kHullColumn_m = 0.002;
// Fewer footprint points than this go to the hull as they are.
constexpr std::size_t kMinPointsForColumns = 64;
constexpr int kMaxHullColumns = 4096;
// A segment whose voxel grid would have more cells than this keeps its points unthinned.
constexpr std::size_t kMaxVoxelCells = std::size_t(1) << 24;
// The top grasp's width scan reads the points this many at a time.
constexpr std::size_t kWidthScanLanes = 4;
// The forearm cone's far end is an arc of this many steps.
constexpr int kConeArcSteps = 4;
// Ranking: the centre distance is normalised by at least this half extent.
constexpr double kMinHalfExtent_m = 0.01;
// Top grasps: the pitched fingers' lower edges stay this far above the surface.
constexpr double kFingerSurfaceClearance_m = 0.003;
// A plane whose normal has less z than this is not horizontal enough to take heights from.
constexpr double kMinNormalZ = 1e-6;
// Yaw comparisons allow this much rounding.
constexpr double kYawTolerance_rad = 1e-9;
// Top band voxels are this much higher than the band, so the band is one voxel high.
constexpr double kBandVoxelSlack_m = 1e-6;
// The ridge's neighbour grid has at most this many cells (wider cells beyond).
constexpr std::size_t kMaxRadiusGridCells = std::size_t(1) << 18;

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

struct VoxelScratch {
  std::vector<std::uint32_t> slots, occupied;
  std::vector<Eigen::Vector4f> sums;
};

// Voxel-grid thinning: the centroid of each occupied voxel, in the order the points first reach
// them (deterministic). A dense grid of slots over the points' bounds (4 bytes a voxel, so a
// large segment's grid stays in cache) numbers the occupied voxels; their sums lie side by side.
// The grid stays zeroed between calls (only the occupied slots are cleared); `slots`, `occupied`
// and `sums` are reused scratch.
void voxel_centroids(const std::vector<Vec3f>& points, double voxel_m, double voxel_z_m, VoxelScratch& scratch,
                     std::vector<Vec3f>& out) {
  out.clear();
  if (points.empty()) return;
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : points) box.extend(p);
  const Eigen::Array3f inv(float(1.0 / voxel_m), float(1.0 / voxel_m), float(1.0 / voxel_z_m));
  const Eigen::Array3i dims = ((box.max() - box.min()).array() * inv).floor().cast<int>() + 1;
  const std::size_t num_cells = std::size_t(dims.x()) * dims.y() * dims.z();
  if (num_cells > kMaxVoxelCells) {  // a huge segment: every point stands for itself
    detail::assign_with_headroom(out, points.begin(), points.end());
    return;
  }
  std::vector<std::uint32_t>& slots = scratch.slots;             // 1 + the voxel's number; 0 = empty
  if (slots.size() < num_cells) slots.resize(2 * num_cells, 0);  // twice: flying pixels make a box jump
  // One spare entry: each point writes the next voxel's entries, and counts them only when its
  // voxel is new (no branch: a new voxel is a coin toss on a fine grid).
  detail::reserve_with_headroom(scratch.occupied, points.size() + 1);
  detail::reserve_with_headroom(scratch.sums, points.size() + 1);
  scratch.occupied.resize(points.size() + 1);
  scratch.sums.resize(points.size() + 1);
  std::uint32_t* occupied = scratch.occupied.data();
  Eigen::Vector4f* sums = scratch.sums.data();
  std::uint32_t num_occupied = 0;
  // Offsets from the box's corner are >= 0, so truncation is the floor.
  const float x0 = box.min().x(), y0 = box.min().y(), z0 = box.min().z(), ix = inv.x(), iz = inv.z();
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  for (const Vec3f& p : points) {
    const int cx = std::min(int((p.x() - x0) * ix), nx - 1), cy = std::min(int((p.y() - y0) * ix), ny - 1);
    const int cz = std::min(int((p.z() - z0) * iz), nz - 1);
    const std::uint32_t c = std::uint32_t((cz * ny + cy) * nx + cx);
    occupied[num_occupied] = c;
    sums[num_occupied].setZero();
    const std::uint32_t slot = slots[c];
    num_occupied += slot == 0;
    const std::uint32_t index = slot == 0 ? num_occupied : slot;
    slots[c] = index;
    // Component by component: a Vector4f built from the point goes through the stack in parts,
    // and the packed add's load of it stalls on those stores.
    Eigen::Vector4f& sum = sums[index - 1];
    sum.x() += p.x(), sum.y() += p.y(), sum.z() += p.z(), sum.w() += 1.0f;
  }
  scratch.occupied.resize(num_occupied);
  scratch.sums.resize(num_occupied);
  for (const Eigen::Vector4f& sum : scratch.sums) out.push_back(sum.head<3>() / sum.w());
  for (std::uint32_t c : scratch.occupied) slots[c] = 0;
}

// Points whose convex hull in x-y is (within `column_m`) that of all: per column of x the lowest
// and highest y, per row of y the lowest and highest x. Cuts the hull's sort from thousands of
// points to a few hundred.
void hull_candidates(const std::vector<Vec2d>& points, double column_m, std::vector<Vec2d>& extremes,
                     std::vector<Vec2d>& out) {
  out.clear();
  if (points.size() < kMinPointsForColumns) {
    detail::assign_with_headroom(out, points.begin(), points.end());
    return;
  }
  Eigen::AlignedBox2d box;
  for (const Vec2d& p : points) box.extend(p);
  const int nx = int((box.max().x() - box.min().x()) / column_m) + 1,
            ny = int((box.max().y() - box.min().y()) / column_m) + 1;
  if (nx > kMaxHullColumns || ny > kMaxHullColumns) {
    detail::assign_with_headroom(out, points.begin(), points.end());
    return;
  }
  // extremes: [column lo y, column hi y] then [row lo x, row hi x]; NaN marks an empty slot.
  detail::reserve_with_headroom(extremes, std::size_t(2 * (nx + ny)));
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

// The points' horizontal spread within a fixed radius of a query, on a dense grid of cells at
// least a radius wide, so a query scans the 27 cells around its own. The points are kept in cell
// order, one array per axis, so a query reads them in runs. Rebuilt per object into reused buffers
// (a kd-tree allocates its nodes on every build; the planner allocates nothing once warm).
class SpreadGrid {
 public:
  void build(const std::vector<Vec3f>& points, float radius) {
    radius2_ = radius * radius;
    cell_start_.clear();
    if (points.empty()) return;
    Eigen::AlignedBox3f box;
    for (const Vec3f& p : points) box.extend(p);
    origin_ = box.min();
    inv_cell_ = 1.0f / radius;
    std::size_t num_cells = 0;
    for (;;) {
      dims_ = ((box.max() - box.min()).array() * inv_cell_).floor().cast<int>() + 1;
      num_cells = std::size_t(dims_.x()) * std::size_t(dims_.y()) * std::size_t(dims_.z());
      if (num_cells <= kMaxRadiusGridCells) break;
      inv_cell_ *= 0.5f;  // wider cells: still at least a radius, more points each
    }
    // Counting sort of the points by cell: cell c holds entries cell_start_[c] .. cell_start_[c + 1].
    detail::reserve_with_headroom(cell_start_, num_cells + 1);
    detail::reserve_with_headroom(fill_, num_cells);
    detail::reserve_with_headroom(cell_of_, points.size());
    for (auto* axis : {&x_, &y_, &z_}) detail::reserve_with_headroom(*axis, points.size());
    cell_start_.assign(num_cells + 1, 0);
    cell_of_.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Array3i c = cell(points[i]).min(dims_ - 1);
      cell_of_[i] = std::uint32_t((std::size_t(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x());
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < num_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    for (auto* axis : {&x_, &y_, &z_}) axis->resize(points.size());
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::uint32_t k = fill_[cell_of_[i]]++;
      x_[k] = points[i].x(), y_[k] = points[i].y(), z_[k] = points[i].z();
    }
  }

  // The principal horizontal direction of the points closer than the radius to `q`: the ridge a
  // top grasp closes across. One pass of sums about q (in double; the offsets are small).
  Vec2d principal_direction(const Vec3f& q) const {
    // Two sums a lane: (sx, sy), (sxx, syy), (n, sxy). Each lane takes the scalar sum's operations
    // in its order, so the sums are those of one sum at a time, in half the adds.
    detail::DoubleLanes sums = {}, squares = {}, count_cross = {};
    if (!cell_start_.empty()) {
      const Eigen::Array3f offset = ((q - origin_).array() * inv_cell_).floor();
      if (!(offset < -1.0f).any() && !(offset > dims_.cast<float>()).any()) {  // else beyond every cell's reach
        const Eigen::Array3i centre = offset.cast<int>();
        const Eigen::Array3i lo = (centre - 1).max(0), hi = (centre + 1).min(dims_ - 1);
        for (int z = lo.z(); z <= hi.z(); ++z)
          for (int y = lo.y(); y <= hi.y(); ++y) {
            const std::size_t row = (std::size_t(z) * dims_.y() + y) * dims_.x();
            for (std::uint32_t k = cell_start_[row + lo.x()]; k < cell_start_[row + hi.x() + 1]; ++k) {
              const float dx = x_[k] - q.x(), dy = y_[k] - q.y(), dz = z_[k] - q.z();
              const double in = dx * dx + dy * dy + dz * dz < radius2_ ? 1.0 : 0.0;
              const detail::DoubleLanes d = {dx, dy}, u = in * d;  // (ux, uy)
              sums += u, squares += u * d, count_cross += detail::DoubleLanes{in, u[0] * dy};
            }
          }
      }
    }
    const double n = count_cross[0], sx = sums[0], sy = sums[1], sxx = squares[0], sxy = count_cross[1],
                 syy = squares[1];
    const double inv_n = 1.0 / std::max(1.0, n);
    Eigen::Matrix2d cov;
    cov << sxx - sx * sx * inv_n, sxy - sx * sy * inv_n, sxy - sx * sy * inv_n, syy - sy * sy * inv_n;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    return eig.eigenvectors().col(1);
  }

 private:
  Eigen::Array3i cell(const Vec3f& p) const { return ((p - origin_).array() * inv_cell_).cast<int>(); }

  float radius2_ = 0.0f, inv_cell_ = 1.0f;
  Vec3f origin_ = Vec3f::Zero();
  Eigen::Array3i dims_ = Eigen::Array3i::Zero();
  std::vector<std::uint32_t> cell_start_, cell_of_, fill_;
  std::vector<float> x_, y_, z_;  // the points in cell order
};

}  // namespace

// ---- parameters ------------------------------------------------------------------------------

void GraspParams::visit(ParamVisitor& v) {
  v.field("num_side_samples", num_side_samples,
          "side grasps: pre-grasp poses on the ellipse around the object, equal angular steps");
  v.field("pre_grasp_distance_m", pre_grasp_distance_m,
          "side: pre-grasp this far outside the object along the approach; top: this far above the sample");
  v.field("side_grasp_depth_m", side_grasp_depth_m,
          "side grasps: the finger tips reach this far past the object's centre, at most to its far side (a "
          "cylinder held at its widest line between the pads, not at the tips)");
  v.field("side_height_padding_m", side_height_padding_m,
          "side grasp height above the surface: half the gripper height plus this");
  v.field("side_min_height_above_grasp_m", side_min_height_above_grasp_m,
          "side grasps need the object's top this far above the grasp height");
  v.field("top_band_m", top_band_m, "top samples: object points within this below its highest point...");
  v.field("top_voxel_m", top_voxel_m, "...one sample per voxel of this size");
  v.field("top_grasp_depth_m", top_grasp_depth_m,
          "top grasps close the finger tips this far below the sample (at most half its height)");
  v.field("top_pitch_deg", top_pitch_deg, "top grasps: the gripper pitched down by this");
  v.field("top_max_yaw_clamp_deg", top_max_yaw_clamp_deg,
          "top grasps whose ridge lies beyond the arm's yaw range are turned to its limit, by at most this (further, "
          "the pads meet the object's faces at a slant and squeeze it out in physics)");
  v.field("object_voxel_m", object_voxel_m, "the object's points are thinned to this grid for the kd-tree");
  v.field("cone_opening_deg", cone_opening_deg, "alpha: opening angle of the forearm collision cone");
  v.field("obstacle_min_height_m", obstacle_min_height_m,
          "points this high above the plane or higher are obstacles (objects always are)...");
  v.field("obstacle_max_height_m", obstacle_max_height_m, "...up to this height");
  v.field("target_margin_m", target_margin_m, "unlabelled points this close to the target's box count as the target's");
  v.field("collision_cell_m", collision_cell_m, "cell size of the 2D obstacle grid");
  v.field("lift_m", lift_m, "waypoint: lift the grasped object this far");
  v.field("reach_waypoints", reach_waypoints, "intermediate waypoints on the line from the rest pose to the pre-grasp");
  v.field("weight_centre", weight_centre, "ranking weight: distance of the grasp to the object centre");
  v.field("weight_width", weight_width, "ranking weight: object width against the gripper's preferred width");
  v.field("weight_orientation", weight_orientation,
          "ranking weight: angle between the approach and the line from the shoulder");
  v.field("weight_distance", weight_distance, "ranking weight: distance from the shoulder");
  v.field("side_bias", side_bias,
          "side grasp scores are scaled by this in the side/top choice (side grasps are faster)");
}

void GraspParams::validate() const {
  if (num_side_samples < 0 || num_side_samples > 3600)
    check::fail("grasping.num_side_samples", num_side_samples, "must be in [0, 3600]");
  check::in_range("grasping.pre_grasp_distance_m", pre_grasp_distance_m, 0.0, 1.0);
  check::in_range("grasping.side_height_padding_m", side_height_padding_m, 0.0, 1.0);
  check::in_range("grasping.side_grasp_depth_m", side_grasp_depth_m, 0.0, 0.5);
  check::in_range("grasping.side_min_height_above_grasp_m", side_min_height_above_grasp_m, 0.0, 1.0);
  check::in_range("grasping.top_band_m", top_band_m, 0.001, 1.0);
  check::in_range("grasping.top_voxel_m", top_voxel_m, 0.001, 0.5);
  check::in_range("grasping.top_grasp_depth_m", top_grasp_depth_m, 0.0, 0.5);
  check::in_range("grasping.top_pitch_deg", top_pitch_deg, 0.0, 90.0);
  check::in_range("grasping.top_max_yaw_clamp_deg", top_max_yaw_clamp_deg, 0.0, 90.0);
  check::in_range("grasping.object_voxel_m", object_voxel_m, 0.001, 0.1);
  check::in_range("grasping.cone_opening_deg", cone_opening_deg, 0.0, 170.0);
  check::in_range("grasping.obstacle_min_height_m", obstacle_min_height_m, 0.0, 1.0);
  check::less("grasping.obstacle_min_height_m", obstacle_min_height_m, "grasping.obstacle_max_height_m",
              obstacle_max_height_m);
  check::in_range("grasping.obstacle_max_height_m", obstacle_max_height_m, 0.0, 5.0);
  check::in_range("grasping.target_margin_m", target_margin_m, 0.0, 0.2);
  check::in_range("grasping.collision_cell_m", collision_cell_m, 0.002, 0.2);
  check::in_range("grasping.lift_m", lift_m, 0.0, 1.0);
  if (reach_waypoints < 0 || reach_waypoints > 100)
    check::fail("grasping.reach_waypoints", reach_waypoints, "must be in [0, 100]");
  for (auto [name, w] : {std::pair{"grasping.weight_centre", weight_centre},
                         {"grasping.weight_width", weight_width},
                         {"grasping.weight_orientation", weight_orientation},
                         {"grasping.weight_distance", weight_distance}})
    check::in_range(name, w, 0.0, 100.0);
  if (weight_centre + weight_width + weight_orientation + weight_distance <= 0)
    throw InvalidArgument("grasping: the four ranking weights must not all be 0");
  check::in_range("grasping.side_bias", side_bias, 0.01, 100.0);
}

Vec2d approach_heading(const Pose& gripper) {
  const Vec3d y = gripper.linear().col(1);  // (-sin yaw, cos yaw, 0)
  return Vec2d(y.y(), -y.x()).normalized();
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
  std::vector<Vec3f> points;            // the target's points
  std::vector<Vec3f> thinned;           // ... on the object voxel grid (kd-tree input)
  std::vector<Vec3f> top_band;          // points near the top
  std::vector<Vec3f> top_samples;       // ... one per top voxel
  std::vector<Vec2d> band_xy;           // points at the side grasp's finger height (x-y)
  std::vector<Vec2d> hull_input;        // ... the hull's candidates
  std::vector<Vec2d> hull_xy;           // ... their convex hull
  std::vector<Vec3f> upper;             // ... those high enough to be between top-grasp fingers, highest first
  std::vector<float> upper_x, upper_y;  // ... their x and y (the width scan's inputs, one array per axis)
  std::vector<Vec3f> coarse;            // the target's points on the top voxel grid (for the ridge)
  SpreadGrid coarse_grid;               // ... their spread within the opening
  VoxelScratch voxels;                  // the thinning's grid and sums
  std::vector<Vec2d> extremes;
  CollisionRegions regions;  // the collision test's regions of the candidate being tested

  // Room for an object of `num_points` points in every buffer that holds at most one entry per
  // point (with headroom: objects' point counts change with the noise from frame to frame).
  void reserve(std::size_t num_points) {
    for (auto* b : {&points, &thinned, &top_band, &top_samples, &upper, &coarse})
      detail::reserve_with_headroom(*b, num_points);
    for (auto* b : {&upper_x, &upper_y}) detail::reserve_with_headroom(*b, num_points + kWidthScanLanes);
    detail::reserve_with_headroom(band_xy, num_points + 2);  // all points when too few are high enough
  }
};

// What the sampling, filtering and scoring steps share about the object being planned for.
struct GraspPlanner::Target {
  Target(const perception::ObjectSegment& o, Work& w) : object(o), work(w) {}
  const perception::ObjectSegment& object;
  Work& work;                       // the buffers planning for it uses (one set per object planned at the same time)
  Vec2d centre_xy = Vec2d::Zero();  // box centre, base x-y
  double surface_z = 0.0;           // the height of what it stands on: the plane, or the object under it
  float top_z = -HUGE_VALF;         // its highest point
  double extent = 0.0;              // its larger horizontal extent
  double max_width = 0.0;           // widest object the open fingers close around
  TargetExclusion exclude;          // points that are no obstacles for it
  std::array<int, 2> shoulder_state{-1, -1};  // per arm: -1 untested, 0 blocked, 1 free
};

GraspPlanner::GraspPlanner(const RobotParams& robot, const GraspParams& params) : robot_(robot), params_(params) {
  works_.push_back(std::make_unique<Work>());
  robot_.validate();
  params_.validate();
}
GraspPlanner::~GraspPlanner() = default;
GraspPlanner::GraspPlanner(GraspPlanner&&) noexcept = default;
GraspPlanner& GraspPlanner::operator=(GraspPlanner&&) noexcept = default;

void GraspPlanner::set_frame(const Frame& frame, ThreadPool* pool) {
  const Stopwatch clock;
  has_frame_ = false;  // a frame that fails its checks leaves none
  const std::size_t size = std::size_t(std::max(0, frame.width)) * std::size_t(std::max(0, frame.height));
  if (frame.width < 0 || frame.height < 0 || frame.points.size() != size)
    throw InvalidArgument("grasp planner: the frame's points (" + std::to_string(frame.points.size()) +
                          ") do not fill its image of " + std::to_string(frame.width) + " x " +
                          std::to_string(frame.height));
  if (frame.labels.size() != size)
    throw InvalidArgument("grasp planner: the segmentation does not belong to this cloud (label count " +
                          std::to_string(frame.labels.size()) + ", points " + std::to_string(size) + ")");
  if (!frame.heights.empty() && frame.heights.size() != size)
    throw InvalidArgument("grasp planner: the frame's heights (" + std::to_string(frame.heights.size()) +
                          ") must be empty or one per point (" + std::to_string(size) + ")");
  // Keep copies of what plan() reads (the objects' shapes and points, the plane), so the frame's
  // owner may reuse its buffers; checked on the way.
  objects_.resize(frame.objects.size());
  object_points_.clear();
  object_points_.reserve(size);  // objects do not share pixels
  object_start_.assign(1, 0);
  for (std::size_t k = 0; k < frame.objects.size(); ++k) {
    const perception::ObjectSegment& o = frame.objects[k];
    if (o.id < 1 || o.id > 0xFFFF)
      throw InvalidArgument("grasp planner: object id " + std::to_string(o.id) + " must be in [1, 65535]");
    perception::check_base(o, "grasp planner: ");
    for (int pixel : o.pixels) {
      if (pixel < 0 || std::size_t(pixel) >= size)
        throw InvalidArgument("grasp planner: object " + std::to_string(o.id) + " has pixel " + std::to_string(pixel) +
                              " outside the image");
      object_points_.push_back(frame.points[std::size_t(pixel)]);
    }
    object_start_.push_back(object_points_.size());
    perception::ObjectSegment& shape = objects_[k];  // all but the pixels: their points are kept instead
    shape.id = o.id;
    shape.centroid = o.centroid;
    shape.height_m = o.height_m;
    shape.base_m = o.base_m;
    shape.major_axis = o.major_axis;
    shape.minor_axis = o.minor_axis;
    shape.extent_m = o.extent_m;
    shape.box_pose = o.box_pose;
  }
  perception::copy_support_plane(frame.plane, plane_);
  surface_height_ = plane_.found ? plane_.height_m : 0.0;
  if (plane_.found)
    obstacles_.build(frame.points, frame_heights(frame), frame.labels, params_.obstacle_min_height_m,
                     params_.obstacle_max_height_m, workspace_centre(), workspace_radius(), params_.collision_cell_m,
                     pool);
  else
    obstacles_ = ObstacleMap{};
  has_frame_ = true;
  timings_.obstacles_ms = clock.elapsed_ms();
}

View<float> GraspPlanner::frame_heights(const Frame& frame) {
  if (!frame.heights.empty()) return frame.heights;
  const perception::PlaneF plane(plane_.plane);
  heights_.resize(frame.points.size());
  for (std::size_t i = 0; i < frame.points.size(); ++i) heights_[i] = plane.signed_distance(frame.points[i]);
  return heights_;
}

Vec2d GraspPlanner::workspace_centre() const { return {robot_.centre_x_m, robot_.centre_y_m}; }

// Everything the arms, the cone to the robot's centre and the gripper can cover.
double GraspPlanner::workspace_radius() const {
  const auto& a = robot_.arm;
  const Vec2d centre = workspace_centre();
  const double shoulder_distance =
      Vec2d(a.shoulder_forward_m - centre.x(), a.shoulder_lateral_m + std::abs(centre.y())).norm();
  return shoulder_distance + a.upper_arm_length_m + a.forearm_length_m + robot_.gripper.finger_length_m +
         robot_.gripper.open_gripper_diameter_m + kWorkspaceMargin_m;
}

TargetExclusion GraspPlanner::target_exclusion(const perception::ObjectSegment& object) const {
  TargetExclusion exclude;
  exclude.label = std::uint16_t(object.id);
  exclude.centre = object.box_pose.translation().head<2>();
  exclude.axis = object.major_axis.head<2>().normalized();
  exclude.half_extent = object.extent_m.head<2>() / 2 + Vec2d::Constant(params_.target_margin_m);
  // A stacked object's fingers stay above the top it stands on: what is as low as that top is no
  // obstacle, as the table is none for an object standing on it.
  if (object.base_m > 0) exclude.min_height_m = float(object.base_m + params_.obstacle_min_height_m);
  return exclude;
}

GraspPlanner::CollisionRegions GraspPlanner::collision_regions(const GraspCandidate& c) const {
  CollisionRegions r;
  collision_regions(c, r);
  return r;
}

void GraspPlanner::collision_regions(const GraspCandidate& c, CollisionRegions& r) const {
  const Vec3d shoulder = robot_.shoulder(c.arm, surface_height_);
  r.shoulder = shoulder.head<2>();
  r.shoulder_radius = robot_.arm.upper_arm_length_m;
  r.grasp = c.pose.translation().head<2>();
  r.gripper_radius = robot_.gripper.open_gripper_diameter_m / 2;
  // Cone behind the grasp (finger tips back to the elbow), extended to the robot's centre. Its
  // apex is widened to the open gripper, so it covers the fingers' sweep on the approach too.
  const Vec2d back = -approach_heading(c.pose);
  const Vec2d side = perpendicular(back) * r.gripper_radius;
  const double length = robot_.gripper.finger_length_m + robot_.arm.forearm_length_m;
  const double half = deg_to_rad(params_.cone_opening_deg) / 2;
  std::vector<Vec2d>& points = r.cone_corners;
  points.assign({r.grasp + side, r.grasp - side, workspace_centre()});
  for (int k = 0; k <= kConeArcSteps; ++k) {
    const double a = -half + 2 * half * k / kConeArcSteps;
    points.push_back(r.grasp + length * (Eigen::Rotation2Dd(a) * back));
  }
  perception::convex_hull(points, r.forearm);
}

ObjectGrasps GraspPlanner::plan(int index) {
  ObjectGrasps out;
  plan(index, out);
  return out;
}

void GraspPlanner::plan(int index, ObjectGrasps& out) {
  if (!has_frame_) throw InvalidArgument("grasp planner: set_frame() must come before plan()");
  if (index < 0 || index >= int(objects_.size()))
    throw InvalidArgument("grasp planner: no object at index " + std::to_string(index) + " (the frame has " +
                          std::to_string(objects_.size()) + ")");
  plan(index, out, *works_.front());
}

void GraspPlanner::plan(int index, ObjectGrasps& out, Work& work) {
  Target target = make_target(index, work);
  out.object_id = target.object.id;
  out.candidates.clear();
  out.ranked.clear();
  out.rejections.fill(0);
  out.reason.clear();
  detail::reserve_with_headroom(out.candidates, robot_.arms().size() * std::size_t(params_.num_side_samples));
  sample_side_grasps(target, out);
  sample_top_grasps(target, out);
  rank(out);
  if (out.ranked.empty())
    out.waypoints.clear();
  else
    waypoints(out.candidates[out.ranked.front()], out.waypoints);
}

ObjectGrasps GraspPlanner::plan_object(int object_id) {
  if (!has_frame_) throw InvalidArgument("grasp planner: set_frame() must come before plan()");
  std::string ids;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].id == object_id) return plan(int(i));
    ids += (ids.empty() ? "" : ", ") + std::to_string(objects_[i].id);
  }
  throw InvalidArgument("object " + std::to_string(object_id) +
                        ": no such object in this frame (objects: " + (ids.empty() ? "none" : ids) + ")");
}

// The object's points, and the plane's height under its centre.
GraspPlanner::Target GraspPlanner::make_target(int index, Work& w) {
  const perception::ObjectSegment& object = objects_[std::size_t(index)];
  w.reserve(object_start_[std::size_t(index) + 1] - object_start_[std::size_t(index)]);
  w.points.assign(object_points_.begin() + std::ptrdiff_t(object_start_[std::size_t(index)]),
                  object_points_.begin() + std::ptrdiff_t(object_start_[std::size_t(index) + 1]));
  Target t(object, w);
  t.centre_xy = object.box_pose.translation().head<2>();
  const perception::Plane& plane = plane_.plane;
  // What the object stands on: the plane, or the top of the object under it (the fingers stay above that).
  t.surface_z =
      (std::abs(plane.normal.z()) > kMinNormalZ ? plane.height_at(t.centre_xy) : surface_height_) + object.base_m;
  for (const Vec3f& p : w.points) t.top_z = std::max(t.top_z, p.z());
  t.extent = std::max(object.extent_m.x(), object.extent_m.y());
  t.exclude = target_exclusion(object);
  t.max_width = robot_.gripper.max_opening_m - 2 * robot_.gripper.finger_clearance_m;
  return t;
}

// Side grasps: pre-grasps on the ellipse around the box, approach through its centre.
void GraspPlanner::sample_side_grasps(Target& t, ObjectGrasps& out) {
  Work& w = t.work;
  const GripperParams& gripper = robot_.gripper;
  const perception::ObjectSegment& object = t.object;
  const double grasp_above = gripper.gripper_height_m / 2 + params_.side_height_padding_m;
  const double grasp_z = t.surface_z + grasp_above;
  const bool tall_enough = object.height_m - object.base_m >= grasp_above + params_.side_min_height_above_grasp_m;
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
  hull_candidates(w.band_xy, kHullColumn_m, w.extremes, w.hull_input);
  perception::convex_hull(w.hull_input, w.hull_xy);
  detail::reserve_with_headroom(w.hull_input, 2 * w.hull_xy.size());
  w.hull_input = w.hull_xy;
  for (const Vec2d& p : w.hull_xy) w.hull_input.push_back(2 * t.centre_xy - p);
  perception::convex_hull(w.hull_input, w.hull_xy);  // widths along any direction come from its vertices
  const Vec2d major = t.exclude.axis, minor = perpendicular(major);
  const double a = object.extent_m.x() / 2 + params_.pre_grasp_distance_m;
  const double b = object.extent_m.y() / 2 + params_.pre_grasp_distance_m;
  for (int k = 0; k < params_.num_side_samples; ++k) {
    const double theta = 2 * kPi * k / params_.num_side_samples;
    const Vec2d on_ellipse = t.centre_xy + a * std::cos(theta) * major + b * std::sin(theta) * minor;
    const Vec2d x = (t.centre_xy - on_ellipse).normalized();
    const Vec2d y = perpendicular(x);
    const Vec2d along = projected_span(w.hull_xy, x), across = projected_span(w.hull_xy, y);
    // The tips past the centre by the grasp depth, so the pads hold the object's widest part.
    const double depth = std::min(params_.side_grasp_depth_m, (along.y() - along.x()) / 2);
    const Vec2d g = (0.5 * (along.x() + along.y()) + depth) * x + 0.5 * (across.x() + across.y()) * y;
    const double yaw = std::atan2(x.y(), x.x());
    const Vec2d pre = g - ((along.y() - along.x()) / 2 + depth + params_.pre_grasp_distance_m) * x;
    for (Arm arm : robot_.arms()) {
      GraspCandidate c;
      c.type = GraspType::kSide;
      c.arm = arm;
      c.pose = make_gripper_pose(Vec3d(g.x(), g.y(), grasp_z), yaw, 0.0);
      c.pre_grasp = make_gripper_pose(Vec3d(pre.x(), pre.y(), grasp_z), yaw, 0.0);
      c.width_m = across.y() - across.x();
      const Vec2d range = robot_.yaw_range_rad(arm);
      if (c.width_m > t.max_width)
        c.rejected = Rejection::kWidth;
      else if (!tall_enough)
        c.rejected = Rejection::kHeight;
      else if (yaw < range.x() - kYawTolerance_rad || yaw > range.y() + kYawTolerance_rad)
        c.rejected = Rejection::kYawRange;
      filter_and_score(t, c);
      out.candidates.push_back(c);
    }
  }
}

// Top grasps: one per top voxel, x along the local ridge, pitched down.
void GraspPlanner::sample_top_grasps(Target& t, ObjectGrasps& out) {
  Work& w = t.work;
  const GripperParams& gripper = robot_.gripper;
  w.top_band.clear();
  for (const Vec3f& p : w.points)
    if (p.z() >= t.top_z - params_.top_band_m) w.top_band.push_back(p);
  // One sample per top voxel; the band is one voxel high, so grasps stacked in z merge.
  voxel_centroids(w.top_band, params_.top_voxel_m, params_.top_band_m + kBandVoxelSlack_m, w.voxels, w.top_samples);
  // The ridge direction comes from the neighbourhood on the (coarse) top voxel grid; the width
  // between the fingers from the finer grid, of the points high enough to be between them.
  voxel_centroids(w.points, params_.object_voxel_m, params_.object_voxel_m, w.voxels, w.thinned);
  voxel_centroids(w.thinned, params_.top_voxel_m, params_.top_voxel_m, w.voxels, w.coarse);
  w.coarse_grid.build(w.coarse, float(gripper.max_opening_m));
  const double pitch = deg_to_rad(params_.top_pitch_deg);
  const double max_clamp = deg_to_rad(params_.top_max_yaw_clamp_deg) + kYawTolerance_rad;
  const double lowest_tips = t.top_z - params_.top_band_m - params_.top_grasp_depth_m;
  // The pitched fingers reach this far below the tips' centre line.
  const double finger_drop = gripper.gripper_height_m / 2 * std::cos(pitch);
  // Highest first, so each sample's scan stops at its fingers' lower edge.
  w.upper.clear();
  for (const Vec3f& p : w.thinned)
    if (p.z() >= lowest_tips - finger_drop) w.upper.push_back(p);
  std::sort(w.upper.begin(), w.upper.end(), [](const Vec3f& a, const Vec3f& b) { return a.z() > b.z(); });
  // A lane's worth more entries than points: the width scan reads them four at a time.
  w.upper_x.assign(w.upper.size() + kWidthScanLanes, 0.0f);
  w.upper_y.assign(w.upper.size() + kWidthScanLanes, 0.0f);
  for (std::size_t k = 0; k < w.upper.size(); ++k) w.upper_x[k] = w.upper[k].x(), w.upper_y[k] = w.upper[k].y();
  detail::reserve_with_headroom(out.candidates,
                                out.candidates.size() + 2 * robot_.arms().size() * w.top_samples.size());
  for (const Vec3f& sample : w.top_samples) {
    const Vec2d ridge = w.coarse_grid.principal_direction(sample);
    // The tips close top_grasp_depth_m below the sample (at most half its height), but the fingers'
    // lower edges, pitched, stay above the surface.
    const double depth = std::min(params_.top_grasp_depth_m, 0.5 * (double(sample.z()) - t.surface_z));
    const double wanted_z = double(sample.z()) - std::max(0.0, depth);
    // Where the pitched fingers' lower edges would keep the tips above that (a pen, a cloth), the
    // gripper comes straight down instead: then flat pads hold the object, not the fingers' edges.
    const bool straight_down = wanted_z < t.surface_z + finger_drop + kFingerSurfaceClearance_m;
    const double sample_pitch = straight_down ? kPi / 2 : pitch;
    const double grasp_z =
        std::max(wanted_z, t.surface_z + (straight_down ? 0.0 : finger_drop) + kFingerSurfaceClearance_m);
    const double pre_z =
        std::max(double(sample.z()) + params_.pre_grasp_distance_m, t.surface_z + params_.pre_grasp_distance_m);
    for (Arm arm : robot_.arms()) {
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
      c.yaw_clamped = std::abs(clamped - yaw) > kYawTolerance_rad;
      c.rejected = measure_top_width(t, Vec2d(sample.x(), sample.y()), clamped, grasp_z, sample_pitch, c.width_m);
      if (c.rejected == Rejection::kNone && std::abs(clamped - yaw) > max_clamp) c.rejected = Rejection::kYawRange;
      c.pose = make_gripper_pose(Vec3d(sample.x(), sample.y(), grasp_z), clamped, sample_pitch);
      c.pre_grasp = make_gripper_pose(Vec3d(sample.x(), sample.y(), pre_z), clamped, sample_pitch);
      filter_and_score(t, c);
      out.candidates.push_back(c);
    }
  }
}

// The width across the closing axis of the material between the finger tips' slab, above the
// tips, for a top grasp at sample `s` with approach yaw `yaw`: kWidth when it does not fit, kContact
// when the pitched fingers' lower edges would close beside the object, kNone otherwise.
Rejection GraspPlanner::measure_top_width(const Target& t, const Vec2d& s, double yaw, double grasp_z, double pitch,
                                          double& width_m) const {
  const Work& w = t.work;
  const GripperParams& gripper = robot_.gripper;
  const Vec2d x(std::cos(yaw), std::sin(yaw)), y = perpendicular(x);
  const double radius = float(gripper.max_opening_m);
  // The fingers reach this far below the tips' centre line, and cover this along the approach
  // behind and ahead of the tips.
  const double finger_drop = gripper.gripper_height_m / 2 * std::cos(pitch);
  const double slab_behind =
      std::max(gripper.finger_length_m * std::cos(pitch), gripper.gripper_height_m / 2 * std::sin(pitch));
  const double slab_ahead = gripper.gripper_height_m / 2 * std::sin(pitch) + params_.object_voxel_m;
  const double edge_behind = params_.object_voxel_m - gripper.gripper_height_m / 2 * std::sin(pitch);
  // The tips close symmetrically about the sample, so the material must fit on both sides of it:
  // the width to fit is twice the farther side (stop as soon as it cannot). Thinned points sit up
  // to half a voxel in.
  const double reach2 = radius * radius, half_fit = (t.max_width - params_.object_voxel_m) / 2;
  const float lowest = float(grasp_z - finger_drop);
  // Straight down, the tips' whole face is the fingers' lowest part: the material between them must
  // reach under the pads on both sides of the tips (at an object's end the pads press on its rim
  // only and squeeze it out).
  const bool flat_tips = pitch > kPi / 2 - 1e-6;
  const double pad_quarter = gripper.gripper_height_m / 4;
  // The points above the fingers' lower edge, four at a time without a branch (whether a point
  // is in the slab is a coin toss), the width's early exit every few steps. The extremes and flags
  // do not depend on the order the points come in. In float: the offsets from the sample are
  // differences of floats (the thinned points), exact where they are this near.
  const std::size_t n = std::size_t(
      std::partition_point(w.upper.begin(), w.upper.end(), [lowest](const Vec3f& p) { return p.z() >= lowest; }) -
      w.upper.begin());
  const float *xs = w.upper_x.data(), *ys = w.upper_y.data();
  using detail::FloatLanes, detail::IntLanes;
  const float sx = float(s.x()), sy = float(s.y()), cx = float(x.x()), cy = float(x.y()), px = float(y.x()),
              py = float(y.y());
  const float behind_limit = float(-slab_behind), ahead_limit = float(slab_ahead), reach2_f = float(reach2),
              edge = float(edge_behind), pad = float(pad_quarter), fit = float(half_fit);
  // The extremes start at the sample (0 across), so a point outside the slab may stand in as 0.
  FloatLanes low = {}, high = {};
  IntLanes any_contact = {}, any_ahead = {}, any_behind = {};
  float lo = 0.0f, hi = 0.0f;
  const auto fits = [&] {
    lo = std::min(std::min(low[0], low[1]), std::min(low[2], low[3]));
    hi = std::max(std::max(high[0], high[1]), std::max(high[2], high[3]));
    return -lo <= fit && hi <= fit;
  };
  constexpr std::size_t kStepsPerCheck = 4;
  const IntLanes lane = {0, 1, 2, 3};  // the last step's lanes past the count are left out
  // Flat tips need material ahead of and behind the pads, pitched fingers under their edges: each
  // scan keeps only its own flags.
  const auto scan = [&](auto flat) {
    for (std::size_t j = 0; j < n && fits();) {
      for (const std::size_t end = std::min(n, j + kWidthScanLanes * kStepsPerCheck); j < end; j += kWidthScanLanes) {
        const FloatLanes dx = detail::load_lanes<FloatLanes>(xs + j) - sx,
                         dy = detail::load_lanes<FloatLanes>(ys + j) - sy;
        const FloatLanes along = dx * cx + dy * cy, across = dx * px + dy * py;
        IntLanes in = (along >= behind_limit) & (along <= ahead_limit) & (dx * dx + dy * dy <= reach2_f);
        if (j + kWidthScanLanes > n) in &= lane + std::int32_t(j) < std::int32_t(n);
        low = detail::minimum(low, detail::masked(in, across));
        high = detail::maximum(high, detail::masked(in, across));
        if constexpr (decltype(flat)::value) {
          any_ahead |= in & (along >= pad);
          any_behind |= in & (along <= -pad);
        } else {
          any_contact |= in & (along <= edge);
        }
      }
    }
  };
  if (flat_tips)
    scan(std::true_type{});
  else
    scan(std::false_type{});
  const bool fit_between = fits();  // lo and hi from the lanes
  width_m = double(hi) - double(lo) + params_.object_voxel_m;
  if (!fit_between) return Rejection::kWidth;
  // Low objects touch the pitched fingers at their lower edges, which sit behind the tips: there
  // must be material there, or the grasp is at the object's end and closes beside it.
  const bool contact = !flat_tips && detail::lane_bits(any_contact) != 0;
  const bool ahead = detail::lane_bits(any_ahead) != 0, behind = detail::lane_bits(any_behind) != 0;
  if (flat_tips ? !(ahead && behind) : !contact) return Rejection::kContact;
  return Rejection::kNone;
}

// The filters both grasp types share, cheapest first (width, contact, height and yaw were set by
// the samplers; the candidate keeps the first failure), then the score of a feasible one.
void GraspPlanner::filter_and_score(Target& t, GraspCandidate& c) {
  if (c.rejected == Rejection::kNone) c.rejected = reach_rejection(c);
  if (c.rejected == Rejection::kNone) c.rejected = collision_rejection(t, c);
  if (c.rejected == Rejection::kNone) score(t, c);
}

Rejection GraspPlanner::reach_rejection(const GraspCandidate& c) const {
  const Vec3d shoulder = robot_.shoulder(c.arm, surface_height_);
  const double finger = robot_.gripper.finger_length_m;
  const double reach = (c.pose.translation() - finger * c.pose.linear().col(0) - shoulder).norm();
  const double pre_reach = (c.pre_grasp.translation() - finger * c.pre_grasp.linear().col(0) - shoulder).norm();
  const auto& a = robot_.arm;
  const bool out_of_reach =
      reach > a.max_reach_m || reach < a.min_reach_m || pre_reach > a.max_reach_m || pre_reach < a.min_reach_m;
  return out_of_reach ? Rejection::kReach : Rejection::kNone;
}

// The 2D collision test (article section 5.2.2): gripper circle, forearm cone, shoulder circle.
// The shoulder circle is the same for every candidate of an arm: tested once per arm.
Rejection GraspPlanner::collision_rejection(Target& t, const GraspCandidate& c) const {
  CollisionRegions& regions = t.work.regions;
  collision_regions(c, regions);
  if (!obstacles_.circle_free(regions.grasp, regions.gripper_radius, t.exclude)) return Rejection::kGripperCollision;
  if (!obstacles_.polygon_free(regions.forearm, t.exclude)) return Rejection::kForearmCollision;
  int& shoulder = t.shoulder_state[c.arm == Arm::kRight ? 0 : 1];
  if (shoulder < 0) shoulder = obstacles_.circle_free(regions.shoulder, regions.shoulder_radius, t.exclude);
  return shoulder == 1 ? Rejection::kNone : Rejection::kShoulderCollision;
}

// Ranking: each criterion a cost in [0, 1], the score one minus their weighted mean; then the
// side/top choice: tall objects favour side grasps, flat wide ones top grasps; side grasps get the bias.
void GraspPlanner::score(const Target& t, GraspCandidate& c) const {
  const GripperParams& gripper = robot_.gripper;
  const Vec3d shoulder = robot_.shoulder(c.arm, surface_height_);
  const Vec2d approach = approach_heading(c.pose);
  // A side grasp is ranked by its closing line, where it crosses the approach's line through the
  // object's centre (its tips reach side_grasp_depth_m beyond).
  Vec3d at = c.pose.translation();
  if (c.type == GraspType::kSide) at.head<2>() -= (at.head<2>() - t.centre_xy).dot(approach) * approach;
  const Vec2d g = at.head<2>();
  const Vec2d from_shoulder = (g - shoulder.head<2>()).normalized();
  const double cost_centre = std::min(1.0, (g - t.centre_xy).norm() / std::max(kMinHalfExtent_m, t.extent / 2));
  const double cost_width = std::min(1.0, std::abs(c.width_m - gripper.preferred_width_m) / gripper.max_opening_m);
  const double cost_orientation = std::acos(std::clamp(approach.dot(from_shoulder), -1.0, 1.0)) / kPi;
  const double cost_distance = std::min(1.0, (at - shoulder).norm() / robot_.arm.max_reach_m);
  const double weights =
      params_.weight_centre + params_.weight_width + params_.weight_orientation + params_.weight_distance;
  c.score = 1.0 - (params_.weight_centre * cost_centre + params_.weight_width * cost_width +
                   params_.weight_orientation * cost_orientation + params_.weight_distance * cost_distance) /
                      weights;
  const double height = t.object.height_m - t.object.base_m;  // its own, on what it stands on
  const double tall = height / std::max(1e-6, height + t.extent);
  c.choice_value = c.type == GraspType::kSide ? c.score * params_.side_bias * tall : c.score * (1.0 - tall);
}

// Feasible candidates best first (stable: equal values keep the sampling order), the count per
// rejection, and when nothing is feasible the reason: the filter that rejected most candidates.
void GraspPlanner::rank(ObjectGrasps& out) {
  detail::reserve_with_headroom(out.ranked, out.candidates.capacity());  // grows with the candidates only
  for (int i = 0; i < int(out.candidates.size()); ++i) {
    ++out.rejections[std::size_t(out.candidates[i].rejected)];
    if (out.candidates[i].rejected == Rejection::kNone) out.ranked.push_back(i);
  }
  std::sort(out.ranked.begin(), out.ranked.end(), [&](int a, int b) {  // stable by index; std::stable_sort allocates
    const double va = out.candidates[a].choice_value, vb = out.candidates[b].choice_value;
    return va > vb || (va == vb && a < b);
  });
  out.rejections[0] = 0;
  if (!out.ranked.empty()) return;
  int worst = 1;
  for (int r = 2; r < kNumRejections; ++r)
    if (out.rejections[r] > out.rejections[worst]) worst = r;
  if (out.candidates.empty()) {
    out.reason = "no candidates (object without points)";
  } else {
    out.reason = "no feasible grasp; most candidates failed: ";  // into the reused string's storage
    out.reason += rejection_name(Rejection(worst));
  }
}

std::vector<Waypoint> GraspPlanner::waypoints(const GraspCandidate& chosen) const {
  std::vector<Waypoint> out;
  waypoints(chosen, out);
  return out;
}

void GraspPlanner::waypoints(const GraspCandidate& chosen, std::vector<Waypoint>& out) const {
  out.clear();  // keeps its storage
  const Pose rest = robot_.rest_pose(chosen.arm, surface_height_);
  const double open = robot_.gripper.max_opening_m;
  const Vec2d heading = approach_heading(chosen.pose);
  const double yaw = std::atan2(heading.y(), heading.x());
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
}

std::vector<ObjectGrasps> GraspPlanner::plan_all(ThreadPool* pool) {
  std::vector<ObjectGrasps> out;
  plan_all(out, pool);
  return out;
}

void GraspPlanner::plan_all(std::vector<ObjectGrasps>& out, ThreadPool* pool) {
  const Stopwatch clock;
  const std::size_t n = has_frame_ ? objects_.size() : 0;
  out.resize(n);  // the elements kept keep their buffers
  // One set of buffers per object, each with room for the largest (the objects' order changes).
  std::size_t largest = 0;
  for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, object_start_[i + 1] - object_start_[i]);
  while (works_.size() < n) works_.push_back(std::make_unique<Work>());
  for (std::size_t i = 0; i < n; ++i) works_[i]->reserve(largest);
  largest_first(
      int(n), [&](int i) { return object_start_[std::size_t(i) + 1] - object_start_[std::size_t(i)]; }, plan_order_);
  const auto plan_one = [&](int k) {
    const int i = plan_order_[std::size_t(k)];
    plan(i, out[std::size_t(i)], *works_[std::size_t(i)]);
  };
  run_tasks(pool, int(n), plan_one);
  timings_.planning_ms = clock.elapsed_ms();
}

}  // namespace tablegrasp::grasping
