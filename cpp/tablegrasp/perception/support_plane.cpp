#include "tablegrasp/perception/support_plane.hpp"
#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/perception/normals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace tablegrasp::perception {

namespace {
using detail::absolute, detail::FloatLanes, detail::IntLanes, detail::count_true, detail::load_bytes,
    detail::load_interleaved, detail::store_bytes, detail::store_lanes;

constexpr int kMinBridgePixels = 8;  // a cell at least half covered by things standing on the plane joins regions
constexpr int kMaxRefinementPoints = 10000;  // the plane's final least-squares fit takes at most this many
constexpr std::size_t kScoreChunk = 256;     // RANSAC samples scored between the checks for an early stop
constexpr int kCell = 4;                     // pixels per side of the cells of the hull's region search
static_assert(kCell == sizeof(FloatLanes) / sizeof(float), "the height pass takes one cell row as one vector");
constexpr double kHullTolerance_m = 0.004;  // hull vertices this close to their neighbours' line go
constexpr int kBorderSearch_px = 40;        // how far from a boundary pixel (at 640 wide) the image border and
                                            // the surface's end are looked for
constexpr double kMinChord_m = 0.04;        // shorter hull edges are never taken for chords...
constexpr double kEdgeSupport_m = 0.03;     // ...and boundary points this close to an edge support it
constexpr double kEdgeMiddleStart = 0.15;   // ...when along the edge's middle: from this share of its length...
constexpr double kEdgeMiddleEnd = 0.85;     // ...to this one
constexpr int kMinBorderSearch_px = 8;      // the border search reaches at least this far at any resolution
constexpr int kOccluderSearch_px = 24;      // an inlier without a normal looks this far (at 640 wide) for the
constexpr int kMinOccluderSearch_px = 4;    // thing that broke its window (at least this far at any resolution)...
constexpr int kOccluderSamples = 8;         // ...at this many pixels per direction
constexpr int kFlatStep_px = 8;             // the inliers this far (at 640 wide) around it tell whether it lies
constexpr int kMinFlatStep_px = 2;          // on a flat surface (at least this far at any resolution)
constexpr float kNearerBy_m = 0.02f;        // a pixel beyond the boundary is nearer (an object in front) by more
constexpr float kNearerByPerDepth = 0.03f;  // than the larger of these two (the second times the depth)
}  // namespace

// What the hull's walks ask of the pixels of the largest inlier region: which pixels are in it,
// which image borders a boundary pixel is at, whether the surface visibly ends beyond one.
class RegionBoundary {
 public:
  RegionBoundary(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask, const std::vector<float>& height,
                 bool surface_behind, std::uint8_t* behind_cells, const std::vector<int>& cell_region, int cells_wide,
                 int region, const Plane& plane, double inlier_distance_m)
      : cloud_(cloud),
        mask_(mask),
        height_(height),
        surface_behind_(surface_behind),
        behind_cells_(behind_cells),
        cell_region_(cell_region),
        cells_wide_(cells_wide),
        region_(region),
        plane_(plane),
        threshold_(float(inlier_distance_m)),
        search_px_(std::max(kMinBorderSearch_px, kBorderSearch_px * cloud.width / 640)),
        occluder_search_px_(std::max(kMinOccluderSearch_px, kOccluderSearch_px * cloud.width / 640)),
        flat_step_px_(std::max(kMinFlatStep_px, kFlatStep_px * cloud.width / 640)) {}

  // Walking from (u, v) along (du, dv) for `steps` pixels at most: the step of the first pixel of
  // the region that shapes its hull, or -1. Those are horizontal inliers (mask 2) and, with
  // surface_behind, inliers without a normal (mask 3) on the flat surface just behind a thing
  // standing nearer. Between objects on a crowded table the surface is seen in strips whose
  // normals' windows all reach an object's edge; without them the hull stops short of the objects
  // at its far edge. The feet of walls and objects, near the plane but facing sideways (mask 1),
  // stay out: they would stretch it. Most pixels fail on their mask byte, read through a local
  // pointer: through the members it would be re-read from them for every pixel (the cache of cells
  // behind things, bytes too, may alias them all). Of the others most are inliers without a normal
  // (a window's width along the image's borders and around objects) in a cell found not to lie
  // behind a thing: once a cell is known to keep them all out, the walk passes the rest of them
  // in it without asking.
  int first_along(int u, int v, int du, int dv, int steps) const {
    const std::ptrdiff_t stride = std::ptrdiff_t(dv) * cloud_.width + du;
    const std::uint8_t* m = mask_.data() + std::size_t(v) * cloud_.width + u;
    const bool no_normal_too = surface_behind_;
    std::size_t ruled_out = std::numeric_limits<std::size_t>::max();  // the last such cell
    for (int k = 0; k < steps; ++k, m += stride) {
      const std::uint8_t byte = *m;
      if (byte != 2 && (byte != 3 || !no_normal_too)) continue;
      const int x = u + k * du, y = v + k * dv;
      const std::size_t cell = cell_of(x, y);
      if (byte == 2) {
        if (cell_region_[cell] == region_) return k;
      } else if (cell != ruled_out) {
        const Shapes shapes = without_normal_shapes_hull(x, y, cell);
        if (shapes == Shapes::kYes) return k;
        if (shapes == Shapes::kNoneOfTheCell) ruled_out = cell;
      }
    }
    return -1;
  }

