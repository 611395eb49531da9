#include "tablegrasp/perception/objects.hpp"

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/detail/pixels.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <type_traits>

namespace tablegrasp::perception {

namespace {
// Candidate classes of mask_ (0: no candidate).
// kHigh: above max_height_m (in a band), clustered only to find what rises beyond it.
constexpr std::uint8_t kCore = 1, kFringe = 2, kOpen = 3, kHigh = 4;
constexpr float kHighBand_m = 0.05;
// A cluster's top and base as height quantiles (sampled_height_quantile): stray points aside.
constexpr double kTopQuantile = 0.995, kBaseQuantile = 0.02;

// The axial noise (standard deviation) of one depth z of a structured-light camera (Kinect;
// Nguyen, Izadi and Lovell, 3DIMPVT 2012: 1.2 mm + 1.9 mm (z - 0.4 m)^2, 1 cm at 2.5 m; the
// generator's sensor model too), and that of a 3 x 3 mean (over 3: nine pixels' noise independent).
float depth_noise_m(float z) { return 0.0012f + 0.0019f * (z - 0.4f) * (z - 0.4f); }
float smoothed_depth_noise_m(float z) { return depth_noise_m(z) / 3.0f; }
// A structure's foot inside the support region lies within this many noise sigmas of its footprint.
constexpr float kFootNoiseSigmas = 4.0f;

// A thin object (a pen one or two pixels wide at a low resolution) loses half its height in the
// 3 x 3 mean; the mean along the best of eight lines of three pixels through it keeps it (the four
// directions of the neighbours, and four knight's moves for the slopes between). It is a ridge on
// the surface: that line stands `min_sum` (summed over three) above the parallel lines two pixels
// away on both sides, and those are not below the surface by more than `table_sum` (a table warped
// by some millimetres, its disparity steps and a silhouette's corner above the floor are no
// ridges). A line's mean has sqrt(3) times the noise of the 3 x 3 mean, and the best of eight is
// taken: twice sqrt(3) the sigmas, so it works near the camera only, where the noise is low. `h`
// points at pixel (u, v)'s height; a NaN (no depth) fails a line, and a side without depth.
constexpr float kLineSigmas = 2.0f * 1.7320508f;
// Out of line: few pixels need it, and the candidate test it is called from stays small.
[[gnu::noinline]] bool on_thin_ridge(const float* h, int u, int v, int W, int H, float min_sum, float table_sum) {
  if (u < 3 || u + 3 >= W || v < 3 || v + 3 >= H) return false;
  const std::ptrdiff_t w = W;
  // Each line's step along it (one pixel, or a knight's move for the slopes between) and across.
  constexpr int kLines = 8;
  const std::ptrdiff_t along[kLines] = {1, w, w + 1, w - 1, w + 2, w - 2, 2 * w + 1, 2 * w - 1};
  const std::ptrdiff_t across[kLines] = {w, 1, w - 1, w + 1, w, w, 1, 1};
  // A side's sum over its pixels with depth, scaled to three (NaN when none has: it fails).
  const auto side = [h](std::ptrdiff_t centre, std::ptrdiff_t d) {
    float sum = 0;
    int count = 0;
    for (const std::ptrdiff_t o : {centre - d, centre, centre + d}) {
      const bool valid = h[o] == h[o];
      sum += valid ? h[o] : 0.0f;
      count += valid;
    }
    return count > 0 ? sum * 3.0f / float(count) : std::numeric_limits<float>::quiet_NaN();
  };
  // The eight lines' sums first, four at a time (the same adds in the same order): most pixels
  // have none high enough, and their tests would wait on each other's loads one by one.
  using detail::FloatLanes;
  const auto lines = [h](const std::ptrdiff_t* d) {
    return (FloatLanes{h[-d[0]], h[-d[1]], h[-d[2]], h[-d[3]]} + h[0]) + FloatLanes{h[d[0]], h[d[1]], h[d[2]], h[d[3]]};
  };
  const FloatLanes first = lines(along), second = lines(along + 4);
  int high = detail::lane_bits(first >= min_sum) | detail::lane_bits(second >= min_sum) << 4;
  for (; high; high &= high - 1) {
    const int k = __builtin_ctz(unsigned(high));
    const std::ptrdiff_t d = along[k];
    const float line = k < 4 ? first[k] : second[k - 4];
    const float a = side(2 * across[k], d), b = side(-2 * across[k], d);
    if (line - a >= min_sum && line - b >= min_sum && a >= -table_sum && b >= -table_sum) return true;
  }
  return false;
}

// Pixel i's four neighbours in a W x H image, -1 beyond its border (i - 1 of a row's first pixel
// is the last pixel of the row above, not a neighbour).
std::array<int, 4> four_neighbours(int i, int W, int H) {
  const int v = i / W, u = i - v * W;
  return {u > 0 ? i - 1 : -1, u + 1 < W ? i + 1 : -1, v > 0 ? i - W : -1, v + 1 < H ? i + W : -1};
}
}  // namespace

void ObjectParams::visit(ParamVisitor& v) {
  v.field("min_height_m", min_height_m,
          "least height above the plane of an object point: of its 3 x 3 mean, or of a thin ridge's line of three (a "
          "pen at a low resolution)");
  v.field(
      "min_height_noise_sigmas", min_height_noise_sigmas,
      "that smoothed height also exceeds this many standard deviations of its noise at the point's depth, "
      "sigma(z) / 3 (Kinect: sigma(z) = 1.2 mm + 1.9 mm (z - 0.4 m)^2; 0: off): sensor noise far away is no object");
  v.field("max_height_m", max_height_m,
          "a structure rising beyond this above the plane is no object (a wall, a cupboard); the objects standing "
          "against it are kept");
  v.field("max_length_m", max_length_m,
          "a cluster longer than this on the ground plane is no object (a wall or a counter's back along the "
          "surface, inside its hull)");
  v.field("hull_margin_m", hull_margin_m,
          "shrink the plane's convex hull by this before the inside test (shelf walls)");
  v.field("hull_extension_m", hull_extension_m,
          "points this far beyond the shrunk hull join objects that are partly inside it (occluded table corners)");
  v.field("min_inside_fraction", min_inside_fraction,
          "an object has at least this share of its points inside the shrunk hull or beyond its open edges (image "
          "border, hidden corner)");
  v.field("cluster_tolerance_m", cluster_tolerance_m, "points closer than this (plus the depth term) are one object");
  v.field("cluster_tolerance_per_m2", cluster_tolerance_per_m2,
          "depth term of the tolerance: this times depth squared");
  v.field("cluster_tolerance_per_px", cluster_tolerance_per_px,
          "resolution term of the tolerance: this times the pixel footprint (depth / focal) per pixel apart");
  v.field("cluster_window_px", cluster_window_px, "image neighbours up to this many pixels away are compared");
  v.field("min_points", min_points, "clusters with fewer points are dropped as noise");
  v.field("min_size_m", min_size_m, "clusters covering less visible surface than a square of this side are dropped");
  v.field("fragment_merge_factor", fragment_merge_factor,
          "a cluster 4x smaller than a neighbour within this times the tolerance joins it (0: never)");
  v.field("merge_container_pieces", merge_container_pieces,
          "a container's near wall and inner far wall, two clusters whose rims close into one ring, are one object");
  v.field("min_stack_step_m", min_stack_step_m,
          "an object standing on another's flat top and rising at least this above it is split off (0: never)");
}

void ObjectParams::validate() const {
  check::positive("objects.min_height_m", min_height_m);
  check::in_range("objects.min_height_noise_sigmas", min_height_noise_sigmas, 0.0, 10.0);
  check::less("objects.min_height_m", min_height_m, "objects.max_height_m", max_height_m);
  check::less("objects.min_size_m", min_size_m, "objects.max_length_m", max_length_m);
  check::non_negative("objects.hull_margin_m", hull_margin_m);
  check::non_negative("objects.hull_extension_m", hull_extension_m);
  check::in_range("objects.min_inside_fraction", min_inside_fraction, 0.0, 1.0);
  check::positive("objects.cluster_tolerance_m", cluster_tolerance_m);
  check::non_negative("objects.cluster_tolerance_per_m2", cluster_tolerance_per_m2);
  check::non_negative("objects.cluster_tolerance_per_px", cluster_tolerance_per_px);
  if (cluster_window_px < 1 || cluster_window_px > 10)
    check::fail("objects.cluster_window_px", cluster_window_px, "must be in [1, 10]");
  if (min_points < 1) check::fail("objects.min_points", min_points, "must be >= 1");
  check::non_negative("objects.min_size_m", min_size_m);
  check::in_range("objects.fragment_merge_factor", fragment_merge_factor, 0.0, 10.0);
  check::in_range("objects.min_stack_step_m", min_stack_step_m, 0.0, 1.0);
}

ObjectExtractor::ObjectExtractor(const ObjectParams& params) : params_(params) { params_.validate(); }

void ObjectExtractor::extract(const OrganizedCloud& cloud, const SupportPlane& support,
                              const std::vector<float>& height, double max_distance_m, double focal_px,
                              std::vector<ObjectSegment>& objects, std::vector<std::uint16_t>& labels,
                              int& num_candidates, ThreadPool* pool) {
  const int W = cloud.width, H = cloud.height, n = cloud.size();
  num_candidates = 0;
  rejected_.clear();
  if (!support.found) {
    labels.assign(n, 0);
    keep_spare_objects(objects, 0);
    return;
  }
  labels.resize(std::size_t(n));  // zeroed row by row in the candidate pass
  const Plane& plane = support.plane;
  // A candidate needs its raw height above half the minimum and its 3 x 3 mean height above the
  // minimum, or to lie on a thin ridge (on_thin_ridge): a pen 1 cm high stands out of sensor noise
  // and disparity steps after smoothing, while the raw height keeps the table pixels beside tall
  // objects out. Only the few pixels passing the raw test pay for the mean. A pixel failing the
  // mean but itself above the minimum is left for attach_weak_pixels.
  // Inside the shrunk hull a point is "core"; in a band beyond it, "fringe", or "open" where the
  // band lies beyond open hull edges only (the image border, or a corner hidden behind an object:
  // the surface may go on there). A cluster stays when enough of it is core or open, and keeps its
  // fringe: an object in front of the table's corner hides that corner, cutting the visible
  // table's hull through the object's foot.
  core_region_.assign(support.hull, params_.hull_margin_m);
  outer_region_.assign(support.hull, -params_.hull_extension_m);
  seen_edges_region_.assign(support.hull, params_.hull_margin_m, support.hull_edge_open);
  const ConvexRegion &core_region = core_region_, &outer_region = outer_region_,
                     &seen_edges_region = seen_edges_region_;
  const float min_h = float(params_.min_height_m), max_h = float(params_.max_height_m);
  const float raw_min = 0.5f * min_h, noise_sigmas = float(params_.min_height_noise_sigmas);
  const float max_r2 = float(max_distance_m * max_distance_m);
  const OrganizedClustering::Tolerance tolerance{params_.cluster_tolerance_m, params_.cluster_tolerance_per_m2,
                                                 params_.cluster_tolerance_per_px, focal_px > 0 ? focal_px : 525.0};
  // A diagonal neighbour's tolerance (Tolerance::limit_m(z, sqrt 2)), in float for the candidate test.
  const float same_surface_m = float(tolerance.base_m), same_surface_per_m2 = float(tolerance.per_m2),
              same_surface_per_m = float(tolerance.per_pixel * std::sqrt(2.0) / tolerance.focal_px);
  mask_.resize(std::size_t(n));
  weak_pixels_.resize(std::size_t(band_count(pool, H)));
  int candidates_per_band[ThreadPool::kMaxThreads] = {};
  for_each_row_band(
      pool, H,
      [&, W, H, raw_min, max_h, min_h, noise_sigmas, max_r2, same_surface_m, same_surface_per_m2, same_surface_per_m](
          int first_row, int end_row, int band) {
        // Plain pointers: through the vectors' references every store would force reloads.
        const float* heights = height.data();
        const float* depths = cloud.depth_m.data();
        const Vec3f* points = cloud.points.data();
        std::uint8_t* mask = mask_.data();
        int candidates = 0;
        // Room for every pixel of the band: no frame reallocates it (pages are only touched as used).
        std::vector<int>& weak_pixels = weak_pixels_[std::size_t(band)];
        weak_pixels.clear();
        weak_pixels.reserve(std::size_t(end_row - first_row) * std::size_t(W));
        std::fill(labels.begin() + std::ptrdiff_t(first_row) * W, labels.begin() + std::ptrdiff_t(end_row) * W, 0);
        std::fill(mask + std::ptrdiff_t(first_row) * W, mask + std::ptrdiff_t(end_row) * W, 0);
        // The 3 x 3 mean's sum and count at pixel i, for one pixel (float) or four side by side
        // (lanes; the same adds in the same order, so the same sums). The mean leaves out the
        // neighbours in front of the pixel, nearer by more than the cluster tolerance: a table
        // pixel just behind an object, seen over its top, would borrow the object's height (far
        // tables, whose disparity steps lift rows of table pixels by millimetres, made specks of
        // it). Those behind stay: leaving out every neighbour off the pixel's depth takes the
        // averaging away from a noisy pixel. NaN (no depth) adds nothing, without a branch.
        const auto mean_terms = [&](std::size_t i, auto zero, auto& sum, auto& count) __attribute__((always_inline)) {
          using Value = decltype(zero);
          const auto at = [](const float* p) {
            if constexpr (std::is_same_v<Value, float>)
              return *p;
            else
              return detail::load_lanes<Value>(p);
          };
          const Value z = at(depths + i), reach = z * (same_surface_per_m2 * z + same_surface_per_m) + same_surface_m;
          const Value nearest = z - reach;
          sum = zero;
          count = std::remove_reference_t<decltype(count)>{};
          for (int dv = -1; dv <= 1; ++dv) {
            const float* row = heights + i + std::ptrdiff_t(dv) * W;
            const float* depth_row = depths + i + std::ptrdiff_t(dv) * W;
            for (int du = -1; du <= 1; ++du) {
              const Value h = at(row + du);
              if constexpr (std::is_same_v<Value, float>) {
                const bool valid = h == h && at(depth_row + du) >= nearest;
                sum += valid ? h : 0.0f;
                count += valid;
              } else {
                const detail::IntLanes valid = (h == h) & (at(depth_row + du) >= nearest);
                sum += detail::masked(valid, h);
                count -= valid;
              }
            }
          }
        };
        // The full test for pixel i of a row, which passed the raw height test, with its mean's
        // sum and count.
        const auto test = [&](std::size_t i, float h, float sum, int count) __attribute__((always_inline)) {
          const bool high = h > max_h;
          if (!high) {
            const float z = depths[i];
            // Failing the mean, a pixel may lie on a thin ridge; if not, one itself above the
            // minimum is left for attach_weak_pixels.
            const float noise = smoothed_depth_noise_m(z);
            if (sum < min_h * float(count) || sum < noise_sigmas * noise * float(count)) {
              if (!on_thin_ridge(heights + i, int(i % std::size_t(W)), int(i / std::size_t(W)), W, H,
                                 3.0f * std::max(min_h, kLineSigmas * noise_sigmas * noise), 3.0f * min_h)) {
                if (h >= min_h) weak_pixels.push_back(int(i));
                return;
              }
            }
          }
          const Vec3f& p = points[i];
          if (p.x() * p.x() + p.y() * p.y() > max_r2) return;
          const Vec3d foot = p.cast<double>() - double(h) * plane.normal;
          const Vec2d xy = foot.head<2>();
          if (high) {
            if (outer_region.contains(xy)) mask[i] = kHigh;
            return;
          }
          if (core_region.contains(xy))
            mask[i] = kCore;
          else if (outer_region.contains(xy))
            mask[i] = seen_edges_region.contains(xy) ? kOpen : kFringe;
          else
            return;
          ++candidates;
        };
        // The raw height test four pixels at a time: most pixels (the table, the background, no
        // depth) fail it, and a block of four that fails costs no branch per pixel.
        const float raw_max = max_h + kHighBand_m;
        for (int v = std::max(1, first_row); v < std::min(H - 1, end_row); ++v) {
          const std::size_t row = std::size_t(v) * W;
          int u = 1;
          for (; u + 4 < W; u += 4) {
            const detail::FloatLanes h = detail::load_lanes<detail::FloatLanes>(heights + row + u);
            int bits = detail::lane_bits((h >= raw_min) & (h <= raw_max));
            if (!bits) continue;
            detail::FloatLanes sums;
            detail::IntLanes counts;
            mean_terms(row + u, detail::FloatLanes{}, sums, counts);
            for (; bits; bits &= bits - 1) {
              const int k = __builtin_ctz(unsigned(bits));
              test(row + u + k, h[k], sums[k], counts[k]);
            }
          }
          for (; u + 1 < W; ++u) {
            const float h = heights[row + u];
            if (!(h >= raw_min && h <= raw_max)) continue;
            float sum;
            int count;
            mean_terms(row + u, 0.0f, sum, count);
            test(row + u, h, sum, count);
          }
        }
        candidates_per_band[band] = candidates;
      });
  for (int c : candidates_per_band) num_candidates += c;

  const OrganizedClustering::HorizontalFaces faces{height.data(), plane.normal.cast<float>(),
                                                   cloud.viewpoint.cast<float>(),
                                                   float(plane.signed_distance(cloud.viewpoint))};
  num_clusters_ = clustering_.cluster(cloud, mask_, tolerance, params_.min_points, params_.cluster_window_px, clusters_,
                                      &faces, pool);
  detail::reserve_with_headroom(cluster_base_m_, std::size_t(num_clusters_));
  cluster_base_m_.assign(std::size_t(num_clusters_), 0.0f);  // split_stacked raises those standing on another
  separate_tall_structures(cloud, params_.min_points, float(params_.max_height_m));
  merge_fragments(cloud, height, tolerance);
  if (params_.merge_container_pieces) merge_container_pieces(cloud, height, tolerance.focal_px);
  if (params_.min_stack_step_m > 0) {
    split_stacked(cloud, height, tolerance.focal_px);
    merge_bridged_pieces(cloud, height, tolerance.focal_px);
    stand_on_neighbours(cloud, height);
  }
  // A cluster stays when enough of it is core and it covers enough visible surface: the pixel
  // footprints (z / f)^2 add up to at least min_size_m^2, whatever the resolution.
  const double inv_f2 = 1.0 / (tolerance.focal_px * tolerance.focal_px);
  const double min_area = params_.min_size_m * params_.min_size_m;
  // Every object's pixel buffer takes the largest (see cluster()) and every weak pixel it may be given.
  std::size_t kept = 0, largest = 0;
  for (int c = 0; c < num_clusters_; ++c) largest = std::max(largest, clusters_[std::size_t(c)].size());
  for (const std::vector<int>& weak_pixels : weak_pixels_) largest += weak_pixels.size();
  for (int c = 0; c < num_clusters_; ++c) {
    const std::vector<int>& cluster = clusters_[std::size_t(c)];
    std::size_t core = 0;
    double area = 0.0;
    for (int i : cluster) {
      core += mask_[i] != kFringe;
      area += double(cloud.depth_m[i]) * cloud.depth_m[i] * inv_f2;
    }
    if (double(core) < params_.min_inside_fraction * double(cluster.size()) || area < min_area) continue;
    if (is_surface_bump(cloud, height, cluster, area, tolerance.focal_px)) continue;
    if (objects.size() <= kept) {  // an object more than the last frame had: a spare one's buffers
      if (spare_objects_.empty()) spare_objects_.emplace_back();
      objects.push_back(std::move(spare_objects_.back()));
      spare_objects_.pop_back();
    }
    ObjectSegment& object = objects[kept++];
    object.id = int(kept);
    object.base_m = cluster_base_m_[std::size_t(c)];
    detail::reserve_with_headroom(object.pixels, largest);
    object.pixels.assign(cluster.begin(), cluster.end());
    for (int i : object.pixels) labels[i] = std::uint16_t(object.id);
  }
  keep_spare_objects(objects, kept);
  attach_weak_pixels(cloud, tolerance, objects, labels, largest);
  // Their shapes, each from its own pixels and with its own scratch buffer (sized for the largest's
  // highest points, as the pixel buffers are for the largest).
  if (object_heights_.size() < kept) object_heights_.resize(kept);
  for (std::size_t k = 0; k < kept; ++k) detail::reserve_with_headroom(object_heights_[k], largest / 200 + 1);
  largest_first(
      int(kept), [&](int k) { return objects[std::size_t(k)].pixels.size(); }, describe_order_);
  const auto describe_one = [&](int k) {
    const std::size_t object = std::size_t(describe_order_[std::size_t(k)]);
    describe(cloud, plane, objects[object], object_heights_[object]);
  };
  run_tasks(pool, int(kept), describe_one);
  reject_long_structures(objects, labels);
}

// A small low cluster (visible surface `area_m2` up to kMaxBumpArea_m2, all of it below kLowObject_m)
// whose surroundings kOut_m out stand at least kBumpShare of its height above the plane is a
// smooth bump of the surface, not a thing on it: a flat thing (a pen, a cloth) stands up from the
// table in a step, and a few millimetres out the table is level (generated pens and cloths: at most
// 0.2 of their height there; a box seen over a nearer thing as a low strip 0.33). Real Kinect
// tables bulge by 7-9 mm in fixed places of the image (OSD: 0.69-0.77 there, eight false objects
// of 40-133 pixels, 2-7 cm^2, at 1.1-1.5 m).
bool ObjectExtractor::is_surface_bump(const OrganizedCloud& cloud, const std::vector<float>& height,
                                      const std::vector<int>& cluster, double area_m2, double focal_px) {
  constexpr double kMaxBumpArea_m2 = 0.005;
  constexpr float kLowObject_m = 0.02f, kBumpShare = 0.5f;
  if (area_m2 > kMaxBumpArea_m2) return false;
  constexpr double kOut_m = 0.007;  // how far out the surroundings are looked at (3 pixels in OSD)
  constexpr int kMinRing = 8;
  constexpr float kAway_m2 = float(0.25 * kOut_m * kOut_m);  // half that away on the ground at least
  double inside = 0, depth = 0;
  float top = 0;
  for (int i : cluster) {
    inside += height[std::size_t(i)], depth += cloud.depth_m[std::size_t(i)];
    top = std::max(top, height[std::size_t(i)]);
  }
  if (!(top < kLowObject_m)) return false;
  const float h = float(inside / double(cluster.size()));
  const int out_px = std::max(1, int(std::lround(kOut_m * focal_px * double(cluster.size()) / depth)));
  const int W = cloud.width, H = cloud.height;
  if (index_in_cluster_.size() != std::size_t(cloud.size())) index_in_cluster_.assign(std::size_t(cloud.size()), -1);
  for (int i : cluster) index_in_cluster_[std::size_t(i)] = 0;
  double ring = 0;
  int count = 0;
  for (int i : cluster) {
    const int v = i / W, u = i - v * W;
    for (const auto& [du, dv] :
         {std::pair{out_px, 0}, std::pair{-out_px, 0}, std::pair{0, out_px}, std::pair{0, -out_px}}) {
      if (u + du < 0 || u + du >= W || v + dv < 0 || v + dv >= H) continue;
      const std::size_t j = std::size_t(i + dv * W + du);
      const float hj = height[j];
      // Its own pixel, another candidate (a thing beside it, or hiding part of it), no depth; or
      // not away from it on the ground (the lower part of its own face: a box seen over a nearer
      // thing as a low strip).
      if (index_in_cluster_[j] == 0 || mask_[j] != 0 || !(hj < 1.5f * h) ||
          (cloud.points[j].head<2>() - cloud.points[std::size_t(i)].head<2>()).squaredNorm() < kAway_m2)
        continue;
      ring += hj;
      ++count;
    }
  }
  for (int i : cluster) index_in_cluster_[std::size_t(i)] = -1;
  return count >= kMinRing && ring / count >= kBumpShare * h;
}

// An object longer than max_length_m is a structure along the surface inside its hull (a wall at a
// counter's back, reaching up to the cupboards over it: neither higher than max_height_m nor
// beyond the support region). The objects after it move up, their ids and labels with them.
void ObjectExtractor::reject_long_structures(std::vector<ObjectSegment>& objects, std::vector<std::uint16_t>& labels) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    ObjectSegment& object = objects[k];
    if (object.extent_m.head<2>().maxCoeff() > params_.max_length_m) {
      RejectedStructure structure;
      structure.reason = "longer than objects.max_length_m";
      structure.num_points = int(object.pixels.size());
      structure.centroid = object.centroid;
      rejected_.push_back(structure);
      for (int i : object.pixels) labels[std::size_t(i)] = 0;
      continue;
    }
    if (kept != k) {
      std::swap(objects[kept], object);
      objects[kept].id = int(kept + 1);
      for (int i : objects[kept].pixels) labels[std::size_t(i)] = std::uint16_t(kept + 1);
    }
    ++kept;
  }
  keep_spare_objects(objects, kept);
}

