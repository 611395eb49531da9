#pragma once
// The support plane (article section 4.1, steps 3-5): horizontal points in the search space, RANSAC
// for the dominant horizontal plane among them, least-squares refinement, its inliers among all
// points, and the convex hull of the largest connected inlier region.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/thread_pool.hpp"
#include "tablegrasp/perception/plane.hpp"

namespace tablegrasp::perception {

class RegionBoundary;  // support_plane.cpp: pixel tests of the hull's walks

constexpr int kMaxSurfaces = 8;  // support_plane.max_surfaces' limit

struct SupportPlaneParams {
  double max_tilt_deg = 20.0;        // horizontal points: normal within this angle of +z (also the plane's)
  double max_height_m = 1.0;         // search space: ignore points higher than this...
  double min_height_m = 0.2;         // ...and lower (the floor) when the camera pose is known
  double max_distance_m = 3.0;       // ...and farther than this horizontally from the robot
  double inlier_distance_m = 0.012;  // a point within this of the plane is on it
  int max_iterations = 50;           // RANSAC hypotheses
  int score_sample_points = 1500;    // hypotheses are scored on this many horizontal points
  int min_inliers = 60;              // fewer horizontal inliers at 640 x 480: no plane (see below)
  std::uint64_t seed = 0;            // RANSAC random seed
  int max_surfaces = 1;  // report up to this many surfaces (shelf boards, a side table); 1: the article's one

  void visit(ParamVisitor& v);
  void validate() const;
  // min_inliers for an image of `num_pixels`: scaled by its pixel count from 640 x 480 (a surface
  // covers a sixteenth of the pixels at 160 x 120), but not below kMinScaledInliers.
  int min_inliers_for(int num_pixels) const;
  static constexpr int kMinScaledInliers = 12;
};

struct SupportPlane {
  bool found = false;
  std::string reason;       // why not found
  Plane plane;              // base frame, normal up
  double height_m = 0.0;    // height of the plane under the plane's inlier centroid
  std::vector<Vec2d> hull;  // convex hull in base x/y (counter-clockwise)
  // Per hull edge (hull[i] to hull[i + 1]): 1 where the surface was not seen to end: the image
  // border cuts it, or the edge is a chord across a part hidden behind an object. It may go on
  // beyond such an edge, unseen.
  std::vector<std::uint8_t> hull_edge_open;
  int num_inliers = 0;     // all points within inlier distance
  int num_horizontal = 0;  // horizontal points in the search space (RANSAC candidates)
  int ransac_inliers = 0;  // horizontal points on the best hypothesis
};

// `to = from`, reusing (with headroom) the storage `to` has: a copy per frame allocates nothing
// once warm.
void copy_support_plane(const SupportPlane& from, SupportPlane& to);

class SupportPlaneFinder {
 public:
  // Things up to `max_object_height_m` above the plane (objects.max_height_m) may stand between
  // parts of it in the image: the parts are then one surface.
  SupportPlaneFinder(const SupportPlaneParams& params, double max_object_height_m);

  // `horizontal[i]` is kFacing where the normal is within max_tilt_deg of +z and kNoNormal where
  // a pixel has no normal (NormalEstimator::compute's `facing`). The plane is sought among the
  // horizontal points with base z in [min_z_m, max_z_m] (the search space's heights: with a known
  // pose min_height_m and max_height_m). Its hull is shaped by the horizontal inliers and by the
  // inliers without a normal seen behind things standing on it. Reused outputs: `inlier_mask` 1
  // for plane inliers, 2 for those that are horizontal too, 3 for those without a normal;
  // `height` the signed distance of every point to the plane (NaN for invalid points) when a plane
  // was found. With a pool, the per-pixel passes run in row bands on its threads. Points with
  // `taken[i]` != 0 (those of surfaces found before) are neither candidates nor inliers.
  void find(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& horizontal, double min_z_m, double max_z_m,
            SupportPlane& out, std::vector<std::uint8_t>& inlier_mask, std::vector<float>& height,
            ThreadPool* pool = nullptr, const std::vector<std::uint8_t>* taken = nullptr);