  // Which image borders pixel (u, v) is at (bits: left, right, top, bottom).
  std::uint8_t borders(int u, int v) const {
    const auto reaches = [&](int du, int dv) {  // far borders cannot be reached
      return steps_to_border(u, v, du, dv) < search_px_ && first_beyond(u, v, du, dv) == kBorder;
    };
    return std::uint8_t(reaches(-1, 0) | reaches(1, 0) << 1 | reaches(0, -1) << 2 | reaches(0, 1) << 3);
  }

  // Whether the surface visibly ends beyond boundary pixel (u, v), looking along (du, dv): the first
  // pixel past it is below the plane (a table's rim, the floor) or not nearer (a wall behind it);
  // not when it is above and nearer (an object in front hides the surface), nor at the border.
  bool ends_beyond(int u, int v, int du, int dv) const {
    const std::ptrdiff_t i = first_beyond(u, v, du, dv);
    if (i < 0) return i == kNothing;
    const float depth = cloud_.depth_m[std::size_t(v) * cloud_.width + u];
    return height_[i] < threshold_ || cloud_.depth_m[i] >= depth - std::max(kNearerBy_m, kNearerByPerDepth * depth);
  }

  // The pixel's point projected on the plane, base x-y.
  Vec2d on_plane(int u, int v) const {
    const Vec3d p = cloud_.points[std::size_t(v) * cloud_.width + u].cast<double>();
    return (p - plane_.signed_distance(p) * plane_.normal).head<2>();
  }

 private:
  static constexpr std::ptrdiff_t kBorder = -1, kNothing = -2;
  static constexpr std::uint8_t kUnknown = 0, kBehind = 1, kNotBehind = 2;  // behind_cells_

  // The steps from (u, v) along one axis direction (du, dv) that stay in the image.
  int steps_to_border(int u, int v, int du, int dv) const {
    return du < 0 ? u : du > 0 ? cloud_.width - 1 - u : dv < 0 ? v : cloud_.height - 1 - v;
  }

  // One unsigned comparison per axis: a negative coordinate wraps past the width.
  bool in_image(int x, int y) const {
    return unsigned(x) < unsigned(cloud_.width) && unsigned(y) < unsigned(cloud_.height);
  }

  // (u, v) in the image: unsigned, the division by kCell is a shift.
  std::size_t cell_of(int u, int v) const {
    return std::size_t(unsigned(v) / kCell) * unsigned(cells_wide_) + unsigned(u) / kCell;
  }

  enum class Shapes { kYes, kNo, kNoneOfTheCell };
  // Whether an inlier without a normal (mask 3) at (u, v), in `cell`, shapes the hull: in one of
  // the region's cells, behind a thing, the surface flat around it. The first two hold for the
  // whole cell or for none of its pixels.
  Shapes without_normal_shapes_hull(int u, int v, std::size_t cell) const {
    if (cell_region_[cell] != region_) return Shapes::kNoneOfTheCell;
    // Whether the cell lies behind a thing is found once, by its first pixel without a normal that
    // is asked: the walks cost tens of steps, and the row and column scans ask most pixels of the
    // bands around objects.
    std::uint8_t& behind = behind_cells_[cell];
    if (behind == kUnknown) behind = behind_object(u, v) ? kBehind : kNotBehind;
    if (behind == kNotBehind) return Shapes::kNoneOfTheCell;
    return flat_around(u, v, 1, 0) && flat_around(u, v, 0, 1) ? Shapes::kYes : Shapes::kNo;
  }

  // Whether flat_step_px_ along (du, dv) on either side of inlier (u, v) lies another inlier that
  // is farther from it along the plane than across: the surface around it is flat. On a wall's
  // band at the plane's height, the pixels above and below rise off the plane or stay over one spot.
  bool flat_around(int u, int v, int du, int dv) const {
    const std::size_t i = std::size_t(v) * cloud_.width + u;
    for (const int side : {-1, 1}) {
      const int x = u + side * du * flat_step_px_, y = v + side * dv * flat_step_px_;
      if (!in_image(x, y)) continue;
      const std::size_t j = std::size_t(y) * cloud_.width + x;
      if (!mask_[j]) continue;
      const Vec3f d = cloud_.points[j] - cloud_.points[i];
      const float rise = height_[j] - height_[i];
      if (rise * rise < d.squaredNorm() - rise * rise) return true;  // across^2 < along^2
    }
    return false;
  }