// A cluster reaching into the band above max_height_m is a structure rising beyond it (a wall
// behind the desk, a cupboard beside it, a person): no object; so is one whose part beyond the
// support region is longer than that (a wall seen only up to less), or half that when the image's
// top border cuts that part (a wall seen only as a strip up to the top of the image). It stands
// beyond the support region, so its points inside the shrunk hull (core) are what stands on the
// table against it: those are kept, as one cluster per connected part, but for parts within the
// depth noise's reach of its footprint (its own foot); the rest is reported in rejected_.
void ObjectExtractor::separate_tall_structures(const OrganizedCloud& cloud, int min_points, float max_size_m) {
  rejected_.clear();
  detail::reserve_with_headroom(rejected_, 8);
  std::size_t largest = 0;
  for (int c = 0; c < num_clusters_; ++c) largest = std::max(largest, clusters_[std::size_t(c)].size());
  detail::reserve_with_headroom(state_, largest);
  detail::reserve_with_headroom(queue_, largest);
  const int W = cloud.width, H = cloud.height, n = cloud.size();
  const std::size_t num_clusters = std::size_t(num_clusters_);
  bool changed = false;
  for (std::size_t c = 0; c < num_clusters; ++c) {
    std::vector<int>& cluster = clusters_[c];
    int high = 0;
    Eigen::AlignedBox2f outside;  // the part beyond the support region, on the ground plane
    bool outside_cut = false;     // whether the image's top border cuts that part
    for (int i : cluster) {
      const std::uint8_t m = mask_[std::size_t(i)];
      high += m == kHigh;
      if (m != kFringe && m != kHigh) continue;
      outside.extend(cloud.points[std::size_t(i)].head<2>());
      outside_cut |= i < 2 * W;  // the candidates' top row (the 3 x 3 mean needs the row above)
    }
    // Beyond the support region, a thing standing on the table reaches no further than its own
    // size: a part longer than max_height_m there is a wall or cupboard along the table's edge;
    // longer than half that, when the image's top border cuts it (a wall behind a desk seen only
    // as a strip up to the top of the image: how far it goes on up is not in view). A thing at
    // the table's side cut by the side border shows its top, and is measured as any other.
    const bool long_outside =
        !outside.isEmpty() && outside.diagonal().norm() > (outside_cut ? 0.5f : 1.0f) * max_size_m;
    if (high == 0 && !long_outside) continue;
    if (high < min_points && !long_outside) {  // a few points above the limit (noise, a flying pixel): dropped
      cluster.erase(
          std::remove_if(cluster.begin(), cluster.end(), [&](int i) { return mask_[std::size_t(i)] == kHigh; }),
          cluster.end());
      changed = true;
      continue;
    }
    changed = true;
    RejectedStructure structure;
    structure.reason =
        high >= min_points ? "rises beyond objects.max_height_m above the support plane"
        : outside_cut
            ? "goes on beyond the support region and up out of the image, for more than half objects.max_height_m"
            : "goes on beyond the support region for more than objects.max_height_m";
    // Its footprint: a grid of kCell_m cells on the ground plane under its points beyond the
    // support region. Its points inside the region (its foot, a wall's lower part the hull
    // reaches) are those over that footprint: they go with it too.
    constexpr float kCell_m = 0.01f;
    Eigen::AlignedBox2f box;
    for (int i : cluster)
      if (mask_[std::size_t(i)] != kCore) box.extend(cloud.points[std::size_t(i)].head<2>());
    box.min() -= Vec2f::Constant(2 * kCell_m), box.max() += Vec2f::Constant(2 * kCell_m);
    const Eigen::Vector2i cells = ((box.max() - box.min()) / kCell_m).cast<int>() + Eigen::Vector2i::Ones();
    const std::size_t num_cells = std::size_t(cells.x()) * std::size_t(cells.y());
    detail::reserve_with_headroom(footprint_cells_, num_cells);
    footprint_cells_.assign(num_cells, 0);
    // A point's cell, or -1 off the grid (a point inside the region far from the structure: it
    // lies over no cell of its footprint, however near the grid's border cell in one axis).
    const auto cell = [&](const Vec3f& p) -> std::ptrdiff_t {
      const Vec2f at = (p.head<2>() - box.min()) / kCell_m;
      if (!(at.x() >= 0 && at.y() >= 0 && at.x() < float(cells.x()) && at.y() < float(cells.y()))) return -1;
      return std::ptrdiff_t(at.y()) * cells.x() + std::ptrdiff_t(at.x());
    };
    for (int i : cluster)
      if (mask_[std::size_t(i)] != kCore) {
        const std::ptrdiff_t at = cell(cloud.points[std::size_t(i)]);  // on the grid: it spans these points
        const std::ptrdiff_t x = at % cells.x(), y = at / cells.x();
        for (std::ptrdiff_t yy = std::max<std::ptrdiff_t>(y - 1, 0);
             yy <= std::min<std::ptrdiff_t>(y + 1, cells.y() - 1); ++yy)
          for (std::ptrdiff_t xx = std::max<std::ptrdiff_t>(x - 1, 0);
               xx <= std::min<std::ptrdiff_t>(x + 1, cells.x() - 1); ++xx)
            footprint_cells_[std::size_t(yy * cells.x() + xx)] = 1;
      }
    const auto over_footprint = [&](const Vec3f& p) {
      const std::ptrdiff_t at = cell(p);
      return at >= 0 && footprint_cells_[std::size_t(at)];
    };
    // Its foot as the sensor's noise scatters it: a far wall's points inside the region lie up to
    // a few noise sigmas off its footprint along the rays, in slivers of a few pixels each. Is a
    // footprint cell within that reach of point p (at depth z)? The footprint's cells reach one
    // cell out already (reach 0 is over_footprint); the cells off the grid are none.
    const auto near_footprint = [&](const Vec3f& p, float z) {
      const int reach = std::max(0, int(kFootNoiseSigmas * depth_noise_m(z) / kCell_m) - 1);  // whole cells
      const Vec2f at = (p.head<2>() - box.min()) / kCell_m;
      if (!(at.x() > float(-reach - 1) && at.y() > float(-reach - 1) && at.x() < float(cells.x() + reach) &&
            at.y() < float(cells.y() + reach)))
        return false;  // NaN too
      const int x = int(std::floor(at.x())), y = int(std::floor(at.y()));
      for (int yy = std::max(y - reach, 0); yy <= std::min(y + reach, cells.y() - 1); ++yy)
        for (int xx = std::max(x - reach, 0); xx <= std::min(x + reach, cells.x() - 1); ++xx)
          if (footprint_cells_[std::size_t(yy) * std::size_t(cells.x()) + std::size_t(xx)]) return true;
      return false;
    };
    Vec3d sum = Vec3d::Zero();
    const auto to_structure = [&](int i) {
      ++structure.num_points;
      sum += cloud.points[std::size_t(i)].cast<double>();
    };
    std::size_t kept = 0;
    for (int i : cluster) {
      if (mask_[std::size_t(i)] == kCore && !over_footprint(cloud.points[std::size_t(i)]))
        cluster[kept++] = i;
      else
        to_structure(i);
    }
    // The parts left (objects against the structure), each connected in the image; the first
    // takes the cluster's buffer.
    std::vector<int>& rest = stack_work_;
    detail::reserve_with_headroom(rest, largest);
    rest.assign(cluster.begin(), cluster.begin() + std::ptrdiff_t(kept));
    if (index_in_cluster_.size() != std::size_t(n)) index_in_cluster_.assign(std::size_t(n), -1);
    for (std::size_t k = 0; k < rest.size(); ++k) index_in_cluster_[std::size_t(rest[k])] = int(k);
    state_.assign(rest.size(), 0);
    bool first = true;
    for (std::size_t seed = 0; seed < rest.size(); ++seed) {
      if (state_[seed]) continue;
      queue_.clear();
      queue_.push_back(int(seed));
      state_[seed] = 1;
      for (std::size_t q = 0; q < queue_.size(); ++q) {
        const int i = rest[std::size_t(queue_[q])];
        for (const int j : four_neighbours(i, W, H)) {
          if (j < 0) continue;
          const int k = index_in_cluster_[std::size_t(j)];
          if (k >= 0 && !state_[std::size_t(k)]) state_[std::size_t(k)] = 1, queue_.push_back(k);
        }
      }
      if (int(queue_.size()) < min_points) continue;
      // A part lying within the noise's reach of the footprint, all but a tenth of it, is of the
      // structure: a thing standing against it shows its front that much nearer at least.
      const std::size_t beyond_allowed = queue_.size() / 10;
      std::size_t beyond = 0;
      for (std::size_t q = 0; q < queue_.size() && beyond <= beyond_allowed; ++q) {
        const int i = rest[std::size_t(queue_[q])];
        beyond += !near_footprint(cloud.points[std::size_t(i)], cloud.depth_m[std::size_t(i)]);
      }
      if (beyond <= beyond_allowed) {
        for (int k : queue_) to_structure(rest[std::size_t(k)]);
        continue;
      }
      // The first part takes the cluster's place, the others come after all clusters.
      std::vector<int>& part = first ? clusters_[c] : add_cluster(cluster_base_m_[c]);
      first = false;
      part.clear();
      detail::reserve_with_headroom(part, queue_.size());
      for (int k : queue_) part.push_back(rest[std::size_t(k)]);
      std::sort(part.begin(), part.end());
    }
    for (int i : rest) index_in_cluster_[std::size_t(i)] = -1;
    if (first) clusters_[c].clear();  // nothing stands against it
    rest.clear();
    structure.centroid = sum / double(std::max(1, structure.num_points));
    rejected_.push_back(structure);
  }
  if (changed) compact_clusters();
}