  // The extent of the last find()'s surface by its horizontal inliers alone: the hull of their
  // largest region, without cells covered by things standing on it or inliers facing sideways,
  // into `out.hull` (out.plane given). Objects' tops at one height beside a wall are one surface
  // when the wall (standing on it, and its band at that height) joins them; this tells them from a
  // board. Call right after that find(), with its outputs.
  void hull_without_bridges(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& inlier_mask,
                            const std::vector<float>& height, SupportPlane& out);

  // The dominant plane among the points marked kFacing in `facing_up` (normal within `max_angle_rad` of
  // `up`; any height, any distance), and how many of them it holds. Used to estimate the camera
  // pose when it is unknown.
  bool dominant_plane(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& facing_up, const Vec3d& up,
                      double max_angle_rad, Plane& plane, int& support, ThreadPool* pool = nullptr);

 private:
  // Where candidates are taken: base z in [min_z_m, max_z_m], x^2 + y^2 at most
  // max_squared_distance_m2 (around the robot), not taken[i] (when given).
  struct SearchSpace {
    float min_z_m, max_z_m, max_squared_distance_m2;
    const std::uint8_t* taken;
  };
  // The pixels i with mask[i] == kFacing in `space`, in row order, into the first num_candidates_
  // entries of candidates_.
  void collect_candidates(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask, const SearchSpace& space,
                          ThreadPool* pool);
  // The best of the hypotheses, refined by least squares on the points near it (their distances in
  // bands on the pool).
  bool ransac(const OrganizedCloud& cloud, const Vec3d& up, double min_cos_tilt, Plane& plane, int& support,
              ThreadPool* pool);
  static constexpr int kMinPointsPerBand = 20000;  // fewer points are not worth a second thread
  // The hull and its open edges: the largest connected inlier region, its rows' and columns' ends.
  // With `surface_behind`, inliers without a normal behind things standing nearer shape it too.
  void hull_of_largest_region(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& inlier_mask,
                              const std::vector<float>& height, bool surface_behind, SupportPlane& out,
                              ThreadPool* pool = nullptr);
  int largest_inlier_region(int cells_wide, int cells_high);
  void collect_row_ends(const OrganizedCloud& cloud, const RegionBoundary& boundary, ThreadPool* pool);
  void collect_column_ends(const OrganizedCloud& cloud, const RegionBoundary& boundary, ThreadPool* pool);
  // What one band of the row or column scans finds (the hull's points and sides, the edges' support).
  struct BandEnds {
    std::vector<Vec2d> points, support;
    std::vector<std::uint8_t> sides;
  };
  template <class Scan>
  void for_each_band_of_ends(ThreadPool* pool, int lines, Scan&& scan);
  void classify_hull_edges(SupportPlane& out);

  SupportPlaneParams params_;
  double max_object_height_m_;
  std::vector<int> candidates_, sample_;  // reused per frame; candidates_ stays image-sized
  int num_candidates_ = 0;
  std::vector<float> sample_xyz_;         // the sample's x, then y, then z coordinates
  std::vector<std::vector<int>> fitted_;  // per band of the refinement: the points it fits, in order
  std::vector<int> cell_parent_, cell_count_, bridge_count_, region_count_;  // union-find over the coarse inlier grid
  std::vector<Vec2d> hull_points_, hull_input_;
  std::vector<std::uint8_t> hull_sides_, vertex_sides_;  // image borders a hull point's pixel is at
  std::vector<Vec2d> edge_support_;                      // region boundary points away from the image border
  std::vector<int> top_cell_, bottom_cell_;              // per cell column: first and last cell row of the region
  std::vector<int> left_cell_, right_cell_;              // per cell row: its first and last cell column
  std::vector<std::uint8_t> behind_cells_;               // RegionBoundary's per-cell cache
  std::vector<BandEnds> band_ends_;                      // per band of the row and column scans
};

// Camera pose estimated from a plane seen in the camera frame: base z along the plane normal,
// x along the optical axis projected onto the plane, origin under the camera on the plane.
Pose base_from_plane(const Plane& plane_in_camera);

}  // namespace tablegrasp::perception
