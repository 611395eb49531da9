#include "tablegrasp/pipeline/pipeline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"

namespace tablegrasp {

void PipelineParams::visit(ParamVisitor& v) {
  v.section("normals", "integral-image normals", [this](ParamVisitor& s) { normals.visit(s); });
  v.section("support_plane", "search space and RANSAC support plane",
            [this](ParamVisitor& s) { support_plane.visit(s); });
  v.section("objects", "object candidates, clustering and shape", [this](ParamVisitor& s) { objects.visit(s); });
  v.field("max_up_angle_deg", max_up_angle_deg,
          "unknown camera pose: the support plane's normal is within this angle of the image's up direction");
  v.section("pipeline", "how a frame is run", [this](ParamVisitor& s) {
    s.field("threads", threads,
            "threads a frame runs on, the caller's included (0: every core); the result does not depend on it");
  });
}

void PipelineParams::validate() const {
  normals.validate();
  support_plane.validate();
  objects.validate();
  check::in_range("max_up_angle_deg", max_up_angle_deg, 1.0, 89.0);
  ThreadPool::resolve(threads, "pipeline.threads");
}

namespace {

// Pose unknown: a plane above the dominant one is the support surface when it holds at least this
// share of the dominant plane's horizontal points (a table above the floor, not a box's top).
constexpr double kShareAboveDominant = 0.2;
// A counter seen beyond a near table: the table's far edge lies at least this much nearer the
// camera than the counter's front edge (seen_beyond_dominant).
constexpr float kBeyondStep_m = 0.3f;
// The dominant plane's own points lie within this many inlier distances of z = 0.
constexpr double kLevelWindow = 2.0;
// A dominant plane whose hull spans no more than this may be an object's flat top (a shoe box, a
// tray, a laptop bag) on a crowded table: the support is then the plane it stands on.
constexpr double kLargestObjectTop_m = 0.6;
// A further support surface beside those found spans at least this (a stool's seat): smaller
// horizontal patches hold nothing worth reporting.
constexpr double kSmallestSurface_m = 0.25;
// A further support surface holds at least this share of the primary one's inliers: an object's top
// joined by bridging to a strip of wall at its height spans far, but holds few.
constexpr double kShareOfPrimary = 0.1;
// A support surface owns the points up to this far below it: its board's front edge and underside,
// which are no objects of the surface under it.
constexpr float kBoardThickness_m = 0.05f;
// A board seen at a grazing angle has parts without horizontal normals, which its hull misses: it
// claims its points up to this many objects.hull_extension_m beyond its hull.
constexpr double kBoardReachExtensions = 2.0;

double diameter(const std::vector<Vec2d>& polygon) {
  double largest = 0;
  for (const Vec2d& a : polygon)
    for (const Vec2d& b : polygon) largest = std::max(largest, (a - b).norm());
  return largest;
}

Vec2d vertex_mean(const std::vector<Vec2d>& polygon) {
  Vec2d mean = Vec2d::Zero();
  for (const Vec2d& v : polygon) mean += v / double(polygon.size());
  return mean;
}

// The depth scale is wrong when typical depths are absurd for an RGB-D camera: the median of every
// 61st pixel's depth is below kNearest_m or beyond kFarthest_m. Counted, not sorted: the sorted
// sample's middle (index n / 2) is below the limit when more than n / 2 values are, beyond it when
// n - n / 2 values are. The median itself is taken for the message only.
void check_plausible_depth(const OrganizedCloud& cloud, std::vector<float>& sample) {
  constexpr float kNearest_m = 0.1f, kFarthest_m = 20.0f;
  constexpr int kStride = 61;
  const float* depth = cloud.depth_m.data();
  int valid = 0, nearer = 0, farther = 0;
  for (int i = 0; i < cloud.size(); i += kStride) {
    const float z = depth[i];
    valid += z == z;  // NaN: no depth
    nearer += z < kNearest_m;
    farther += z > kFarthest_m;
  }
  if (valid < 10 || (nearer <= valid / 2 && farther < valid - valid / 2)) return;
  sample.clear();
  for (int i = 0; i < cloud.size(); i += kStride)
    if (cloud.valid(i)) sample.push_back(depth[i]);
  std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(sample.size() / 2), sample.end());
  throw InvalidArgument("depth values are implausible for a depth camera (median " +
                        std::to_string(sample[sample.size() / 2]) +
                        " m); is depth_scale_m right (0.001 for millimetres, 0.0002 for TUM RGB-D)?");
}

void transform_cloud(const Pose& T, OrganizedCloud& cloud, ThreadPool& pool) {
  using detail::FloatLanes;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vec3f t = T.translation().cast<float>();
  Vec3f* const points = cloud.points.data();
  const int width = cloud.width;
  for_each_row_band(&pool, cloud.height, [&R, &t, points, width](int first_row, int end_row, int) {
    // Four points at a time, by Eigen's arithmetic for R * p + t (r0 x + (r1 y + r2 z) + t per
    // row); points without depth (NaN) stay as they are. The coefficients as locals: captured, they
    // would be reloaded after every store.
    FloatLanes r[3][3], shift[3];
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) r[row][col] = FloatLanes{} + R(row, col);
      shift[row] = FloatLanes{} + t(row);
    }
    float* const xyz = points->data();
    int i = first_row * width;
    const int end = end_row * width;
    for (; i + 4 <= end; i += 4) {
      FloatLanes x, y, z;
      detail::load_interleaved(xyz + 3 * std::size_t(i), x, y, z);
      const detail::IntLanes valid = x == x;
      FloatLanes turned[3];
      for (int row = 0; row < 3; ++row) turned[row] = r[row][0] * x + (r[row][1] * y + r[row][2] * z) + shift[row];
      detail::store_interleaved(xyz + 3 * std::size_t(i), detail::select(valid, turned[0], x),
                                detail::select(valid, turned[1], y), detail::select(valid, turned[2], z));
    }
    for (; i < end; ++i)
      if (points[i].x() == points[i].x()) points[i] = R * points[i] + t;
  });
  cloud.viewpoint = T * cloud.viewpoint;
}

}  // namespace