// A pixel at least min_height_m above the plane that failed the smoothed tests (a thin object's
// edge, a pen's pixel no line of three fits) belongs to the object of the eight neighbours it is
// within the cluster tolerance of, when they are of one object only: it joins no two, makes no
// object of noise, and spreads nowhere (all are decided on the labels the clusters left).
void ObjectExtractor::attach_weak_pixels(const OrganizedCloud& cloud, const OrganizedClustering::Tolerance& tolerance,
                                         std::vector<ObjectSegment>& objects, std::vector<std::uint16_t>& labels,
                                         std::size_t largest) {
  const int W = cloud.width;
  attached_.assign(objects.size(), 0);
  detail::reserve_with_headroom(merged_, largest);
  const std::uint16_t* label = labels.data();
  constexpr float kDiagonal = 1.41421356f;
  for (const std::vector<int>& weak_pixels : weak_pixels_)
    for (const int i : weak_pixels) {  // never on the image's border (see the candidate pass)
      const Vec3f& p = cloud.points[std::size_t(i)];
      const float z = cloud.depth_m[std::size_t(i)];
      std::uint16_t id = 0;
      bool one = true;
      for (const auto& [j, pixels] :
           {std::pair{i - W - 1, kDiagonal}, std::pair{i - W, 1.0f}, std::pair{i - W + 1, kDiagonal},
            std::pair{i - 1, 1.0f}, std::pair{i + 1, 1.0f}, std::pair{i + W - 1, kDiagonal}, std::pair{i + W, 1.0f},
            std::pair{i + W + 1, kDiagonal}}) {
        const std::uint16_t l = label[j];
        if (l == 0 || l == id) continue;
        const float limit = float(tolerance.limit_m(std::min(z, cloud.depth_m[std::size_t(j)]), pixels));
        if ((cloud.points[std::size_t(j)] - p).squaredNorm() > limit * limit) continue;
        one &= id == 0;
        id = l;
      }
      if (id == 0 || !one) continue;
      objects[std::size_t(id - 1)].pixels.push_back(i);
      ++attached_[std::size_t(id - 1)];
    }
  // Each object's attached pixels follow its own, both in row order: one merge.
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (attached_[k] == 0) continue;
    std::vector<int>& pixels = objects[k].pixels;
    const auto tail = pixels.end() - attached_[k];
    for (auto q = tail; q != pixels.end(); ++q) labels[std::size_t(*q)] = std::uint16_t(objects[k].id);
    merged_.resize(pixels.size());
    std::merge(pixels.begin(), tail, tail, pixels.end(), merged_.begin());
    pixels.assign(merged_.begin(), merged_.end());
  }
}

// Fewer objects than the last frame: the ones beyond `kept` go to the spares, buffers and all.
void ObjectExtractor::keep_spare_objects(std::vector<ObjectSegment>& objects, std::size_t kept) {
  while (objects.size() > kept) {
    spare_objects_.push_back(std::move(objects.back()));
    objects.pop_back();
  }
}

namespace {
// The merges compare clusters pairwise: beyond this many clusters (noise, not a table) they are
// skipped, so that no frame takes quadratic time...
constexpr int kMaxClustersPaired = 64;
// ...and so is the fragment merge's pairwise pre-test of image boxes beyond this many.
constexpr int kMaxClustersBoxed = 256;
}  // namespace