  // Whether a depth jump to something above the plane and nearer lies within occluder_search_px_
  // of (u, v) along a row or a column, before the walk meets a horizontal inlier (whose window
  // the jump did not break): the surface at (u, v) is seen going on behind that thing. The walks
  // look at kOccluderSamples pixels each: a jump shows between samples too, and a column's
  // pixels are a cache line apart each.
  bool behind_object(int u, int v) const {
    const int stride = std::max(1, occluder_search_px_ / kOccluderSamples);
    for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
      float previous = cloud_.depth_m[std::size_t(v) * cloud_.width + u];
      for (int step = stride; step <= occluder_search_px_; step += stride) {
        const int x = u + du * step, y = v + dv * step;
        if (!in_image(x, y)) break;
        const std::size_t i = std::size_t(y) * cloud_.width + x;
        const float depth = cloud_.depth_m[i];
        if (depth != depth) continue;  // no depth
        if (mask_[i] == 2) break;
        if (depth < previous - std::max(kNearerBy_m, kNearerByPerDepth * previous) && height_[i] > threshold_)
          return true;
        previous = depth;
      }
    }
    return false;
  }

  // From pixel (u, v) along (du, dv), past the pixels on the plane (near the image border their
  // normals are unknown) and those without depth: the first other pixel, kBorder when the walk
  // leaves the image first, kNothing when neither comes within search_px_. The steps inside the
  // image are counted first, so that each step reads its mask byte and depth through pointers.
  std::ptrdiff_t first_beyond(int u, int v, int du, int dv) const {
    const int W = cloud_.width, to_border = steps_to_border(u, v, du, dv);
    const std::ptrdiff_t stride = std::ptrdiff_t(dv) * W + du, start = std::ptrdiff_t(v) * W + u;
    const std::uint8_t* const mask = mask_.data() + start;
    const float* const depth = cloud_.depth_m.data() + start;
    const int steps = std::min(search_px_, to_border);
    for (int step = 1; step <= steps; ++step) {
      const std::ptrdiff_t at = step * stride;
      if (!mask[at] && depth[at] == depth[at]) return start + at;  // a valid pixel off the plane
    }
    return to_border < search_px_ ? kBorder : kNothing;
  }

  const OrganizedCloud& cloud_;
  const std::vector<std::uint8_t>& mask_;
  const std::vector<float>& height_;
  bool surface_behind_;         // false: horizontal inliers only
  std::uint8_t* behind_cells_;  // per cell: kUnknown (0), kBehind or kNotBehind
  const std::vector<int>& cell_region_;
  int cells_wide_, region_;
  const Plane& plane_;
  float threshold_;
  int search_px_, occluder_search_px_, flat_step_px_;
};

void SupportPlaneParams::visit(ParamVisitor& v) {
  v.field("max_tilt_deg", max_tilt_deg,
          "horizontal points: normal within this angle of +z; also bounds the plane's tilt");
  v.field("max_height_m", max_height_m, "search space: ignore points higher than this");
  v.field("min_height_m", min_height_m,
          "search space: ignore points lower than this (the floor; only with a known camera pose)");
  v.field("max_distance_m", max_distance_m,
          "search space: ignore points farther than this horizontally from the robot");
  v.field("inlier_distance_m", inlier_distance_m, "points within this distance of the plane are on it");
  v.field("max_iterations", max_iterations, "RANSAC hypotheses");
  v.field("score_sample_points", score_sample_points, "horizontal points each hypothesis is scored on");
  v.field("min_inliers", min_inliers,
          "fewer horizontal inliers than this at 640 x 480 (scaled by the image's pixel count, 12 at least): no plane");
  v.field("seed", seed, "RANSAC random seed");
  v.field("max_surfaces", max_surfaces,
          "support surfaces reported (shelf boards, a side table), each with its objects; 1: the largest only");
}

int SupportPlaneParams::min_inliers_for(int num_pixels) const {
  constexpr double kReferencePixels = 640.0 * 480.0;
  // In double, and at most the largest int: an absurd min_inliers on a large image must not wrap.
  const double scaled =
      std::min(double(min_inliers) * double(num_pixels) / kReferencePixels, double(std::numeric_limits<int>::max()));
  return std::max(std::min(min_inliers, kMinScaledInliers), int(std::lround(scaled)));
}

void SupportPlaneParams::validate() const {
  check::in_range("support_plane.max_tilt_deg", max_tilt_deg, 0.1, 80.0);
  check::finite("support_plane.max_height_m", max_height_m);
  check::finite("support_plane.min_height_m", min_height_m);
  check::less("support_plane.min_height_m", min_height_m, "support_plane.max_height_m", max_height_m);
  check::positive("support_plane.max_distance_m", max_distance_m);
  check::positive("support_plane.inlier_distance_m", inlier_distance_m);
  if (max_iterations < 1 || max_iterations > 100000)
    check::fail("support_plane.max_iterations", max_iterations, "must be in [1, 100000]");
  if (score_sample_points < 10) check::fail("support_plane.score_sample_points", score_sample_points, "must be >= 10");
  if (min_inliers < 3) check::fail("support_plane.min_inliers", min_inliers, "must be >= 3");
  if (max_surfaces < 1 || max_surfaces > kMaxSurfaces)
    check::fail("support_plane.max_surfaces", max_surfaces, "must be in [1, " + std::to_string(kMaxSurfaces) + "]");
}

SupportPlaneFinder::SupportPlaneFinder(const SupportPlaneParams& params, double max_object_height_m)
    : params_(params), max_object_height_m_(max_object_height_m) {
  params_.validate();
}