Pipeline::Pipeline(const PipelineParams& params)
    : params_((params.validate(), params)),
      pool_(params.threads),
      normal_estimator_(params.normals),
      plane_finder_(params.support_plane, params.objects.max_height_m),
      object_extractor_(params.objects) {
  result_.rejected.reserve(8);  // copied from the extractor every frame: no allocation for the first few
}

const SegmentationResult& Pipeline::segment(const DepthImage& depth, const Camera& camera) {
  const Stopwatch total;
  forget_normals();
  camera.validate();
  back_project(depth, camera.intrinsics, camera.T_base_camera.value_or(Pose::Identity()), cloud_, &pool_);
  check_plausible_depth(cloud_, depth_sample_);
  if (camera.T_base_camera) result_.T_base_camera = *camera.T_base_camera;
  run(camera.T_base_camera.has_value(), camera.intrinsics.fx, total);
  return result_;
}

const SegmentationResult& Pipeline::segment_cloud(const OrganizedCloud& cloud_in_camera,
                                                  const std::optional<Pose>& T_base_camera, double focal_px) {
  const Stopwatch total;
  forget_normals();
  if (cloud_in_camera.points.size() != std::size_t(cloud_in_camera.size()) ||
      cloud_in_camera.depth_m.size() != std::size_t(cloud_in_camera.size()) || cloud_in_camera.size() == 0)
    throw InvalidArgument("organized cloud buffers do not match its " + std::to_string(cloud_in_camera.width) + "x" +
                          std::to_string(cloud_in_camera.height) + " size");
  if (T_base_camera) check_rigid(*T_base_camera, "T_base_camera");
  cloud_ = cloud_in_camera;
  check_plausible_depth(cloud_, depth_sample_);
  if (T_base_camera) {
    transform_cloud(*T_base_camera, cloud_, pool_);
    result_.T_base_camera = *T_base_camera;
  }
  run(T_base_camera.has_value(), focal_px, total);
  return result_;
}

// The normals are written out per pixel when someone asks for them: the pipeline itself needs only
// their facing flags.
const std::vector<Vec3f>& Pipeline::normals() const {
  if (normals_on_grid_ && normals_.empty()) normal_estimator_.write_normals(cloud_, normals_);
  return normals_;
}

void Pipeline::forget_normals() {
  normals_on_grid_ = false;
  normals_.clear();
}