// A small cluster right beside a much larger one (a cup's handle, the top disc of a folded cloth)
// is part of it: merged when some pair of their points, at most about a centimetre apart in the
// image (3 to 12 pixels), is within fragment_merge_factor times the cluster tolerance. A fragment
// held above the table (nothing stands in the air), beside a larger one that stands lower, within
// its rows in the image and its height, is a part of it too when their points come within
// kFloatingReach_m horizontally: a cup's handle is seen beside the body across the sensor's
// shadow, centimetres behind its silhouette.
void ObjectExtractor::merge_fragments(const OrganizedCloud& cloud, const std::vector<float>& height,
                                      const OrganizedClustering::Tolerance& tolerance) {
  if (params_.fragment_merge_factor <= 0.0 || num_clusters_ < 2) return;
  const int W = cloud.width, H = cloud.height;
  const std::size_t num_clusters = std::size_t(num_clusters_);
  mark_clusters(cloud, true);  // cleared again at the end
  constexpr double kReach_m = 0.01;
  constexpr int kMinReach = 3, kMaxReach = 12;
  constexpr std::size_t kSizeRatio = 4;      // the larger one has at least this many times the points
  constexpr float kFloating_m = 0.02f;       // a fragment's lowest points this high above the plane float...
  constexpr float kTopSlack_m = 0.01f;       // ...and it rises at most this far above the larger one's top
  constexpr float kFloatingReach_m = 0.05f;  // ...whose points it comes this close to horizontally
  std::size_t largest = 0;
  for (std::size_t c = 0; c < num_clusters; ++c) largest = std::max(largest, clusters_[c].size());
  // Each cluster's box in the image: a fragment looks only near the clusters large enough to take
  // it, whose boxes come within kMaxReach of its own (most fragments in a crowded frame have none).
  const bool paired = num_clusters_ <= kMaxClustersBoxed;
  detail::reserve_with_headroom(image_boxes_, num_clusters);
  detail::reserve_with_headroom(near_targets_, num_clusters);
  detail::reserve_with_headroom(holds_floating_, num_clusters);
  image_boxes_.resize(num_clusters);
  for (std::size_t c = 0; c < num_clusters; ++c) {
    ImageBox& box = image_boxes_[c];
    box = ImageBox{W, H, -1, -1};
    for (int i : clusters_[c]) box.extend(i % W, i / W);
  }
  for (std::size_t c = 0; c < num_clusters; ++c) {
    std::vector<int>& small = clusters_[c];
    if (kSizeRatio * small.size() > largest) continue;  // nothing is large enough to take it
    near_targets_.clear();
    for (std::size_t o = 0; o < num_clusters && paired; ++o)
      if (o != c && clusters_[o].size() >= kSizeRatio * small.size() &&
          image_boxes_[o].near(image_boxes_[c], kMaxReach))
        near_targets_.push_back(int(o));
    if (paired && near_targets_.empty()) continue;
    // Which of the near targets may take it as a floating part (none past kMaxClustersBoxed).
    holds_floating_.assign(num_clusters, 0);
    if (paired) {
      const float low = sampled_height_quantile(small, height, kBaseQuantile);
      if (low >= kFloating_m && seen_under(cloud, c)) {
        const float top = sampled_height_quantile(small, height, kTopQuantile);
        const ImageBox& piece = image_boxes_[c];
        for (int o : near_targets_) {
          // Beside it in the image, within its rows: an object whose foot is hidden behind a nearer
          // one shows above it (farther up the image), not beside it.
          const ImageBox& body = image_boxes_[std::size_t(o)];
          if (piece.v0 < body.v0 || piece.v1 > body.v1) continue;
          const std::vector<int>& other = clusters_[std::size_t(o)];
          holds_floating_[std::size_t(o)] =
              sampled_height_quantile(other, height, kTopQuantile) + kTopSlack_m >= top &&
              sampled_height_quantile(other, height, kBaseQuantile) < low - kFloating_m / 2;
        }
      }
    }
    int target = -1;
    for (int i : small) {
      const int v = i / W, u = i - v * W;
      // Only its border pixels can be next to another cluster.
      if (u > 0 && v > 0 && u + 1 < W && v + 1 < H && cluster_of_[i - 1] == int(c) && cluster_of_[i + 1] == int(c) &&
          cluster_of_[i - W] == int(c) && cluster_of_[i + W] == int(c))
        continue;
      const float z = cloud.depth_m[i];
      const int reach = std::clamp(int(std::ceil(kReach_m * tolerance.focal_px / z)), kMinReach, kMaxReach);
      const ImageBox window{u - reach, v - reach, u + reach, v + reach};
      if (paired && std::none_of(near_targets_.begin(), near_targets_.end(),
                                 [&](int o) { return image_boxes_[std::size_t(o)].near(window, 0); }))
        continue;
      const float limit = float(params_.fragment_merge_factor * tolerance.limit_m(z, 1.0));
      for (int dv = std::max(-reach, -v); dv <= reach && v + dv < H && target < 0; ++dv)
        for (int du = std::max(-reach, -u); du <= reach && u + du < W; ++du) {
          const int j = i + dv * W + du, other = cluster_of_[j];
          if (other < 0 || other == int(c) || clusters_[other].size() < kSizeRatio * small.size()) continue;
          const Vec3f d = cloud.points[j] - cloud.points[i];
          if (d.squaredNorm() <= limit * limit || (holds_floating_[std::size_t(other)] &&
                                                   d.head<2>().squaredNorm() <= kFloatingReach_m * kFloatingReach_m)) {
            target = other;
            break;
          }
        }
      if (target >= 0) break;
    }
    if (target < 0) continue;
    for (int i : small) cluster_of_[i] = target;
    image_boxes_[std::size_t(target)].extend(image_boxes_[c]);
    absorb(std::size_t(target), c);
  }
  mark_clusters(cloud, false);
  compact_clusters();
}

// cluster_of_: each of this frame's clusters' pixels its index (`marked`), or -1 again. It is -1
// everywhere else at all times.
void ObjectExtractor::mark_clusters(const OrganizedCloud& cloud, bool marked) {
  if (cluster_of_.size() != std::size_t(cloud.size())) cluster_of_.assign(std::size_t(cloud.size()), -1);
  for (int c = 0; c < num_clusters_; ++c)
    for (int i : clusters_[std::size_t(c)]) cluster_of_[std::size_t(i)] = marked ? c : -1;
}

// Whether the image shows what lies under fragment `c` (while cluster_of_ marks the clusters):
// below most of its columns' lowest pixels the first other pixel with depth is not nearer than it
// (the table or the floor beyond it, not a thing in front hiding its foot). A handle floats in
// view; a short object behind a box shows its top only, above the box's edge.
bool ObjectExtractor::seen_under(const OrganizedCloud& cloud, std::size_t c) {
  constexpr int kBelow_px = 6;        // at 640 wide: how far below a column's lowest pixel to look
  constexpr float kNearer_m = 0.01f;  // a pixel this much nearer than the fragment's hides its foot
  const int W = cloud.width, H = cloud.height;
  const ImageBox& box = image_boxes_[c];
  const int columns = box.u1 - box.u0 + 1, reach = std::max(2, kBelow_px * W / 640);
  detail::reserve_with_headroom(column_low_, std::size_t(W));
  column_low_.assign(std::size_t(columns), -1);
  for (int i : clusters_[c]) column_low_[std::size_t(i % W - box.u0)] = i;  // row order: the last is the lowest
  int hidden = 0, seen = 0;
  for (const int i : column_low_) {
    if (i < 0) continue;
    for (int j = i + W, step = 1; step <= reach && j < W * H; j += W, ++step) {
      if (!cloud.valid(j) || cluster_of_[std::size_t(j)] == int(c)) continue;
      ++(cloud.depth_m[std::size_t(j)] < cloud.depth_m[std::size_t(i)] - kNearer_m ? hidden : seen);
      break;
    }
  }
  return seen > hidden;
}

// Cluster `from` joins cluster `into` (row order kept) and is left empty, for compact_clusters().
void ObjectExtractor::absorb(std::size_t into, std::size_t from) {
  std::vector<int>& target = clusters_[into];
  std::vector<int>& source = clusters_[from];
  // Both are in row order: one merge pass (a sort of the large one took 3 % of a crowded frame).
  detail::reserve_with_headroom(merged_, target.size() + source.size());
  merged_.resize(target.size() + source.size());
  std::merge(target.begin(), target.end(), source.begin(), source.end(), merged_.begin());
  detail::reserve_with_headroom(target, merged_.size());
  target.assign(merged_.begin(), merged_.end());
  source.clear();
  cluster_base_m_[into] = std::min(cluster_base_m_[into], cluster_base_m_[from]);  // a piece on the table holds it
}

// The merged (now empty) clusters move behind the others, in order, buffers kept.
void ObjectExtractor::compact_clusters() {
  std::size_t kept = 0;
  for (std::size_t c = 0; c < std::size_t(num_clusters_); ++c)
    if (!clusters_[c].empty()) cluster_base_m_[kept] = cluster_base_m_[c], clusters_[kept++].swap(clusters_[c]);
  num_clusters_ = int(kept);
  cluster_base_m_.resize(kept);
}

// A new cluster after this frame's others (a spare's buffers), empty, standing base_m above the plane.
std::vector<int>& ObjectExtractor::add_cluster(float base_m) {
  if (clusters_.size() <= std::size_t(num_clusters_)) clusters_.emplace_back();
  detail::reserve_with_headroom(cluster_base_m_, cluster_base_m_.size() + 1);
  cluster_base_m_.push_back(base_m);
  std::vector<int>& cluster = clusters_[std::size_t(num_clusters_++)];
  cluster.clear();
  return cluster;
}

namespace {
constexpr std::size_t kQuantileSample = 2000;  // points a cluster's height quantiles are taken from, at most
}  // namespace

// The q-quantile of a cluster's heights above the plane, from an even sample of its points.
float ObjectExtractor::sampled_height_quantile(const std::vector<int>& cluster, const std::vector<float>& height,
                                               double q) {
  if (cluster.empty()) return 0.0f;
  const std::size_t stride = std::max<std::size_t>(1, (cluster.size() + kQuantileSample - 1) / kQuantileSample);
  scratch_.clear();
  detail::reserve_with_headroom(scratch_, kQuantileSample);
  for (std::size_t k = 0; k < cluster.size(); k += stride) scratch_.push_back(height[std::size_t(cluster[k])]);
  const std::size_t at = std::min(scratch_.size() - 1, std::size_t(q * double(scratch_.size())));
  std::nth_element(scratch_.begin(), scratch_.begin() + std::ptrdiff_t(at), scratch_.end());
  return scratch_[at];
}