void SupportPlaneFinder::collect_candidates(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask,
                                            const SearchSpace& space, ThreadPool* pool) {
  // Each band writes from its first pixel's index on; the bands' lists then close up in order.
  // Four pixels at a time, without branches but one that skips those with no candidate; the four
  // are stored at the band's end, the kept ones packed first (the end moves past those only).
  const int W = cloud.width;
  candidates_.resize(std::size_t(cloud.size()));
  int found_per_band[ThreadPool::kMaxThreads] = {};
  const float min_z = space.min_z_m, max_z = space.max_z_m, max_r2 = space.max_squared_distance_m2;
  const std::uint8_t* const taken = space.taken;
  for_each_row_band(pool, cloud.height, [&, W](int first_row, int end_row, int band) {
    int* out = candidates_.data() + std::size_t(first_row) * W;
    const std::uint8_t* marked = mask.data();
    const float* points = cloud.points.data()->data();
    // Locals, in lanes: captured by reference, the bounds are reloaded and broadcast every block.
    const FloatLanes low = FloatLanes{} + min_z, high = FloatLanes{} + max_z, reach2 = FloatLanes{} + max_r2;
    const std::uint8_t* const taken_pixels = taken;
    int found = 0, i = first_row * W;
    const int end = end_row * W;
    for (; i + 4 <= end; i += 4) {
      IntLanes keep = load_bytes(marked + i) == kFacing;
      if (!detail::lane_bits(keep)) continue;
      FloatLanes x, y, z;
      load_interleaved(points + 3 * std::size_t(i), x, y, z);
      keep &= (z <= high) & (z >= low) & (x * x + y * y <= reach2);
      if (taken_pixels) keep &= load_bytes(taken_pixels + i) == 0;
      found += detail::store_kept_indices(out + found, i, detail::lane_bits(keep));
    }
    for (; i < end; ++i) {  // a band's last pixels when its size is no multiple of four
      const float* p = points + 3 * std::size_t(i);
      if (marked[i] == kFacing && p[2] <= max_z && p[2] >= min_z && p[0] * p[0] + p[1] * p[1] <= max_r2 &&
          !(taken && taken[i]))
        out[found++] = i;
    }
    found_per_band[band] = found;
  });
  num_candidates_ = found_per_band[0];
  for (int band = 1; band < band_count(pool, cloud.height); ++band) {
    const RowBand rows = row_band(cloud.height, band_count(pool, cloud.height), band);
    std::copy_n(candidates_.data() + std::size_t(rows.begin) * W, found_per_band[band],
                candidates_.data() + num_candidates_);
    num_candidates_ += found_per_band[band];
  }
}

bool SupportPlaneFinder::ransac(const OrganizedCloud& cloud, const Vec3d& up, double min_cos_tilt, Plane& best,
                                int& best_support, ThreadPool* pool) {
  best_support = 0;
  const int n = num_candidates_;
  if (n < 3) return false;
  // Score on an evenly strided subset: deterministic and cheap. Its coordinates are gathered into
  // one array per axis, so that scoring a hypothesis is one vectorized pass.
  sample_.clear();
  const int step = std::max(1, n / params_.score_sample_points);
  sample_.reserve(2 * std::size_t(params_.score_sample_points) + 1);  // n / step < 2 score_sample_points
  for (int k = 0; k < n; k += step) sample_.push_back(candidates_[k]);
  const std::size_t m = sample_.size();
  sample_xyz_.reserve(3 * sample_.capacity());  // once: m < 2 score_sample_points + 1 always
  sample_xyz_.resize(3 * m);
  float *xs = sample_xyz_.data(), *ys = xs + m, *zs = ys + m;
  for (std::size_t k = 0; k < m; ++k) {
    const Vec3f& p = cloud.points[sample_[k]];
    xs[k] = p.x(), ys[k] = p.y(), zs[k] = p.z();
  }
  const float threshold = float(params_.inlier_distance_m);

  const Vec3d viewpoint = cloud.viewpoint;
  std::mt19937_64 rng(params_.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int iteration = 0; iteration < params_.max_iterations; ++iteration) {
    const Vec3d a = cloud.points[candidates_[pick(rng)]].cast<double>();
    const Vec3d b = cloud.points[candidates_[pick(rng)]].cast<double>();
    const Vec3d c = cloud.points[candidates_[pick(rng)]].cast<double>();
    Vec3d normal = (b - a).cross(c - a);
    const double length = normal.norm();
    if (length < 1e-9) continue;
    normal /= length;
    if (normal.dot(up) < 0) normal = -normal;
    if (normal.dot(up) < min_cos_tilt) continue;
    // A surface things stand on shows the camera its top: the camera is on its upper side. Without
    // this a plane slicing obliquely through the tops of several objects may win (its upper side
    // facing away from the camera), with the camera pose unknown.
    if (normal.dot(viewpoint - a) <= 0) continue;
    const PlaneF h(Plane{normal, -normal.dot(a)});
    const float nx = h.normal.x(), ny = h.normal.y(), nz = h.normal.z(), d = h.offset;
    // In chunks, each vectorized; a hypothesis stops once even the samples left cannot lift it above
    // the best one (which it would not replace), so the result is that of scoring them all.
    int support = 0;
    for (std::size_t k = 0; k < m && support + int(m - k) > best_support;) {
      for (const std::size_t end = std::min(m, k + kScoreChunk); k < end; ++k)
        support += std::abs(nx * xs[k] + ny * ys[k] + nz * zs[k] + d) <= threshold;
    }
    if (support > best_support) {
      best_support = support;
      best = Plane{normal, -normal.dot(a)};
    }
  }
  if (best_support == 0) return false;
  // Refine by least squares: first on the scoring sample, then on the candidates near that fit.
  // All of those count as its support; those on a lattice of every k-th pixel of every k-th row
  // (k a power of two, at most kMaxRefinementPoints of them) are fitted: more would add nothing to
  // the plane but time, and a lattice (unlike every k-th candidate) does not shift when one
  // candidate more or less comes in. Returns how many points are near the plane it starts from.
  // On a pool the distances are taken in bands of the points; the points fitted are then added in
  // their order, so the fit is the same whatever the thread count.
  PlaneAccumulator accumulator;
  const auto fit_near = [&](std::span<const int> points, int lattice) {
    const PlaneF plane(best);
    const int W = cloud.width, mask = lattice - 1;
    // Points [first, end): fit(i) for those near the plane on the lattice; returns how many are near.
    const auto visit = [&, W, mask](std::size_t first, std::size_t end, auto&& fit) {
      int near = 0, v = points[first] / W, row_start = v * W;  // the row of the current point (in row order)
      for (std::size_t k = first; k < end; ++k) {
        const int i = points[k];
        while (i >= row_start + W) row_start += W, ++v;
        if (!(std::abs(plane.signed_distance(cloud.points[i])) <= threshold)) continue;
        ++near;
        if (!(((i - row_start) | v) & mask)) fit(i);
      }
      return near;
    };
    accumulator.reset(cloud.points[points[0]].cast<double>());
    const auto add = [&](int i) { accumulator.add(cloud.points[i]); };
    const int bands = band_count(pool, int(points.size()), kMinPointsPerBand);
    int near = 0;
    if (bands == 1) {
      near = visit(0, points.size(), add);
    } else {
      if (int(fitted_.size()) < bands) fitted_.resize(std::size_t(bands));
      int near_per_band[ThreadPool::kMaxThreads] = {};
      pool->run(bands, [&](int band) {
        const RowBand range = row_band(int(points.size()), bands, band);
        std::vector<int>& fitted = fitted_[std::size_t(band)];
        fitted.clear();
        detail::reserve_with_headroom(fitted, std::size_t(range.end - range.begin));
        near_per_band[band] =
            visit(std::size_t(range.begin), std::size_t(range.end), [&](int i) { fitted.push_back(i); });
      });
      for (int band = 0; band < bands; ++band) {
        for (int i : fitted_[std::size_t(band)]) add(i);
        near += near_per_band[band];
      }
    }
    if (accumulator.count() >= 3) best = accumulator.fit(up);
    return accumulator.count() >= 3 ? near : 0;
  };
  if (!fit_near(sample_, 1)) return false;
  int lattice = 1;
  while (n > lattice * lattice * kMaxRefinementPoints) lattice *= 2;
  best_support = fit_near(std::span<const int>(candidates_.data(), std::size_t(n)), lattice);
  return best_support > 0;
}