void Pipeline::run(bool pose_known, double focal_px, const Stopwatch& total) {
  SegmentationResult& r = result_;
  r.width = cloud_.width;
  r.height = cloud_.height;
  r.num_valid = cloud_.num_valid;
  r.num_candidates = 0;
  r.pose_estimated = false;
  r.pose_reason.clear();
  r.timing = StageTimings{};
  r.timing.cloud_ms = total.elapsed_ms();

  // With a known pose, the normals' pass marks the horizontal points directly. Without one, it
  // marks the points facing the image's up (-y in the camera frame) to estimate the pose from.
  const double max_up_angle = deg_to_rad(params_.max_up_angle_deg);
  const float cos_tilt = float(std::cos(deg_to_rad(params_.support_plane.max_tilt_deg)));
  Stopwatch stage;
  normal_estimator_.compute(cloud_, pose_known ? Vec3f(Vec3f::UnitZ()) : Vec3f(-Vec3f::UnitY()),
                            pose_known ? cos_tilt : float(std::cos(max_up_angle)), facing_up_, focal_px, &pool_);
  normals_on_grid_ = true;
  r.timing.normals_ms = stage.elapsed_ms();

  if (!pose_known) {
    // The dominant plane facing up defines the base frame (z up, origin under the camera, on the
    // plane). It may be the floor with a table above it: the table is taken when a horizontal
    // plane at least min_height_m above holds a fair share of the dominant one's points.
    stage.restart();
    perception::Plane plane;
    int dominant_support = 0;
    if (plane_finder_.dominant_plane(cloud_, facing_up_, -Vec3d::UnitY(), max_up_angle, plane, dominant_support,
                                     &pool_)) {
      r.T_base_camera = perception::base_from_plane(plane);
      r.pose_estimated = true;
      transform_cloud(r.T_base_camera, cloud_, pool_);
      normal_estimator_.turn(r.T_base_camera.linear().cast<float>(), cos_tilt, cloud_, facing_up_, &pool_);
    } else {
      r.T_base_camera = Pose::Identity();
      r.pose_reason = "no plane facing up in the image: the camera pose cannot be estimated";
    }
    r.timing.pose_ms = stage.elapsed_ms();
    stage.restart();
    if (r.pose_estimated) {
      find_support_in_estimated_frame(dominant_support);
    } else {
      r.plane = perception::SupportPlane{};
      r.plane.reason = r.pose_reason;
      r.plane_mask.assign(cloud_.size(), 0);
    }
  } else {
    stage.restart();
    plane_finder_.find(cloud_, facing_up_, params_.support_plane.min_height_m, params_.support_plane.max_height_m,
                       r.plane, r.plane_mask, height_, &pool_);
  }
  if (cloud_.num_valid == 0) r.plane.reason = "no valid depth in the frame";
  r.planes.resize(r.plane.found ? 1 : 0);  // the first one's storage kept
  if (r.plane.found) {
    perception::copy_support_plane(r.plane, r.planes[0]);
    find_more_surfaces();
  }
  r.timing.plane_ms = stage.elapsed_ms();

  stage.restart();
  extract_objects(focal_px);
  r.timing.objects_ms = stage.elapsed_ms();
  r.timing.total_ms = total.elapsed_ms();
}

// The base frame's z = 0 is the dominant plane facing up. The support surface is the one the other
// things stand on: a table above it when the dominant plane is the floor (a crowded table shows
// little of itself, but more than a box's top; a counter seen beyond a near table is not one);
// else the dominant plane itself, unless it is no larger than an object's top and stands on a
// horizontal plane at most objects.max_height_m below (a large box's top on a crowded table may
// fill more of the image than the table does).
void Pipeline::find_support_in_estimated_frame(int dominant_support) {
  const perception::SupportPlaneParams& sp = params_.support_plane;
  perception::SupportPlane& plane = result_.plane;
  const auto find = [&](double min_z, double max_z) {
    plane_finder_.find(cloud_, facing_up_, min_z, max_z, plane, result_.plane_mask, height_, &pool_);
  };
  find(sp.min_height_m, sp.max_height_m);
  const double level = kLevelWindow * sp.inlier_distance_m;
  // Above: a fair share of the dominant plane's points, or wider than any object's top, and over
  // the dominant plane rather than beyond it.
  if (plane.found &&
      (plane.ransac_inliers >= kShareAboveDominant * dominant_support || diameter(plane.hull) > kLargestObjectTop_m) &&
      !seen_beyond_dominant(level))
    return;
  find(-level, level);
  if (!plane.found || diameter(plane.hull) > kLargestObjectTop_m) return;
  const Vec2d top_centre = vertex_mean(plane.hull);
  // Kept by swapping buffers, not found again: a close view of a table is no wider than a box.
  const auto swap_kept = [&] {
    std::swap(result_.plane_mask, kept_mask_);
    std::swap(height_, kept_height_);
    std::swap(plane, kept_plane_);
  };
  swap_kept();
  find(-params_.objects.max_height_m, -level);
  if (plane.found) {
    below_region_.assign(plane.hull, 0.0);
    if (below_region_.contains(top_centre)) return;
  }
  swap_kept();  // nothing under it: the dominant plane after all
}