// An object in front of another, or lying across it, hides the other's middle: the hidden one
// comes out as two clusters of one height left and right of it, both touching it in the image.
// They are one object again when the one between rests on them (held above the table at their
// top), or when both show a flat top and the same cross-section across the line joining them (a
// box seen on both sides of what stands in front of it; a cup's rim is no flat top).
void ObjectExtractor::merge_bridged_pieces(const OrganizedCloud& cloud, const std::vector<float>& height,
                                           double focal_px) {
  if (num_clusters_ < 3 || num_clusters_ > kMaxClustersPaired) return;
  const double inv_f2 = 1.0 / (focal_px * focal_px);
  constexpr float kMinBase_m = 0.02f;             // an object resting on others is held this high at least...
  constexpr float kRestTolerance_m = 0.015f;      // ...with its lowest points this close to their tops
  constexpr float kSameTop_m = 0.006f;            // the pieces' tops are this close
  constexpr int kTouch = 3;                       // pixels between touching clusters, at most...
  constexpr int kMaxShadow = 60;                  // ...or this many pixels without depth along a row
  constexpr double kMinFlatTop_m2 = 0.03 * 0.03;  // pieces of one box show this much of its flat top each...
  constexpr double kCrossSection_m = 0.015;       // ...and their sides across the line joining them agree this well
  const int W = cloud.width, H = cloud.height;
  const std::size_t num_clusters = std::size_t(num_clusters_);
  rim_tops_.resize(clusters_.size());
  bases_.resize(clusters_.size());
  pieces_.resize(clusters_.size());
  for (std::size_t c = 0; c < num_clusters; ++c)
    rim_tops_[c] = sampled_height_quantile(clusters_[c], height, kTopQuantile);
  // Nothing to do unless two clusters have one height (most frames).
  scratch_.assign(rim_tops_.begin(), rim_tops_.begin() + std::ptrdiff_t(num_clusters));
  std::sort(scratch_.begin(), scratch_.end());
  bool same_tops = false;
  for (std::size_t k = 1; k < num_clusters; ++k) same_tops = same_tops || scratch_[k] - scratch_[k - 1] <= kSameTop_m;
  if (!same_tops) return;
  for (std::size_t c = 0; c < num_clusters; ++c) {
    bases_[c] = sampled_height_quantile(clusters_[c], height, kBaseQuantile);
    pieces_[c].valid = false;
  }
  // A piece's centre on the ground plane and the visible area of its flat top (points within
  // kSameTop_m of its top: a box's top face, only a thin ring for a cup's rim).
  const auto describe_piece = [&](std::size_t c) -> const Piece& {
    Piece& f = pieces_[c];
    if (f.valid) return f;
    Vec2d sum = Vec2d::Zero();
    Vec3d top_sum = Vec3d::Zero();
    int top_points = 0;
    f.flat_top_area = 0;
    for (int i : clusters_[c]) {
      const Vec3d p = cloud.points[std::size_t(i)].cast<double>();
      sum += p.head<2>();
      if (height[std::size_t(i)] >= rim_tops_[c] - kSameTop_m) {
        f.flat_top_area += double(cloud.depth_m[std::size_t(i)]) * cloud.depth_m[std::size_t(i)] * inv_f2;
        top_sum += p;
        ++top_points;
      }
    }
    f.centre = sum / double(clusters_[c].size());
    f.top_centre = top_points > 0 ? Vec3d(top_sum / top_points) : Vec3d(f.centre.x(), f.centre.y(), 0);
    f.valid = true;
    return f;
  };
  // A cluster's extent on the ground plane along `direction`, from `origin`.
  const auto interval = [&](std::size_t c, const Vec2d& origin, const Vec2d& direction) {
    double lo = 1e300, hi = -1e300;
    for (int i : clusters_[c]) {
      const double t = (cloud.points[std::size_t(i)].head<2>().cast<double>() - origin).dot(direction);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    return std::pair{lo, hi};
  };
  // Two flat-topped pieces with the same cross-section across the line joining them.
  const auto one_cross_section = [&](std::size_t a, std::size_t b) {
    const Piece &pa = describe_piece(a), &pb = describe_piece(b);
    if (pa.flat_top_area < kMinFlatTop_m2 || pb.flat_top_area < kMinFlatTop_m2) return false;
    const Vec2d along = pb.centre - pa.centre;
    if (along.norm() < 1e-6) return false;
    const Vec2d across = Vec2d(-along.y(), along.x()).normalized();
    const auto [lo_a, hi_a] = interval(a, pa.centre, across);
    const auto [lo_b, hi_b] = interval(b, pa.centre, across);
    return std::abs(lo_a - lo_b) <= kCrossSection_m && std::abs(hi_a - hi_b) <= kCrossSection_m;
  };
  // Whether what `u` can hide spans the gap between pieces `a` and `b` along the line joining them:
  // at most twice its own length there (the hidden part lies farther from the camera than it)
  // and 2 cm. Two objects of one height far apart are not pieces of one, whatever stands between.
  // And it does hide the middle between their tops from the camera: a point of it lies on the
  // line of sight to there (within kSightPx pixels), nearer, and none beyond (the camera would
  // see it through the gap).
  const auto hides_the_gap = [&](std::size_t u, std::size_t a, std::size_t b) {
    constexpr double kGapSlack_m = 0.02;
    constexpr double kSightPx = 6.0;
    const Piece &pa = describe_piece(a), &pb = describe_piece(b);
    const Vec2d along = pb.centre - pa.centre;
    if (along.norm() < 1e-6) return true;
    const Vec2d direction = along.normalized();
    const auto [lo_u, hi_u] = interval(u, pa.centre, direction);
    const double gap = interval(b, pa.centre, direction).first - interval(a, pa.centre, direction).second;
    if (gap > 2 * (hi_u - lo_u) + kGapSlack_m) return false;
    const Vec3d sight = (pa.top_centre + pb.top_centre) / 2 - cloud.viewpoint;
    const double range = sight.norm(), max_sine = kSightPx / focal_px;
    const Vec3d ray = sight / range;
    bool nearer = false;
    for (int i : clusters_[u]) {
      const Vec3d to = cloud.points[std::size_t(i)].cast<double>() - cloud.viewpoint;
      const double ahead = to.dot(ray);
      if (ahead <= 0 || (to - ahead * ray).squaredNorm() > max_sine * max_sine * to.squaredNorm()) continue;
      if (ahead > range) return false;
      nearer = true;
    }
    return nearer;
  };
  mark_clusters(cloud, true);
  bool merged = false;
  detail::reserve_with_headroom(touching_, num_clusters);  // all the others, at most
  for (std::size_t u = 0; u < num_clusters; ++u) {
    if (clusters_[u].empty()) continue;
    // The clusters touching it in the image.
    touching_.clear();
    const detail::IntLanes own_lanes = detail::IntLanes{} + int(u), none_lanes = detail::IntLanes{} - 1;
    detail::RowCursor pixel(W);  // the cluster is in row order
    for (int i : clusters_[u]) {
      pixel.move_to(i);
      const int v = pixel.v(), x = pixel.u();
      const auto own = [&](int j) { return cluster_of_[std::size_t(j)] == int(u); };
      if (x > 0 && v > 0 && x + 1 < W && v + 1 < H && own(i - 1) && own(i + 1) && own(i - W) && own(i + W))
        continue;  // inside: only its border pixels can touch another
      const auto touch = [&](int j) {
        const int other = cluster_of_[std::size_t(j)];
        if (other >= 0 && std::size_t(other) != u &&
            std::find(touching_.begin(), touching_.end(), other) == touching_.end())
          touching_.push_back(other);
      };
      // Away from the image's sides a window row is two sets of four lanes (overlapping in the
      // middle), and a row holding only this cluster and pixels of none is passed over.
      static_assert(kTouch == 3, "a window row is read as columns -3..0 and 0..3");
      const bool lanes_fit = x >= kTouch && x + kTouch < W;
      for (int dv = std::max(-kTouch, -v); dv <= kTouch && v + dv < H; ++dv) {
        if (lanes_fit) {
          const int* row = cluster_of_.data() + std::ptrdiff_t(i + dv * W - kTouch);
          const detail::IntLanes left = detail::load_lanes<detail::IntLanes>(row),
                                 right = detail::load_lanes<detail::IntLanes>(row + kTouch);
          if (!detail::lane_bits(((left != own_lanes) & (left != none_lanes)) |
                                 ((right != own_lanes) & (right != none_lanes))))
            continue;
        }
        for (int du = std::max(-kTouch, -x); du <= kTouch && x + du < W; ++du) touch(i + dv * W + du);
      }
      // Across the shadow an occluder casts beside it (no depth, along the rows: the sensor's
      // baseline), to the first pixel with depth.
      for (const int step : {-1, 1}) {
        int at = x + step, skipped = 0;
        while (at >= 0 && at < W && skipped < kMaxShadow && !cloud.valid(v * W + at)) at += step, ++skipped;
        if (skipped > 0 && at >= 0 && at < W) touch(v * W + at);
      }
    }
    if (touching_.size() < 2 || touching_.size() > 8) continue;  // more: clutter or noise, not one thing hiding another
    const bool held = bases_[u] >= kMinBase_m;
    for (std::size_t p = 0; p < touching_.size(); ++p)
      for (std::size_t q = p + 1; q < touching_.size(); ++q) {
        const std::size_t a = std::size_t(touching_[p]), b = std::size_t(touching_[q]);
        if (clusters_[a].empty() || clusters_[b].empty() || a == b) continue;
        if (std::abs(rim_tops_[a] - rim_tops_[b]) > kSameTop_m) continue;
        const bool rests = held && std::abs(rim_tops_[a] - bases_[u]) <= kRestTolerance_m;
        if (!rests && !one_cross_section(a, b)) continue;
        if (!hides_the_gap(u, a, b)) continue;
        for (int i : clusters_[b]) cluster_of_[std::size_t(i)] = int(a);
        absorb(a, b);
        pieces_[a].valid = false;
        touching_[q] = int(a);  // later pairs see the merged cluster
        merged = true;
      }
  }
  mark_clusters(cloud, false);
  if (merged) compact_clusters();
}

// A bowl, cup or pot seen from above shows its near wall and, over the rim, its far inner wall.
// The two meet only along the thin rim at the sides, which the sensor rarely resolves, so they
// come out as two clusters of the same height. They are one object when their rims (the points
// near each one's top) close into one ring: the joint rim surrounds a lower interior (rim points
// all round its centre, hardly any near it), and the two rims come close at its sides.
// Two boxes of the same height side by side have flat tops: their "rim" is full, and they stay.
void ObjectExtractor::merge_container_pieces(const OrganizedCloud& cloud, const std::vector<float>& height,
                                             double focal_px) {
  if (num_clusters_ < 2 || num_clusters_ > kMaxClustersPaired) return;
  constexpr double kMinTop_m = 0.03;            // lower things are no containers
  constexpr double kRimBand = 0.15;             // the rim: points within this share of the top below it...
  constexpr double kMinRimBand_m = 0.01;        // ...and at least this
  constexpr double kTopTolerance = 0.06;        // pieces' tops differ by at most this share of the top...
  constexpr double kMinTopTolerance_m = 0.006;  // ...or this
  constexpr double kRimGap_m = 0.03;            // the two rims come this close, or within...
  constexpr float kRimGapPerRadius = 0.75f;     // ...this share of the ring's radius (the rim's sides are often lost)
  constexpr float kRimGapPixels = 6.0f;         // ...or this many pixel footprints (at a low resolution the
                                                // rim's sides, seen edge-on, are a pixel wide or lost)
  constexpr float kMinRadius_m = 0.015f;
  constexpr std::size_t kRimSample = 256;       // rim points compared per piece, at most
  constexpr int kSectors = 8, kMinSectors = 7;  // directions around the centre the joint rim covers
  const std::size_t num_clusters = std::size_t(num_clusters_);
  // Each cluster's top and a sample of its rim points (x, y, z).
  // Buffers for every cluster slot (clusters_ keeps spares), each large enough for two pieces'
  // rims: frame after frame nothing is allocated.
  rim_tops_.resize(clusters_.size());
  rim_depths_.resize(clusters_.size());
  if (rim_points_.size() < clusters_.size()) rim_points_.resize(clusters_.size());
  for (std::vector<Vec3f>& rim : rim_points_) detail::reserve_with_headroom(rim, 2 * kRimSample);
  detail::reserve_with_headroom(scratch_, std::max(kQuantileSample, 2 * kRimSample));
  for (std::size_t c = 0; c < num_clusters; ++c) {
    const std::vector<int>& cluster = clusters_[c];
    const float top_h = sampled_height_quantile(cluster, height, kTopQuantile);  // as describe() measures the top
    rim_tops_[c] = top_h;
    std::vector<Vec3f>& rim = rim_points_[c];
    rim.clear();
    if (top_h < kMinTop_m) continue;
    const float rim_low = top_h - float(std::max(kMinRimBand_m, kRimBand * top_h));
    std::size_t count = 0;
    for (int i : cluster) count += height[i] >= rim_low && height[i] <= top_h;
    const std::size_t stride = std::max<std::size_t>(1, (count + kRimSample - 1) / kRimSample);
    std::size_t k = 0;
    float depth_sum = 0.0f;
    for (int i : cluster)
      if (height[i] >= rim_low && height[i] <= top_h && k++ % stride == 0) {
        rim.push_back(cloud.points[i]);
        depth_sum += cloud.depth_m[i];
      }
    rim_depths_[c] = depth_sum / float(std::max<std::size_t>(1, rim.size()));
  }
  const float inv_focal = float(1.0 / focal_px);
  const auto rims_meet = [&](std::size_t a, std::size_t b, float gap) {
    const float gap2 = gap * gap;
    for (const Vec3f& p : rim_points_[a])
      for (const Vec3f& q : rim_points_[b])
        if ((p - q).squaredNorm() <= gap2) return true;
    return false;
  };
  // The joint rim on the ground plane: its median radius when it is a ring around a lower and
  // empty interior, else 0.
  const auto ring_radius = [&](std::size_t a, std::size_t b) {
    Vec2f centre = Vec2f::Zero();
    const std::size_t n = rim_points_[a].size() + rim_points_[b].size();
    for (std::size_t c : {a, b})
      for (const Vec3f& p : rim_points_[c]) centre += p.head<2>();
    centre /= float(n);
    scratch_.clear();
    detail::reserve_with_headroom(scratch_, n);
    int sectors = 0;
    for (std::size_t c : {a, b})
      for (const Vec3f& p : rim_points_[c]) {
        const Vec2f d = p.head<2>() - centre;
        scratch_.push_back(d.norm());
        const int sector =
            std::clamp(int((std::atan2(d.y(), d.x()) + float(kPi)) / float(2 * kPi) * kSectors), 0, kSectors - 1);
        sectors |= 1 << sector;
      }
    std::nth_element(scratch_.begin(), scratch_.begin() + std::ptrdiff_t(n / 2), scratch_.end());
    const float radius = scratch_[n / 2];
    std::size_t inner = 0;
    for (float d : scratch_) inner += d < 0.5f * radius;
    // At most 2.5 % of the rim inside half its radius, and nothing else rising inside it (two flat
    // things on both sides of a cup are no bowl). Two boxes of one height side by side have their
    // whole tops in the "rim": a few of those points lie near the joint centre (3.7-4.5 % in the
    // crowded frames that merged such boxes; the bowls' pieces merged have none, or 1.9 %).
    if (__builtin_popcount(unsigned(sectors)) < kMinSectors || radius < kMinRadius_m || inner * 40 > n) return 0.0f;
    for (std::size_t c = 0; c < num_clusters; ++c) {
      if (c == a || c == b || clusters_[c].empty()) continue;
      for (const Vec3f& p : rim_points_[c])
        if ((p.head<2>() - centre).norm() < 0.5f * radius) return 0.0f;
    }
    return radius;
  };
  bool merged = false;
  for (std::size_t a = 0; a < num_clusters; ++a)
    for (std::size_t b = a + 1; b < num_clusters && !clusters_[a].empty(); ++b) {
      if (clusters_[b].empty() || rim_points_[a].empty() || rim_points_[b].empty()) continue;
      const float top = std::max(rim_tops_[a], rim_tops_[b]);
      if (std::abs(rim_tops_[a] - rim_tops_[b]) > std::max(kMinTopTolerance_m, kTopTolerance * top)) continue;
      const float radius = ring_radius(a, b);
      const float pixel_m = std::max(rim_depths_[a], rim_depths_[b]) * inv_focal;
      if (!(radius > 0) ||
          !rims_meet(a, b, std::max({float(kRimGap_m), kRimGapPerRadius * radius, kRimGapPixels * pixel_m})))
        continue;
      absorb(a, b);
      detail::reserve_with_headroom(rim_points_[a], rim_points_[a].size() + rim_points_[b].size());
      rim_points_[a].insert(rim_points_[a].end(), rim_points_[b].begin(), rim_points_[b].end());
      merged = true;
    }
  if (merged) compact_clusters();
}

// Stacked objects (a box on a box, a pot on a tin) touch and come out as one cluster. The lower
// one shows a flat top (a plateau) whose edge drops away somewhere; the upper one rises from
// inside it by at least min_stack_step_m, and where its walls come down they meet that flat top
// (a concave step), not a face going on down (two boxes side by side, or one object's own
// step). Each such upper part becomes its own cluster, and is examined in turn (a stack of three).
void ObjectExtractor::split_stacked(const OrganizedCloud& cloud, const std::vector<float>& height, double focal_px) {
  const std::size_t n = std::size_t(cloud.size());
  if (index_in_cluster_.size() != n) index_in_cluster_.assign(n, -1);
  std::size_t largest = 0;
  for (int c = 0; c < num_clusters_; ++c) largest = std::max(largest, clusters_[std::size_t(c)].size());
  for (std::vector<int>* buffer : {&plateau_of_, &flat_, &queue_, &walls_})
    detail::reserve_with_headroom(*buffer, largest);
  detail::reserve_with_headroom(state_, largest);
  detail::reserve_with_headroom(plateaus_, largest / 8);  // a flat top has a few points at least
  detail::reserve_with_headroom(plateau_rank_, largest / 8);
  const double inv_f2 = 1.0 / (focal_px * focal_px);
  for (std::size_t c = 0; c < std::size_t(num_clusters_); ++c) split_stacked(cloud, height, inv_f2, c);
}

// An upper object the clustering kept apart from the one it stands on (at a low resolution the
// crease between them is often lost; split_stacked finds tops inside one cluster only). Its lowest
// points lie at the height of the other one's top, touch it in the image, and stand within its
// footprint: it takes that top as its base. (One standing behind the other, its foot hidden by it,
// shows its lowest points lower: the line of sight falls behind the top's edge. Touching it, the
// two cannot be told apart from one view.)
void ObjectExtractor::stand_on_neighbours(const OrganizedCloud& cloud, const std::vector<float>& height) {
  constexpr float kMinBase_m = 0.02f;        // a base lower than this is the plane's (split_stacked's least top)
  constexpr double kLowQuantile = 0.02;      // an object's lowest points, past stray ones
  constexpr double kOtherTopQuantile = 0.9;  // the other one's top, past its front face and its flying pixels
  constexpr float kFoot_m = 0.015f;          // its foot: its points this far above its lowest
  constexpr float kSameHeight_m = 0.01f;     // the foot and the top under it differ by less than this...
  constexpr float kNoiseSigmas = 3.0f;       // ...or this many sigmas of the depth noise there
  constexpr int kTouch_px = 2;               // a foot pixel this near the other one's pixels touches it
  constexpr double kMinShare = 0.5;          // of the foot pixels touching it, and of those within its footprint
  constexpr double kFootprintMargin_m = 0.01;
  constexpr std::size_t kHullSample = 256;  // points of the other one its footprint's hull is taken from, at most
  constexpr std::size_t kLowSample = 64;    // points of one looked at first for a foot on the plane
  const std::size_t n = std::size_t(num_clusters_);
  const float step = float(params_.min_stack_step_m), min_base = std::max(kMinBase_m, step);
  const int W = cloud.width, H = cloud.height;
  // The clusters standing clear of the plane, with their lowest heights (most stand on it: a few
  // of an even sample of their points tell, before a quantile is taken).
  raised_.clear();
  for (std::size_t c = 0; c < n; ++c) {
    const std::vector<int>& cluster = clusters_[c];
    if (cluster_base_m_[c] > 0 || cluster.empty()) continue;
    const std::size_t stride = std::max<std::size_t>(1, cluster.size() / kLowSample);
    int low_ones = 0;
    for (std::size_t k = 0; k < cluster.size() && low_ones < 2; k += stride)
      low_ones += height[std::size_t(cluster[k])] < min_base;
    const float low = low_ones < 2 ? sampled_height_quantile(cluster, height, kLowQuantile) : 0.0f;
    if (low >= min_base) raised_.emplace_back(int(c), low);
  }
  if (raised_.empty() || n < 2) return;
  mark_clusters(cloud, true);
  for (const auto& [a, low] : raised_) {
    const std::vector<int>& upper = clusters_[std::size_t(a)];
    // Its foot's pixels: the depth noise there, and which clusters each one touches.
    float noise = 0;
    int foot = 0;
    detail::reserve_with_headroom(touches_, n);
    touches_.assign(n, 0);
    for (int i : upper) {
      if (height[std::size_t(i)] > low + kFoot_m) continue;
      noise += depth_noise_m(cloud.depth_m[std::size_t(i)]), ++foot;
      // Along its row and its column: the crease to a top under it runs along one of them.
      const int v = i / W, u = i - v * W;
      std::uint64_t seen = 0;  // the clusters already counted for this pixel (by index mod 64)
      for (int d = -kTouch_px; d <= kTouch_px; ++d)
        for (const auto& [x, y] : {std::pair{u + d, v}, std::pair{u, v + d}}) {
          if (d == 0 || x < 0 || y < 0 || x >= W || y >= H) continue;
          const int b = cluster_of_[std::size_t(y) * W + x];
          if (b < 0 || b == a || (seen >> (b & 63) & 1)) continue;
          seen |= std::uint64_t(1) << (b & 63);
          ++touches_[std::size_t(b)];
        }
    }
    if (foot == 0) continue;  // (its lowest point is one of its points: never)
    const float same_height = std::max(kSameHeight_m, kNoiseSigmas * noise / float(foot));
    const float upper_top = sampled_height_quantile(upper, height, kOtherTopQuantile);
    for (std::size_t b = 0; b < n; ++b) {
      if (double(touches_[b]) < kMinShare * foot) continue;
      const float top = sampled_height_quantile(clusters_[b], height, kOtherTopQuantile);
      if (top < kMinBase_m || upper_top < top + step || std::abs(top - low) > same_height) continue;
      // Its foot within the other one's footprint: the hull of (an even sample of) its points.
      const std::vector<int>& lower = clusters_[b];
      const std::size_t stride = std::max<std::size_t>(1, (lower.size() + kHullSample - 1) / kHullSample);
      hull_points_.clear();
      detail::reserve_with_headroom(hull_points_, kHullSample);
      for (std::size_t k = 0; k < lower.size(); k += stride)
        hull_points_.push_back(cloud.points[std::size_t(lower[k])].head<2>().cast<double>());
      convex_hull(hull_points_, hull_);
      lower_top_region_.assign(hull_, -kFootprintMargin_m);  // grown by the margin
      int within = 0;
      for (int i : upper)
        within += height[std::size_t(i)] <= low + kFoot_m &&
                  lower_top_region_.contains(cloud.points[std::size_t(i)].head<2>().cast<double>());
      if (double(within) < kMinShare * foot) continue;
      cluster_base_m_[std::size_t(a)] = top;
      break;
    }
  }
  mark_clusters(cloud, false);
}

// The cheap test before split_stacked's work, one pass over the cluster: a flat top of `min_area`
// needs that much visible surface within one centimetre of height, at least `min_height` high
// and `step` below the cluster's top. Most single objects (a box's top is its highest part, a
// cup has only a thin rim) fail it.
bool ObjectExtractor::may_hold_a_stack(const OrganizedCloud& cloud, const std::vector<int>& cluster,
                                       const std::vector<float>& height, double inv_f2, float min_height,
                                       double min_area, float step) {
  constexpr float kBin_m = 0.005f;
  constexpr int kBins = 256;
  std::array<double, kBins> area{};
  float top = -1e30f;
  for (int i : cluster) {
    const float h = height[std::size_t(i)];
    top = std::max(top, h);
    const int bin = int((h - min_height) / kBin_m);
    if (bin >= 0 && bin < kBins)
      area[std::size_t(bin)] += double(cloud.depth_m[std::size_t(i)]) * cloud.depth_m[std::size_t(i)];
  }
  for (int b = 0; b + 1 < kBins; ++b) {
    if (min_height + float(b) * kBin_m + step > top) break;
    if ((area[std::size_t(b)] + area[std::size_t(b + 1)]) * inv_f2 >= min_area) return true;
  }
  return false;
}

namespace {
// Whether the cluster points `flat` (indices into `cluster`) for which on_top holds are level: the
// least-squares plane through them (x, y and height, about their mean) slopes by at most
// max_slope. Points on a line (no plane) are taken as level.
template <class OnTop>
bool level(const OrganizedCloud& cloud, const std::vector<float>& height, const std::vector<int>& cluster,
           const std::vector<int>& flat, const OnTop& on_top, float max_slope) {
  const auto point = [&](int k) {
    const int i = cluster[std::size_t(k)];
    const Vec3f& p = cloud.points[std::size_t(i)];
    return Eigen::Vector3d(p.x(), p.y(), height[std::size_t(i)]);
  };
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const int k : flat)
    if (on_top(k)) sum += point(k), ++n;
  if (n < 3) return true;
  const Eigen::Vector3d mean = sum / n;
  Eigen::Matrix2d xx = Eigen::Matrix2d::Zero();
  Eigen::Vector2d xh = Eigen::Vector2d::Zero();
  for (const int k : flat)
    if (on_top(k)) {
      const Eigen::Vector3d d = point(k) - mean;
      xx += d.head<2>() * d.head<2>().transpose();
      xh += d.head<2>() * d.z();
    }
  if (xx.determinant() <= 1e-12 * xx.trace() * xx.trace()) return true;
  return (xx.inverse() * xh).squaredNorm() <= double(max_slope) * max_slope;
}
}  // namespace