void SupportPlaneFinder::find(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& horizontal, double min_z_m,
                              double max_z_m, SupportPlane& out, std::vector<std::uint8_t>& inlier_mask,
                              std::vector<float>& height, ThreadPool* pool, const std::vector<std::uint8_t>* taken) {
  out.found = false;
  out.reason.clear();
  out.hull.clear();
  out.hull_edge_open.clear();
  out.num_inliers = out.num_horizontal = out.ransac_inliers = 0;
  inlier_mask.resize(std::size_t(cloud.size()));  // every pixel written below, or zeroed when there is no plane

  const float cos_tilt = float(std::cos(deg_to_rad(params_.max_tilt_deg)));
  const float max_z = float(max_z_m), min_z = float(min_z_m);
  const float max_r2 = float(params_.max_distance_m * params_.max_distance_m);
  const std::uint8_t* const is_taken = taken ? taken->data() : nullptr;
  collect_candidates(cloud, horizontal, SearchSpace{min_z, max_z, max_r2, is_taken}, pool);
  out.num_horizontal = num_candidates_;
  const auto no_plane = [&] { std::fill(inlier_mask.begin(), inlier_mask.end(), std::uint8_t(0)); };
  const int min_inliers = params_.min_inliers_for(cloud.size());
  if (out.num_horizontal < min_inliers) {
    no_plane();
    out.reason = "too few horizontal points in the search space (" + std::to_string(out.num_horizontal) + " < " +
                 std::to_string(min_inliers) + ")";
    return;
  }
  Plane plane;
  int support = 0;
  if (!ransac(cloud, Vec3d::UnitZ(), cos_tilt, plane, support, pool) || support < min_inliers) {
    no_plane();
    out.reason = "no horizontal plane with enough inliers (" + std::to_string(support) + " < " +
                 std::to_string(min_inliers) + ")";
    return;
  }
  out.plane = plane;
  out.ransac_inliers = support;

  // Height of every point; inliers among all valid points of the search space (non-horizontal
  // normals included).
  const float threshold = float(params_.inlier_distance_m);
  // The same pass counts the inliers of each 4 x 4 cell for the hull's region search.
  height.resize(cloud.size());
  const PlaneF plane_f(plane);
  const int W = cloud.width, H = cloud.height;
  const int cw = (W + kCell - 1) / kCell, ch = (H + kCell - 1) / kCell;
  cell_count_.assign(std::size_t(cw) * ch, 0);
  bridge_count_.assign(std::size_t(cw) * ch, 0);
  int inliers_per_band[ThreadPool::kMaxThreads] = {};
  // Bands of whole cell rows, so that each band counts into its own cells.
  for_each_row_band(
      pool, H,
      [&, plane_f, threshold, max_r2, W, cw, bridge_height = float(max_object_height_m_)](int first_row, int end_row,
                                                                                          int band) {
        // Plain pointers: through the vectors' references every store would force reloads.
        const float* points = cloud.points.data()->data();
        const std::uint8_t* is_horizontal = horizontal.data();
        float* heights = height.data();
        std::uint8_t* mask = inlier_mask.data();
        int* cell_counts = cell_count_.data();
        int* bridge_counts = bridge_count_.data();
        const float nx = plane_f.normal.x(), ny = plane_f.normal.y(), nz = plane_f.normal.z(), d = plane_f.offset;
        // PlaneF::signed_distance's arithmetic, on one value or on four lanes (NaN for invalid points).
        const auto height_of = [=](auto x, auto y, auto z) { return nx * x + (ny * y + nz * z) + d; };
        // Locals, in lanes: through the captures GCC reloads and broadcasts them for every cell.
        const std::uint8_t* const taken_pixels = is_taken;
        const FloatLanes threshold_lanes = FloatLanes{} + threshold, bridge_lanes = FloatLanes{} + bridge_height,
                         max_r2_lanes = FloatLanes{} + max_r2;
        const int width = W, cells_wide = cw;  // copies: stores into the counts could change the captures
        int inliers = 0;
        for (int v = first_row; v < end_row; ++v) {
          int* counts = cell_counts + std::size_t(v / kCell) * cells_wide;
          int* bridges = bridge_counts + std::size_t(v / kCell) * cells_wide;
          const int row = v * width;
          int u = 0;
          // One cell's four pixels at a time, without branches: lanes are -1 where a test holds.
          // Mask 1 + the facing flag: 2 horizontal too, 3 without a normal. The horizontal ones
          // shape the hull, and those without a normal behind things standing on the plane
          // (RegionBoundary::first_along).
          for (; u + kCell <= width; u += kCell) {
            const int i = row + u;
            FloatLanes x, y, z;
            load_interleaved(points + 3 * std::size_t(i), x, y, z);
            const FloatLanes h = height_of(x, y, z);
            store_lanes(heights + i, h);
            const IntLanes free = taken_pixels ? load_bytes(taken_pixels + i) == 0 : IntLanes{} - 1;
            const IntLanes bridge = (h > threshold_lanes) & (h <= bridge_lanes) & free;
            const IntLanes inlier = (absolute(h) <= threshold_lanes) & (x * x + y * y <= max_r2_lanes) & free;
            store_bytes(mask + i, inlier & (1 + load_bytes(is_horizontal + i)));
            const int cell_inliers = count_true(inlier);
            counts[u / kCell] += cell_inliers;
            bridges[u / kCell] += count_true(bridge);
            inliers += cell_inliers;
          }
          for (; u < width; ++u) {  // the last pixels of a row whose width is no multiple of kCell
            const int i = row + u;
            const float* p = points + 3 * std::size_t(i);
            const float h = heights[i] = height_of(p[0], p[1], p[2]);
            mask[i] = 0;
            if (taken_pixels && taken_pixels[i]) continue;
            if (h > threshold && h <= bridge_height) {
              ++bridges[u / kCell];
              continue;
            }
            if (!(std::abs(h) <= threshold) || p[0] * p[0] + p[1] * p[1] > max_r2) continue;
            mask[i] = std::uint8_t(1 + is_horizontal[i]);
            ++inliers;
            ++counts[u / kCell];
          }
        }
        inliers_per_band[band] = inliers;
      },
      kCell);
  for (int n : inliers_per_band) out.num_inliers += n;
  hull_of_largest_region(cloud, inlier_mask, height, true, out, pool);
  if (out.hull.size() < 3) {
    out.reason = "the plane's inliers span no area";
    return;
  }
  // Height of the plane under the hull's centre.
  Vec2d centre = Vec2d::Zero();
  for (const Vec2d& h : out.hull) centre += h;
  centre /= double(out.hull.size());
  out.height_m = plane.height_at(centre);
  out.found = true;
}