// Pose estimated, a plane found above the dominant one: a table over the floor, or a counter or
// shelf seen beyond a near table (a hand-held camera over a kitchen table)? Down each image
// column from the upper plane's lowest inlier in the image, the first horizontal point at the
// dominant plane's height lies farther than that edge over the floor (the floor under the table
// and beyond its front), but far nearer beyond a table (its own far edge hides the counter's front).
// Beyond when at least two thirds of the columns that have both say so (every fourth column).
bool Pipeline::seen_beyond_dominant(double level) {
  constexpr int kColumnStep = 4;
  const int W = cloud_.width, H = cloud_.height;
  const std::vector<std::uint8_t>& upper = result_.plane_mask;
  column_edge_.assign(std::size_t(W), -1);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; u += kColumnStep)
      if (upper[std::size_t(v) * W + u]) column_edge_[std::size_t(u)] = v;
  int beyond = 0, over = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; u += kColumnStep) {
      const int edge = column_edge_[std::size_t(u)];
      const std::size_t i = std::size_t(v) * W + u;
      if (edge < 0 || v <= edge || facing_up_[i] != perception::kFacing || !(std::abs(cloud_.points[i].z()) <= level))
        continue;
      const bool nearer = cloud_.depth_m[std::size_t(edge) * W + u] - cloud_.depth_m[i] > kBeyondStep_m;
      (nearer ? beyond : over) += 1;
      column_edge_[std::size_t(u)] = -1;  // this column is done
    }
  return beyond > 2 * over;
}

// Whether `surface` lies over one of the first `count` surfaces, less than objects.max_height_m
// above it: it may then be an object's top.
bool Pipeline::over_found_surface(const perception::SupportPlane& surface, std::size_t count) const {
  const Vec2d centre = vertex_mean(surface.hull);
  for (std::size_t k = 0; k < count; ++k) {
    const double rise = surface.height_m - result_.planes[k].plane.height_at(centre);
    if (rise > 0 && rise < params_.objects.max_height_m && surface_regions_[k].contains(centre)) return true;
  }
  return false;
}