bool ObjectExtractor::split_stacked(const OrganizedCloud& cloud, const std::vector<float>& height, double inv_f2,
                                    std::size_t c) {
  constexpr float kMinPlateauHeight_m = 0.02f;  // a supporting top is at least this high
  // A supporting top is partly covered by what stands on it: 3 x 3 cm visible, in 9 pixels at
  // least (fewer are noise; a container's inner bottom is as flat, and is told apart below: it
  // lies under the footprint of the walls round it). A lower box behind a taller one it touches
  // may show only a strip of its top (2 x 2 cm): enough for the taller one to be found standing
  // beside it, whose walls go on down past it, not on it (smaller flat specks on real objects'
  // faces made false stacks).
  constexpr double kMinPlateauArea_m2 = 0.03 * 0.03;
  constexpr double kMinBesideTopArea_m2 = 0.02 * 0.02;
  constexpr int kMinPlateauPixels = 9;
  constexpr int kMinPiecePixels = 6;  // of each piece of it
  constexpr double kMinUpperArea_m2 = 0.03 * 0.03;
  constexpr float kFlatSlope = 0.36f;       // tan 20 degrees: a flat top's height changes less than this per metre
  constexpr float kPlateauStep_m = 0.005f;  // neighbours on one flat top differ by less than this
  constexpr float kDrop_m = 0.015f;         // a top's edge drops by this, three or six pixels out
  constexpr double kMinDropShare = 0.05;    // of its edge pixels
  constexpr float kWallAbove_m = 0.004f;    // the upper object's walls reach down to this above the top
  constexpr double kMinSupportShare = 0.4;  // of the upper part's lower rim touching the top
  constexpr int kD = 2;                     // pixels apart for the flatness test
  constexpr int kNear = 4;                  // a wall's foot this many pixels from a top stands on it
  constexpr int kMaxTopsExamined = 4;       // flat tops tried per cluster (each costs a pass over it)
  constexpr double kMinWallArea_m2 = 0.02 * 0.02;  // of a wall going on down below the top, beside it
  constexpr double kMaxShareUnderBeside = 0.1;     // of the top under a part standing beside it, at most
  constexpr double kMaxShareUnderInterior = 0.5;   // of the top under the walls round a container's bottom, over
  // A flat point's neighbours kD pixels out may differ by this many sigmas of two pixels' depth noise
  // more than kFlatSlope allows (a box's top strip 1 m away has 2.3 mm of noise, a slope's worth
  // over the 8 mm between them); the top they make is then held to kFlatSlope by its fitted plane.
  constexpr float kFlatNoiseSigmas = 1.0f;
  // The cluster is worked on out of clusters_, which may grow (and move) with the parts split off.
  std::vector<int>& cluster = stack_work_;
  cluster.swap(clusters_[c]);
  const int m = int(cluster.size());
  const float step = float(params_.min_stack_step_m);
  if (m < 50 || !may_hold_a_stack(cloud, cluster, height, inv_f2, kMinPlateauHeight_m, kMinBesideTopArea_m2, step)) {
    cluster.swap(clusters_[c]);
    return false;
  }
  float top = -1e30f;
  for (int i : cluster) top = std::max(top, height[i]);
  const int W = cloud.width, H = cloud.height;
  for (int k = 0; k < m; ++k) index_in_cluster_[std::size_t(cluster[std::size_t(k)])] = k;
  const auto index = [&](int pixel) { return index_in_cluster_[std::size_t(pixel)]; };
  // Flat points: the height changes little across kD pixels both ways (all in the cluster). Where
  // the sensor's noise (one pixel's) exceeds a flat top's steps, beyond about 1.8 m, noise alone
  // makes flat specks: no flat points there.
  plateau_of_.assign(std::size_t(m), -1);
  float noise2 = 0;  // the point's allowance: (kFlatNoiseSigmas sigma of a difference of two)^2
  const auto slope_ok = [&](int a, int b) {
    const Vec3f& pa = cloud.points[std::size_t(a)];
    const Vec3f& pb = cloud.points[std::size_t(b)];
    const float dh = height[a] - height[b];
    return dh * dh <= kFlatSlope * kFlatSlope * (pa.head<2>() - pb.head<2>()).squaredNorm() + noise2;
  };
  // The neighbour kD pixels away in a direction, or (a hole there: the sensor drops single
  // pixels) the next one out or in; -1 without one in the cluster.
  const auto apart = [&](int u, int v, int du, int dv) {
    for (const int d : {kD, kD + 1, kD - 1}) {
      const int uo = u + d * du, vo = v + d * dv;
      if (uo >= 0 && uo < W && vo >= 0 && vo < H && index(vo * W + uo) >= 0) return vo * W + uo;
    }
    return -1;
  };
  // The flat points are listed (ascending): the passes below visit only them.
  flat_.clear();
  detail::RowCursor pixel(W);  // the cluster is in row order
  for (int k = 0; k < m; ++k) {
    const int i = cluster[std::size_t(k)];
    pixel.move_to(i);
    const int u = pixel.u(), v = pixel.v();
    const float z = cloud.depth_m[std::size_t(i)];
    if (height[i] < kMinPlateauHeight_m || 3 * smoothed_depth_noise_m(z) > kPlateauStep_m) continue;
    noise2 = 2 * kFlatNoiseSigmas * kFlatNoiseSigmas * depth_noise_m(z) * depth_noise_m(z);
    // Up and down first: most of an object's points are on its walls, which fail there.
    const int up = apart(u, v, 0, -1), down = up < 0 ? -1 : apart(u, v, 0, 1);
    if (down < 0 || !slope_ok(up, down)) continue;
    const int l = apart(u, v, -1, 0), r = l < 0 ? -1 : apart(u, v, 1, 0);
    if (r >= 0 && slope_ok(l, r)) plateau_of_[std::size_t(k)] = k, flat_.push_back(k);  // its own root for now
  }
  // Flat tops: flat neighbours of about one height, joined (union by smaller index).
  const auto root = [&](int k) {
    while (plateau_of_[std::size_t(k)] != k)
      k = plateau_of_[std::size_t(k)] = plateau_of_[std::size_t(plateau_of_[std::size_t(k)])];
    return k;
  };
  for (const int k : flat_) {
    const int i = cluster[std::size_t(k)];
    for (const int j : {i + 1, i + W}) {
      if (j >= int(cloud.size())) continue;
      const int kj = index(j);
      if (kj < 0 || plateau_of_[std::size_t(kj)] < 0 || std::abs(height[i] - height[j]) > kPlateauStep_m) continue;
      const int a = root(k), b = root(kj);
      if (a != b) plateau_of_[std::size_t(std::max(a, b))] = std::min(a, b);
    }
  }
  // Each flat point's plateau index, in one pass in ascending order: a parent is always a smaller
  // index (the union above), so it is done before its children. A root takes the next index and
  // keeps it encoded below -1 (-1 is "not flat") until the pass ends; a child takes its parent's.
  plateaus_.clear();
  int num_roots = 0;
  for (const int k : flat_) num_roots += plateau_of_[std::size_t(k)] == k;
  detail::reserve_with_headroom(plateaus_, std::size_t(num_roots));
  detail::reserve_with_headroom(plateau_rank_, std::size_t(num_roots));
  const auto encoded = [](int p) { return -2 - p; };  // its own inverse
  for (const int k : flat_) {
    int& p = plateau_of_[std::size_t(k)];
    if (p == k) {
      plateaus_.push_back(Plateau{k});
      p = encoded(int(plateaus_.size()) - 1);
    } else {
      const int parent = plateau_of_[std::size_t(p)];
      p = parent < -1 ? encoded(parent) : parent;
    }
  }
  for (const int k : flat_) {
    int& p = plateau_of_[std::size_t(k)];
    if (p < -1) p = encoded(p);
    Plateau& plateau = plateaus_[std::size_t(p)];
    const int i = cluster[std::size_t(k)];
    ++plateau.pixels;
    plateau.height_sum += height[i];
    plateau.area += double(cloud.depth_m[i]) * cloud.depth_m[i] * inv_f2;
  }
  // In order of height, each point's plateau its rank (`root`, no longer needed, keeps the index
  // before the sort).
  plateau_rank_.resize(plateaus_.size());
  for (std::size_t p = 0; p < plateaus_.size(); ++p)
    plateaus_[p].root = int(p), plateaus_[p].mean_height_m = plateaus_[p].height_m();
  std::sort(plateaus_.begin(), plateaus_.end(),
            [](const Plateau& a, const Plateau& b) { return a.mean_height_m < b.mean_height_m; });
  for (std::size_t p = 0; p < plateaus_.size(); ++p) plateau_rank_[std::size_t(plateaus_[p].root)] = int(p);
  // Pieces of fewer than kMinPiecePixels are left out: noise makes such specks on any surface.
  for (const int k : flat_) {
    int& p = plateau_of_[std::size_t(k)];
    const int rank = plateau_rank_[std::size_t(p)];
    p = plateaus_[std::size_t(rank)].pixels >= kMinPiecePixels ? rank : -1;
  }
  bool split = false;
  int examined = 0;
  // A top is the plateaus within kPlateauStep_m of the lowest one's height: what stands on a top,
  // its shadow and the sensor's holes cut it into pieces, often thin strips round the upper object.
  for (std::size_t first = 0, end = 0; first < plateaus_.size(); first = end) {
    Plateau top_face;
    for (end = first;
         end < plateaus_.size() && plateaus_[end].mean_height_m <= plateaus_[first].mean_height_m + kPlateauStep_m;
         ++end) {
      if (plateaus_[end].pixels < kMinPiecePixels) continue;
      top_face.pixels += plateaus_[end].pixels;
      top_face.height_sum += plateaus_[end].height_sum;
      top_face.area += plateaus_[end].area;
    }
    if (top_face.pixels == 0) continue;
    const auto on_top = [&](int k) {
      const int p = plateau_of_[std::size_t(k)];
      return p >= int(first) && p < int(end);
    };
    const float h_top = top_face.height_m();
    if (top_face.area < kMinBesideTopArea_m2 || top_face.pixels < kMinPlateauPixels || h_top + step > top) continue;
    // A face leaning 25 degrees may be flat within its points' noise, but it is not level.
    if (!level(cloud, height, cluster, flat_, on_top, kFlatSlope)) continue;
    const bool strip_only = top_face.area < kMinPlateauArea_m2;  // only a part beside it is split off
    if (++examined > kMaxTopsExamined) break;                    // the lowest few: a real stack is three or four high
    // Its edge drops away somewhere (a lower object's top, not a container's inner bottom). Seen
    // at a grazing angle, a box's front face spans few rows per centimetre of height: six pixels.
    // A wall rising on the way (a container's, however thin in the image) is no drop.
    int edge = 0, drops = 0;
    pixel = detail::RowCursor(W);
    for (const int k : flat_) {
      if (!on_top(k)) continue;
      const int i = cluster[std::size_t(k)];
      pixel.move_to(i);
      const int u = pixel.u(), v = pixel.v();
      bool on_edge = false, drop = false;
      for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        if (u + du < 0 || u + du >= W || v + dv < 0 || v + dv >= H) continue;
        const int j = i + dv * W + du, kj = index(j);
        if (kj >= 0 && on_top(kj)) continue;
        on_edge = true;
        for (int out = 1; out <= 6 && !drop; ++out) {
          const int uo = u + out * du, vo = v + out * dv;
          if (uo < 0 || uo >= W || vo < 0 || vo >= H) break;
          const int o = vo * W + uo;
          if (index(o) >= 0 && height[o] > h_top + kDrop_m) break;
          drop = (out == 3 || out == 6) && (index(o) < 0 || height[o] < h_top - kDrop_m);
        }
      }
      edge += on_edge, drops += drop;
    }
    if (edge == 0 || double(drops) < kMinDropShare * edge) continue;
    // The parts rising above it: seeds step above it, grown down their walls to just above it.
    // state_: 0 other, 1 this top, 2 above it (grown), 3 in the upper part being labelled, 4 its
    // walls beside the top (7 tried for them), 5 a part that stays, 6 split off.
    state_.assign(std::size_t(m), 0);
    queue_.clear();
    for (int k = 0; k < m; ++k) {
      const int i = cluster[std::size_t(k)];
      if (on_top(k))
        state_[std::size_t(k)] = 1;
      else if (height[i] >= h_top + step)
        state_[std::size_t(k)] = 2, queue_.push_back(k);
    }
    for (std::size_t q = 0; q < queue_.size(); ++q) {
      const int i = cluster[std::size_t(queue_[q])];
      for (const int j : four_neighbours(i, W, H)) {
        if (j < 0) continue;
        const int kj = index(j);
        if (kj < 0 || state_[std::size_t(kj)] != 0 || height[j] <= h_top + kWallAbove_m) continue;
        state_[std::size_t(kj)] = 2;
        queue_.push_back(kj);
      }
    }
    // Is a point of the top within kNear pixels of pixel j (the crease between a wall and the top
    // it stands on is a few pixels wide: the flatness test fails there)?
    const auto near_top = [&](int j) {
      const int v = j / W, u = j - v * W;
      for (int dv = std::max(-kNear, -v); dv <= kNear && v + dv < H; ++dv)
        for (int du = std::max(-kNear, -u); du <= kNear && u + du < W; ++du) {
          const int kj = index(j + dv * W + du);
          if (kj >= 0 && state_[std::size_t(kj)] == 1) return true;
        }
      return false;
    };
    // Each connected upper part, and how much of its lower rim rests on the top.
    int parts_split = 0;
    for (int seed = 0; seed < m; ++seed) {
      if (state_[std::size_t(seed)] != 2) continue;
      queue_.clear();
      queue_.push_back(seed);
      state_[std::size_t(seed)] = 3;
      int contacts = 0, supported = 0;
      double area = 0;
      for (std::size_t q = 0; q < queue_.size(); ++q) {
        const int i = cluster[std::size_t(queue_[q])];
        area += double(cloud.depth_m[i]) * cloud.depth_m[i] * inv_f2;
        for (const int j : four_neighbours(i, W, H)) {
          if (j < 0) continue;
          const int kj = index(j);
          if (kj < 0) continue;
          const std::uint8_t s = state_[std::size_t(kj)];
          if (s == 2) {
            state_[std::size_t(kj)] = 3;
            queue_.push_back(kj);
          } else if (s < 2) {
            ++contacts;
            supported += s == 1 || near_top(j);
          }
        }
      }
      const bool large = area >= kMinUpperArea_m2 && contacts > 0;
      // Most of the top under the part's footprint: a container's inner bottom with its walls round
      // it (a bowl at a low resolution), no stack.
      const double under = large && supported > 0 ? share_under_footprint(cloud, cluster, m) : -1.0;
      if (under > kMaxShareUnderInterior) {
        for (int k : queue_) state_[std::size_t(k)] = 5;  // stays with the lower object
        continue;
      }
      // A taller object beside the lower one hides hardly any of the top under its footprint, and
      // where its walls show they go on down below the top, to the table. It then takes them.
      bool beside = false;
      if (under >= 0 && under <= kMaxShareUnderBeside) {
        const double below = beside_walls(cloud, height, cluster, m, h_top - kDrop_m, inv_f2);
        beside = below >= kMinWallArea_m2 || double(supported) < kMinSupportShare * contacts;
        for (int k : walls_) state_[std::size_t(k)] = beside && state_[std::size_t(k)] == 4 ? 4 : 0;
      }
      const bool stacked = large && !beside && !strip_only && double(supported) >= kMinSupportShare * contacts;
      if (!stacked && !beside) {
        for (int k : queue_) state_[std::size_t(k)] = 5;  // stays with the lower object
        continue;
      }
      // Split off (state 6) as a new cluster, examined in turn later; beside, with its walls and
      // on the lower one's ground, stacked on the top.
      std::vector<int>& upper = add_cluster(beside ? cluster_base_m_[c] : h_top);
      detail::reserve_with_headroom(upper, std::size_t(m));
      for (int k : queue_) state_[std::size_t(k)] = 6, upper.push_back(cluster[std::size_t(k)]);
      if (beside)
        for (int k : walls_)
          if (state_[std::size_t(k)] == 4) state_[std::size_t(k)] = 6, upper.push_back(cluster[std::size_t(k)]);
      std::sort(upper.begin(), upper.end());
      ++parts_split;
    }
    if (parts_split == 0) continue;
    split = true;
    break;
  }
  // The lower object keeps what is not split off, in row order.
  for (int k = 0; k < m; ++k) index_in_cluster_[std::size_t(cluster[std::size_t(k)])] = -1;
  if (split) {
    std::size_t kept = 0;
    for (int k = 0; k < m; ++k)
      if (state_[std::size_t(k)] != 6) cluster[kept++] = cluster[std::size_t(k)];
    cluster.resize(kept);
  }
  cluster.swap(clusters_[c]);
  return split;
}