void SupportPlaneFinder::hull_without_bridges(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& inlier_mask,
                                              const std::vector<float>& height, SupportPlane& out) {
  // Cells of horizontal inliers only: a wall's band at the plane's height would join them too.
  std::fill(bridge_count_.begin(), bridge_count_.end(), 0);
  std::fill(cell_count_.begin(), cell_count_.end(), 0);
  const int W = cloud.width, cw = (W + kCell - 1) / kCell;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < W; ++u)
      cell_count_[std::size_t(v / kCell) * cw + u / kCell] += inlier_mask[std::size_t(v) * W + u] == 2;
  out.hull.clear();
  out.hull_edge_open.clear();
  hull_of_largest_region(cloud, inlier_mask, height, false, out);
}

void SupportPlaneFinder::hull_of_largest_region(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask,
                                                const std::vector<float>& height, bool surface_behind,
                                                SupportPlane& out, ThreadPool* pool) {
  const int cw = (cloud.width + kCell - 1) / kCell, ch = (cloud.height + kCell - 1) / kCell;
  const int region = largest_inlier_region(cw, ch);
  if (region < 0) return;
  behind_cells_.assign(cell_parent_.size(), 0);
  const RegionBoundary boundary(cloud, mask, height, surface_behind, behind_cells_.data(), cell_parent_, cw, region,
                                out.plane, params_.inlier_distance_m);
  hull_points_.clear();
  hull_sides_.clear();
  edge_support_.clear();
  // Both ends of every row and column at most.
  const std::size_t max_ends = 2 * std::size_t(cloud.width + cloud.height);
  hull_points_.reserve(max_ends), hull_sides_.reserve(max_ends), edge_support_.reserve(max_ends);
  hull_input_.reserve(max_ends), vertex_sides_.reserve(max_ends);
  // The region's first and last cells per cell row and per cell column bound the scans.
  top_cell_.assign(cw, -1), bottom_cell_.assign(cw, -1), left_cell_.assign(ch, -1), right_cell_.assign(ch, -1);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx)
      if (cell_parent_[std::size_t(cy) * cw + cx] == region) {
        if (top_cell_[cx] < 0) top_cell_[cx] = cy;
        bottom_cell_[cx] = cy;
        if (left_cell_[cy] < 0) left_cell_[cy] = cx;
        right_cell_[cy] = cx;
      }
  collect_row_ends(cloud, boundary, pool);
  collect_column_ends(cloud, boundary, pool);
  hull_input_ = hull_points_;  // sorted by the hull; hull_sides_ follows hull_points_' order
  convex_hull(hull_input_, out.hull);
  simplify_convex_polygon(out.hull, kHullTolerance_m);
  classify_hull_edges(out);
}