// Further surfaces are sought among the horizontal points not on a surface found before (within
// its region), in the primary's search window. With the pose estimated from a support surface
// that is not above the floor, the window is as wide around it (a lower side table or board).
// One over a surface found before must be wider than any object's top (a box's or a tray's top is
// an object's); one beside them, as wide as a stool's seat.
void Pipeline::find_more_surfaces() {
  const perception::SupportPlaneParams& sp = params_.support_plane;
  SegmentationResult& r = result_;
  if (sp.max_surfaces == 1) return;
  double min_z = sp.min_height_m, max_z = sp.max_height_m;
  if (r.pose_estimated && r.plane.height_m < sp.min_height_m) {
    const double span = sp.max_height_m - sp.min_height_m;
    min_z = r.plane.height_m - span;
    max_z = r.plane.height_m + span;
  }
  more_surfaces_.resize(std::size_t(sp.max_surfaces - 1));
  surface_regions_.resize(std::size_t(sp.max_surfaces));
  taken_.assign(std::size_t(cloud_.size()), 0);
  for (std::size_t k = 0;; ++k) {
    surface_regions_[k].assign(r.planes[k].hull, -params_.objects.hull_extension_m);
    if (k + 1 == std::size_t(sp.max_surfaces)) return;
    const std::uint8_t* mask = k == 0 ? r.plane_mask.data() : more_surfaces_[k - 1].mask.data();
    const perception::ConvexRegion& region = surface_regions_[k];
    const Vec3f* points = cloud_.points.data();
    std::uint8_t* taken = taken_.data();
    const int width = cloud_.width;
    for_each_row_band(&pool_, cloud_.height, [=, &region](int first_row, int end_row, int) {
      for (int i = first_row * width; i < end_row * width; ++i)
        if (mask[i] && region.contains(Vec2d(points[i].x(), points[i].y()))) taken[i] = 1;
    });
    r.planes.resize(k + 2);
    MoreSurface& more = more_surfaces_[k];
    perception::SupportPlane& next = r.planes[k + 1];
    plane_finder_.find(cloud_, facing_up_, min_z, max_z, next, more.mask, more.height, &pool_, &taken_);
    // A plane through a few leftover points may be tilted into the floor: a surface is in the window.
    // One over a surface found before must be wider than an object's top, and by its horizontal
    // points alone at least as wide as a surface beside: objects' tops at one height beside a wall
    // are one region through the wall (in the generated sets a board's own points span 0.36 m or
    // more, objects' tops joined by a wall 0.17 m or less).
    bool wide_enough = false;
    if (next.found) {
      const bool over = over_found_surface(next, k + 1);
      wide_enough = diameter(next.hull) > (over ? kLargestObjectTop_m : kSmallestSurface_m);
      if (over && wide_enough) {
        unbridged_.plane = next.plane;
        plane_finder_.hull_without_bridges(cloud_, more.mask, more.height, unbridged_);
        wide_enough = diameter(unbridged_.hull) > kSmallestSurface_m;
      }
    }
    if (!wide_enough || next.height_m < min_z || next.height_m > max_z ||
        next.num_inliers < kShareOfPrimary * r.plane.num_inliers) {
      r.planes.resize(k + 1);
      return;
    }
  }
}