// For split_stacked: the share of the top's points (state 1) that the upper part's (state 3, in
// queue_) footprint holds kBesideMargin_m inside, -1 without a footprint or a top. The footprint is
// the convex hull of its points on the ground plane, left in beside_region_. A part standing on the
// top hides what it holds; one beside the top holds hardly any of it; walls round a container's
// inner bottom hold most of it.
double ObjectExtractor::share_under_footprint(const OrganizedCloud& cloud, const std::vector<int>& cluster, int m) {
  constexpr double kBesideMargin_m = 0.003;
  constexpr int kShareStride = 3;  // the share from every third point
  if (!footprint(cloud, cluster, m, 3, beside_region_)) return -1.0;
  int top = 0, under = 0;
  for (int k = 0; k < m; k += kShareStride) {
    if (state_[std::size_t(k)] != 1) continue;
    ++top;
    under += beside_region_.depth(cloud.points[std::size_t(cluster[std::size_t(k)])].head<2>().cast<double>()) >=
             kBesideMargin_m;
  }
  return top > 0 ? double(under) / top : -1.0;
}

// For split_stacked, after share_under_footprint: what the part beside the top (in queue_) takes,
// left in walls_ as state 4 (with those tried and not taken, state 7). That is what adjoins it in the
// image and lies under its footprint or within three standard deviations outside it (3 x 3 mean
// positions and footprints: its walls lie on the footprint's edge), nearer to it than to the
// top's. Returned: the area of those lower than `low` on the edge (within six standard deviations
// inside, as the footprint's hull spreads out by some of the noise): its walls going on down past
// the top. What lies farther in is more likely a lower object's face under an overhanging upper one.
double ObjectExtractor::beside_walls(const OrganizedCloud& cloud, const std::vector<float>& height,
                                     const std::vector<int>& cluster, int m, float low, double inv_f2) {
  const int W = cloud.width, H = cloud.height;
  bool top_footprint = false;  // built when first needed
  double area_below = 0;
  walls_.clear();
  const auto take = [&](int j) {
    const int kj = j >= 0 ? index_in_cluster_[std::size_t(j)] : -1;
    if (kj < 0 || state_[std::size_t(kj)] != 0) return;
    const float z = cloud.depth_m[std::size_t(j)];
    const double sigma = smoothed_depth_noise_m(z);
    const Vec2d p = mean_position(cloud, j);
    const double inside = beside_region_.depth(p);
    walls_.push_back(kj);
    state_[std::size_t(kj)] = 7;  // tried once only
    if (inside < -3.0 * sigma) return;
    if (!top_footprint) footprint(cloud, cluster, m, 1, lower_top_region_);
    top_footprint = true;
    if (inside <= lower_top_region_.depth(p)) return;
    state_[std::size_t(kj)] = 4;
    if (height[std::size_t(j)] < low && inside <= 6.0 * sigma) area_below += double(z) * z * inv_f2;
  };
  for (const int k : queue_)
    for (const int j : four_neighbours(cluster[std::size_t(k)], W, H)) take(j);
  for (std::size_t q = 0; q < walls_.size(); ++q) {
    if (state_[std::size_t(walls_[q])] != 4) continue;
    const int i = cluster[std::size_t(walls_[q])];
    for (const int j : four_neighbours(i, W, H)) take(j);
  }
  return area_below;
}