// Connected inlier regions on a coarse grid of cells (4 x 4 pixels, counted in find), so that a
// far surface at the same height (another table, a chair) does not stretch the hull. Cells mostly
// covered by things standing on the plane connect too: a crowded table is seen in pieces between
// its objects (a strip behind a row of boxes), and the pieces are one surface. Leaves every
// cell's region root in cell_parent_ (-1: no inlier) and returns the root holding the most
// inliers, or -1 when there is none.
int SupportPlaneFinder::largest_inlier_region(int cw, int ch) {
  cell_parent_.resize(std::size_t(cw) * ch);
  for (std::size_t c = 0; c < cell_count_.size(); ++c)  // without a branch: cells in and out alternate at edges
    cell_parent_[c] = (int(cell_count_[c] > 0) | int(bridge_count_[c] >= kMinBridgePixels)) ? int(c) : -1;
  int* const parent = cell_parent_.data();
  const auto root = [parent](int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  // In cell order, each cell of the region joins its left and upper neighbours (done already): it
  // takes the left one's parent, or the upper one's, and only with both in the region are their
  // roots compared. A region's root stays its first cell, and a parent comes before its child.
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      const int c = cy * cw + cx;
      if (parent[c] < 0) continue;
      const bool left = cx > 0 && parent[c - 1] >= 0, up = cy > 0 && parent[c - cw] >= 0;
      if (left && up) {
        const int a = root(c - 1), b = root(c - cw);
        parent[c] = std::min(a, b);
        parent[std::max(a, b)] = std::min(a, b);  // the same root when they were one region already
      } else if (left) {
        parent[c] = parent[c - 1];
      } else if (up) {
        parent[c] = parent[c - cw];
      }
    }
  // Flatten every cell to its region's root and add the cells' counts up at the roots. A root is
  // its region's first cell, and a parent comes before its child: in cell order the parent is
  // flattened already, so its parent is the root.
  std::vector<int>& count = region_count_;
  count.assign(cell_parent_.size(), 0);
  for (std::size_t c = 0; c < cell_parent_.size(); ++c)
    if (cell_parent_[c] >= 0) count[cell_parent_[c] = cell_parent_[std::size_t(cell_parent_[c])]] += cell_count_[c];
  const int best = int(std::max_element(count.begin(), count.end()) - count.begin());
  return count[best] > 0 ? best : -1;
}

// Homographies keep convexity, so the hull's vertices are among each row's outermost horizontal
// inliers of the region: they become hull points, with the image borders they are at; those where
// the surface visibly ends support the hull's edges.
void SupportPlaneFinder::collect_row_ends(const OrganizedCloud& cloud, const RegionBoundary& boundary,
                                          ThreadPool* pool) {
  const int W = cloud.width, H = cloud.height;
  for_each_band_of_ends(pool, H, [&](int v0, int v1, BandEnds& ends) {
    for (int v = v0; v < v1; ++v) {
      const int cy = v / kCell;
      if (left_cell_[cy] < 0) continue;
      const int start = left_cell_[cy] * kCell, end = std::min(W, (right_cell_[cy] + 1) * kCell);
      const int from_left = boundary.first_along(start, v, 1, 0, end - start);
      if (from_left < 0) continue;
      const int first = start + from_left, last = end - 1 - boundary.first_along(end - 1, v, -1, 0, end - first);
      for (int u : {first, last}) {
        ends.points.push_back(boundary.on_plane(u, v));
        ends.sides.push_back(boundary.borders(u, v));
        if (!ends.sides.back() && boundary.ends_beyond(u, v, u == first ? -1 : 1, 0))
          ends.support.push_back(ends.points.back());
      }
    }
  });
}

// Each column's outermost horizontal inliers, too, support the edges the surface was seen to end
// along (a table's far and near edges run across the image rows).
void SupportPlaneFinder::collect_column_ends(const OrganizedCloud& cloud, const RegionBoundary& boundary,
                                             ThreadPool* pool) {
  const int W = cloud.width, H = cloud.height;
  for_each_band_of_ends(pool, W, [&](int u0, int u1, BandEnds& ends) {
    for (int u = u0; u < u1; ++u) {
      const int cx = u / kCell;
      if (top_cell_[cx] < 0) continue;
      const int top = top_cell_[cx] * kCell, bottom = std::min(H, (bottom_cell_[cx] + 1) * kCell) - 1;
      // Below the region's last cell (and above its first) no pixel is in it.
      const int from_top = boundary.first_along(u, top, 0, 1, bottom - top + 1);
      if (from_top >= 0) {
        const int v = top + from_top;
        if (!boundary.borders(u, v) && boundary.ends_beyond(u, v, 0, -1))
          ends.support.push_back(boundary.on_plane(u, v));
      }
      const int from_bottom = boundary.first_along(u, bottom, 0, -1, bottom - top + 1);
      if (from_bottom >= 0) {
        const int v = bottom - from_bottom;
        if (!boundary.borders(u, v) && boundary.ends_beyond(u, v, 0, 1))
          ends.support.push_back(boundary.on_plane(u, v));
      }
    }
  });
}