// One surface: the article's extraction. Several: from the highest down, each one's objects among
// the points that no surface above has claimed: its objects and its own points, which are gone
// for the surfaces below, and its board under them (a shelf board's front edge, its underside),
// which is marked as rising beyond objects.max_height_m for them: what joins the board there (a
// cupboard's side, a wall beside it, cut at the board's height) is a structure, no object. What a
// surface above rejected (the wall behind a board) stays, so the ones below see it whole. The
// objects are numbered in surface order.
void Pipeline::extract_objects(double focal_px) {
  SegmentationResult& r = result_;
  const double max_distance = params_.support_plane.max_distance_m;
  if (r.planes.size() <= 1) {
    object_extractor_.extract(cloud_, r.plane, height_, max_distance, focal_px, r.objects, r.labels, r.num_candidates,
                              &pool_);
    r.rejected = object_extractor_.rejected();
    for (perception::ObjectSegment& object : r.objects) object.surface = 0;  // its buffer may have held another's
    return;
  }
  const std::size_t num_surfaces = r.planes.size();
  std::array<std::size_t, perception::kMaxSurfaces> top_down{};
  for (std::size_t k = 0; k < num_surfaces; ++k) top_down[k] = k;
  std::stable_sort(top_down.begin(), top_down.begin() + std::ptrdiff_t(num_surfaces),
                   [&](std::size_t a, std::size_t b) { return r.planes[a].height_m > r.planes[b].height_m; });
  constexpr std::uint8_t kGone = 1, kBoard = 2;
  claimed_.assign(std::size_t(cloud_.size()), 0);
  owned_height_.resize(std::size_t(cloud_.size()));
  surface_objects_.resize(num_surfaces);
  r.rejected.clear();
  r.num_candidates = 0;
  const float inlier = float(params_.support_plane.inlier_distance_m);
  const float rising = float(params_.objects.max_height_m) + inlier;  // within the extractor's band above it
  const int width = cloud_.width;
  const Vec3f* points = cloud_.points.data();
  std::uint8_t* claimed = claimed_.data();
  for (std::size_t n = 0; n < num_surfaces; ++n) {
    const std::size_t k = top_down[n];
    const float* height = heights(int(k)).data();
    if (n > 0) {  // the highest surface has all its points
      float* owned = owned_height_.data();
      for_each_row_band(&pool_, cloud_.height, [=](int first_row, int end_row, int) {
        for (int i = first_row * width; i < end_row * width; ++i)
          owned[i] = claimed[i] == kGone    ? std::numeric_limits<float>::quiet_NaN()
                     : claimed[i] == kBoard ? rising
                                            : height[i];
      });
    }
    int candidates = 0;
    object_extractor_.extract(cloud_, r.planes[k], n > 0 ? owned_height_ : heights(int(k)), max_distance, focal_px,
                              surface_objects_[k], surface_labels_, candidates, &pool_);
    r.num_candidates += candidates;
    // A structure of a board above alone is none: the board is a surface.
    for (const perception::RejectedStructure& structure : object_extractor_.rejected()) {
      const bool board = std::any_of(top_down.begin(), top_down.begin() + std::ptrdiff_t(n), [&](std::size_t j) {
        const double h = r.planes[j].plane.signed_distance(structure.centroid);
        return h > -kBoardThickness_m && h <= inlier && surface_regions_[j].contains(structure.centroid.head<2>());
      });
      if (!board) r.rejected.push_back(structure);
    }
    if (n + 1 == num_surfaces) break;
    for (const perception::ObjectSegment& object : surface_objects_[k])
      for (int i : object.pixels) claimed[i] = kGone;
    claim_region_.assign(r.planes[k].hull, -kBoardReachExtensions * params_.objects.hull_extension_m);
    const perception::ConvexRegion& region = claim_region_;
    for_each_row_band(&pool_, cloud_.height, [=, &region](int first_row, int end_row, int) {
      for (int i = first_row * width; i < end_row * width; ++i)
        if (!claimed[i] && height[i] > -kBoardThickness_m && height[i] <= inlier &&
            region.contains(Vec2d(points[i].x(), points[i].y())))
          claimed[i] = height[i] >= -inlier ? kGone : kBoard;
    });
  }
  // Swapped into the result, not moved: each side keeps the other's buffers for the next frame.
  std::size_t total = 0;
  for (std::size_t k = 0; k < num_surfaces; ++k) total += surface_objects_[k].size();
  r.objects.resize(total);
  r.labels.assign(std::size_t(cloud_.size()), 0);
  std::size_t next = 0;
  for (std::size_t k = 0; k < num_surfaces; ++k)
    for (perception::ObjectSegment& object : surface_objects_[k]) {
      object.id = int(next) + 1;
      object.surface = int(k);
      for (int i : object.pixels) r.labels[std::size_t(i)] = std::uint16_t(object.id);
      std::swap(r.objects[next++], object);
    }
}

const std::vector<float>& Pipeline::heights(int surface) const {
  if (surface < 0 || surface >= std::max<int>(1, int(result_.planes.size())))
    throw InvalidArgument("no support surface " + std::to_string(surface) + " in the last frame (it has " +
                          std::to_string(result_.planes.size()) + ")");
  return surface == 0 ? height_ : more_surfaces_[std::size_t(surface - 1)].height;
}

grasping::Frame Pipeline::grasp_frame(int surface) const {
  grasping::Frame frame;
  grasp_frame(frame, surface);
  return frame;
}

void Pipeline::grasp_frame(grasping::Frame& frame, int surface) const {
  const std::vector<float>& height = heights(surface);  // checks the index
  frame.width = cloud_.width;
  frame.height = cloud_.height;
  frame.points = cloud_.points;
  frame.labels = result_.labels;
  perception::copy_support_plane(surface == 0 ? result_.plane : result_.planes[std::size_t(surface)], frame.plane);
  frame.heights = result_.plane.found ? View<float>(height) : View<float>();  // without a plane the planner needs none
  // The surface's objects: the result's are ordered by surface.
  const auto& objects = result_.objects;
  const auto first = std::find_if(objects.begin(), objects.end(), [&](const auto& o) { return o.surface == surface; });
  const auto end = std::find_if(first, objects.end(), [&](const auto& o) { return o.surface != surface; });
  frame.objects = View<perception::ObjectSegment>(objects.data() + (first - objects.begin()), std::size_t(end - first));
}

}  // namespace tablegrasp