// The convex hull on the ground plane of the cluster points in `state` on their region's border
// in the image (its corners lie there); false when it is no polygon.
bool ObjectExtractor::footprint(const OrganizedCloud& cloud, const std::vector<int>& cluster, int m, std::uint8_t state,
                                ConvexRegion& region) {
  const int W = cloud.width, H = cloud.height;
  const auto same = [&](int j) {
    const int kj = j >= 0 ? index_in_cluster_[std::size_t(j)] : -1;
    return kj >= 0 && state_[std::size_t(kj)] == state;
  };
  hull_points_.clear();
  for (int k = 0; k < m; ++k) {
    if (state_[std::size_t(k)] != state) continue;
    const int i = cluster[std::size_t(k)];
    const std::array<int, 4> around = four_neighbours(i, W, H);
    if (!std::all_of(around.begin(), around.end(), same)) hull_points_.push_back(mean_position(cloud, i));
  }
  convex_hull(hull_points_, hull_);
  region.assign(hull_, 0.0);
  return hull_.size() >= 3;
}

// A cluster point's position on the ground plane, the mean over the cluster's points among its
// 3 x 3 neighbours: a third of the sensor's noise, so that walls keep to their footprint's edge
// (for split_stacked, while index_in_cluster_ marks the cluster).
Vec2d ObjectExtractor::mean_position(const OrganizedCloud& cloud, int pixel) const {
  const int W = cloud.width, H = cloud.height, v = pixel / W, u = pixel - v * W;
  Vec2d sum = Vec2d::Zero();
  int count = 0;
  for (int dv = std::max(-1, -v); dv <= 1 && v + dv < H; ++dv)
    for (int du = std::max(-1, -u); du <= 1 && u + du < W; ++du) {
      const int j = pixel + dv * W + du;
      if (index_in_cluster_[std::size_t(j)] < 0) continue;
      sum += cloud.points[std::size_t(j)].head<2>().cast<double>();
      ++count;
    }
  return sum / double(count);  // the pixel itself is in the cluster
}

void check_base(const ObjectSegment& object, const std::string& who) {
  if (!(std::isfinite(object.base_m) && object.base_m >= 0.0))
    throw InvalidArgument(who + "object " + std::to_string(object.id) + " has base_m = " +
                          std::to_string(object.base_m) + "; it must be finite and >= 0 (0: on the plane)");
}

void ObjectExtractor::describe(const OrganizedCloud& cloud, const Plane& plane, ObjectSegment& object) {
  describe(cloud, plane, object, scratch_);
}

void ObjectExtractor::describe(const OrganizedCloud& cloud, const Plane& plane, ObjectSegment& object,
                               std::vector<float>& heights) const {
  if (object.pixels.empty()) throw InvalidArgument("object " + std::to_string(object.id) + " has no pixels");
  check_base(object, "");
  for (int i : object.pixels)
    if (i < 0 || i >= cloud.size() || !cloud.valid(i))
      throw InvalidArgument("object " + std::to_string(object.id) + ": pixel " + std::to_string(i) +
                            " is outside the image or has no depth");
  const Vec3d& up = plane.normal;
  Vec3d e1 = Vec3d::UnitX() - up * up.x();
  e1.normalize();
  const Vec3d e2 = up.cross(e1);

  Vec3d sum = Vec3d::Zero();
  for (int i : object.pixels) sum += cloud.points[i].cast<double>();
  const double count = double(object.pixels.size());
  object.centroid = sum / count;

  // Principal axes of the points projected on the plane.
  double cxx = 0, cxy = 0, cyy = 0;
  for (int i : object.pixels) {
    const Vec3d d = cloud.points[i].cast<double>() - object.centroid;
    const double a = d.dot(e1), b = d.dot(e2);
    cxx += a * a, cxy += a * b, cyy += b * b;
  }
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  object.major_axis = std::cos(angle) * e1 + std::sin(angle) * e2;
  object.minor_axis = up.cross(object.major_axis);

  // The top: the highest point after dropping the top 0.5 % (flying pixels at silhouettes), the
  // least of the n / 200 + 1 highest. They are kept in a min-heap: most points fail one comparison
  // with its least.
  const std::size_t highest = object.pixels.size() / 200 + 1;
  const auto greater = std::greater<float>();
  double lo_a = 1e300, hi_a = -1e300, lo_b = 1e300, hi_b = -1e300;
  heights.clear();
  detail::reserve_with_headroom(heights, highest);
  for (int i : object.pixels) {
    const Vec3d d = cloud.points[i].cast<double>() - object.centroid;
    const double a = d.dot(object.major_axis), b = d.dot(object.minor_axis);
    lo_a = std::min(lo_a, a), hi_a = std::max(hi_a, a);
    lo_b = std::min(lo_b, b), hi_b = std::max(hi_b, b);
    const float h = float(plane.signed_distance(cloud.points[i]));
    if (heights.size() < highest) {
      heights.push_back(h);
      std::push_heap(heights.begin(), heights.end(), greater);
    } else if (h > heights.front()) {
      std::pop_heap(heights.begin(), heights.end(), greater);
      heights.back() = h;
      std::push_heap(heights.begin(), heights.end(), greater);
    }
  }
  object.height_m = heights.front();
  // A stacked object's box stands on the top under it, so that it is the object's own box.
  object.base_m = std::max(0.0, std::min(object.base_m, object.height_m));
  object.extent_m = Vec3d(hi_a - lo_a, hi_b - lo_b, object.height_m - object.base_m);

  Vec3d centre_2d = object.centroid + object.major_axis * (lo_a + hi_a) / 2 + object.minor_axis * (lo_b + hi_b) / 2;
  // A ball shows its near half only, so the box of its points sits too close to the camera; the
  // fitted sphere's centre is where the ball is.
  if (const auto ball = fit_resting_sphere(cloud, plane, object)) {
    centre_2d = ball->head<3>();
    object.extent_m.head<2>().setConstant(2 * (*ball)(3));
  }
  const Vec3d foot = centre_2d - plane.signed_distance(centre_2d) * up;
  object.box_pose = Pose::Identity();
  object.box_pose.linear().col(0) = object.major_axis;
  object.box_pose.linear().col(1) = object.minor_axis;
  object.box_pose.linear().col(2) = up;
  object.box_pose.translation() = foot + up * ((object.base_m + object.height_m) / 2);
}

// The sphere through the object's points (algebraic least squares: |p|^2 = 2 c.p + k), when the
// object is one: about as wide as high, the points within a few millimetres of the sphere, and
// the sphere resting on its base (the plane, or the top it stands on). Centre and radius, or nothing.
std::optional<Eigen::Vector4d> ObjectExtractor::fit_resting_sphere(const OrganizedCloud& cloud, const Plane& plane,
                                                                   const ObjectSegment& object) {
  const Vec3d& e = object.extent_m;
  const double width = std::max(e.x(), e.y());
  if (object.pixels.size() < 30 || e.z() < 0.7 * width || e.z() > 1.3 * width || e.y() < 0.6 * e.x())
    return std::nullopt;
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (int i : object.pixels) {
    const Vec3d p = cloud.points[i].cast<double>() - object.centroid;  // centred: well conditioned
    const Eigen::Vector4d row(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    normal += row * row.transpose();
    rhs += row * p.squaredNorm();
  }
  const Eigen::Vector4d x = normal.ldlt().solve(rhs);
  const Vec3d centre = x.head<3>();
  const double r2 = x(3) + centre.squaredNorm();
  if (!(r2 > 0)) return std::nullopt;
  const double radius = std::sqrt(r2);
  double residual2 = 0;
  for (int i : object.pixels) {
    const double d = (cloud.points[i].cast<double>() - object.centroid - centre).norm() - radius;
    residual2 += d * d;
  }
  const double rms = std::sqrt(residual2 / double(object.pixels.size()));
  const Vec3d c = object.centroid + centre;
  const bool resting = std::abs(plane.signed_distance(c) - object.base_m - radius) < 0.25 * radius;
  if (rms > std::max(0.003, 0.08 * radius) || !resting || radius < 0.35 * width || radius > 0.8 * width)
    return std::nullopt;
  Eigen::Vector4d ball;
  ball << c, radius;
  return ball;
}

}  // namespace tablegrasp::perception