// Calls scan(first, end, ends) for bands of whole cell rows (or columns) of `lines` on the pool,
// then appends their ends in band order: the same as one scan over all lines. A band asks only
// its own cells' RegionBoundary cache, and in the same order as one scan.
template <class Scan>
void SupportPlaneFinder::for_each_band_of_ends(ThreadPool* pool, int lines, Scan&& scan) {
  const int bands = band_count(pool, lines);
  if (int(band_ends_.size()) < bands) band_ends_.resize(std::size_t(bands));
  for_each_row_band(
      pool, lines,
      [&](int first, int end, int band) {
        BandEnds& ends = band_ends_[std::size_t(band)];
        ends.points.clear(), ends.sides.clear(), ends.support.clear();
        const std::size_t most = 2 * std::size_t(end - first);  // both ends of every line
        ends.points.reserve(most), ends.sides.reserve(most), ends.support.reserve(most);
        scan(first, end, ends);
      },
      kCell);
  for (int band = 0; band < bands; ++band) {
    const BandEnds& ends = band_ends_[std::size_t(band)];
    hull_points_.insert(hull_points_.end(), ends.points.begin(), ends.points.end());
    hull_sides_.insert(hull_sides_.end(), ends.sides.begin(), ends.sides.end());
    edge_support_.insert(edge_support_.end(), ends.support.begin(), ends.support.end());
  }
}

// Open edges: between two vertices at the same image border the edge follows that border's trace
// on the plane (a straight image line is a straight line on the plane); an edge with no boundary
// point along its middle is a chord across a corner hidden behind an object. Beyond both the
// surface may go on, unseen.
void SupportPlaneFinder::classify_hull_edges(SupportPlane& out) {
  vertex_sides_.clear();
  for (const Vec2d& h : out.hull)
    vertex_sides_.push_back(hull_sides_[std::find(hull_points_.begin(), hull_points_.end(), h) - hull_points_.begin()]);
  const std::size_t n = out.hull.size();
  detail::reserve_with_headroom(out.hull_edge_open, n);
  out.hull_edge_open.assign(n, 0);
  for (std::size_t e = 0; e < n; ++e) {
    if (vertex_sides_[e] & vertex_sides_[(e + 1) % n]) {
      out.hull_edge_open[e] = 1;
      continue;
    }
    const Vec2d a = out.hull[e], along = out.hull[(e + 1) % n] - a;
    const double length = along.norm();
    if (length < kMinChord_m) continue;
    const Vec2d direction = along / length;
    bool supported = false;
    for (const Vec2d& b : edge_support_) {
      const Vec2d r = b - a;
      const double t = r.dot(direction);
      if (t > kEdgeMiddleStart * length && t < kEdgeMiddleEnd * length &&
          std::abs(direction.x() * r.y() - direction.y() * r.x()) < kEdgeSupport_m) {
        supported = true;
        break;
      }
    }
    out.hull_edge_open[e] = !supported;
  }
}

void copy_support_plane(const SupportPlane& from, SupportPlane& to) {
  to.found = from.found;
  to.reason = from.reason;
  to.plane = from.plane;
  to.height_m = from.height_m;
  detail::assign_with_headroom(to.hull, from.hull.begin(), from.hull.end());
  detail::assign_with_headroom(to.hull_edge_open, from.hull_edge_open.begin(), from.hull_edge_open.end());
  to.num_inliers = from.num_inliers;
  to.num_horizontal = from.num_horizontal;
  to.ransac_inliers = from.ransac_inliers;
}

bool SupportPlaneFinder::dominant_plane(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& facing_up,
                                        const Vec3d& up, double max_angle_rad, Plane& plane, int& support,
                                        ThreadPool* pool) {
  const float min_cos = float(std::cos(max_angle_rad));
  const float anywhere = std::numeric_limits<float>::infinity();
  collect_candidates(cloud, facing_up, SearchSpace{-anywhere, anywhere, anywhere, nullptr}, pool);
  support = 0;
  const int min_inliers = params_.min_inliers_for(cloud.size());
  if (num_candidates_ < min_inliers) return false;
  return ransac(cloud, up, min_cos, plane, support, pool) && support >= min_inliers;
}

Pose base_from_plane(const Plane& plane) {
  const Vec3d z = plane.normal;
  Vec3d x = Vec3d::UnitZ() - z * z.z();  // optical axis projected onto the plane
  if (x.norm() < 1e-6) x = Vec3d::UnitX() - z * z.x();
  x.normalize();
  const Vec3d y = z.cross(x);
  Mat3d R_camera_base;  // columns: base axes in camera coordinates
  R_camera_base << x, y, z;
  const Vec3d origin_in_camera = -plane.offset * z;  // the camera's foot point on the plane
  Pose T_base_camera = Pose::Identity();
  T_base_camera.linear() = R_camera_base.transpose();
  T_base_camera.translation() = -(R_camera_base.transpose() * origin_in_camera);
  return T_base_camera;
}

}  // namespace tablegrasp::perception
