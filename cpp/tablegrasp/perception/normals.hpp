#pragma once
// Surface normals on an organized cloud by integral images (article section 4.2; Holzer et al.):
// two tangent maps (row and column differences of 3D points, 2 x 3 channels), one integral image
// per channel, the window's average tangents in constant time (2 x 4 x 3 reads), the normal as their
// cross product, oriented towards the camera. Two more count the depth jumps (larger than
// max_depth_change_factor * depth) so that no normal is computed across a discontinuity, and the
// holes (pixels without depth) so that a window keeps its normal through a few of them. Cost
// linear in the number of pixels, whatever the window. The sums are integers (tangents in
// micrometres): a window's sum is then exact whichever row the integral image starts from, so row
// bands on several threads give the very same normals.
#include <cstdint>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/thread_pool.hpp"

namespace tablegrasp::perception {

// The values of NormalEstimator::compute's `facing` output.
constexpr std::uint8_t kFacing = 1, kNoNormal = 2;

struct NormalParams {
  int smoothing_radius_px = 5;            // half size of the square window (fixed window)
  double max_depth_change_factor = 0.04;  // neighbours differing by more than this * depth break the window
  bool depth_dependent_window = true;     // window of a constant metric size instead of constant pixels
  double smoothing_radius_m = 0.02;       // ...of this half size (depth_dependent_window only)
  // Normals on a grid of every stride-th pixel, each serving its stride x stride block; radii stay
  // in full-resolution pixels. 2 keeps the window and the result nearly the same at 4x less cost.
  // 0: automatic, 2 for images 320 pixels wide or more, else 1.
  int stride_px = 0;
  // Pixels without depth scattered over a surface (Kinect speckle, stereo holes) give no tangent;
  // a window keeps its normal while at most this share of its pixel pairs lacks depth. Depth jumps
  // between valid pixels always break it.
  double max_hole_fraction = 0.1;

  void visit(ParamVisitor& v);
  void validate() const;
};

class NormalEstimator {
 public:
  explicit NormalEstimator(const NormalParams& params);
  // Writes into `facing` kFacing where a pixel's normal is within acos(min_cos) of `up` (the
  // horizontal points, in the same pass so that nobody reads the normals again for it), kNoNormal
  // where a pixel with depth has no normal (its window broken), else 0, reusing its buffer. The
  // normals stay on the estimator's grid (a normal serves stride_px x stride_px pixels) until
  // write_normals. `focal_px` is needed for the depth-dependent window only. With a pool, row
  // bands run on its threads.
  void compute(const OrganizedCloud& cloud, const Vec3f& up, float min_cos, std::vector<std::uint8_t>& facing,
               double focal_px = 0.0, ThreadPool* pool = nullptr);
  // The same, and every pixel's normal into `normals` (NaN where there is none).
  void compute(const OrganizedCloud& cloud, const Vec3f& up, float min_cos, std::vector<Vec3f>& normals,
               std::vector<std::uint8_t>& facing, double focal_px = 0.0, ThreadPool* pool = nullptr);
  // The last frame's normals turned by R into a frame whose z axis is up (a pose found after
  // them), and `facing` marked again: kFacing where a turned normal's z is at least min_cos.
  // `cloud` is the one they were computed on (its depth says which pixels have one); InvalidArgument
  // for another size.
  void turn(const Eigen::Matrix3f& R, float min_cos, const OrganizedCloud& cloud, std::vector<std::uint8_t>& facing,
            ThreadPool* pool = nullptr);
  // Every pixel's normal of the last frame (NaN where there is none), from the grid.
  void write_normals(const OrganizedCloud& cloud, std::vector<Vec3f>& normals, ThreadPool* pool = nullptr) const;

 private:
  // One integral-image cell, eight lanes so that whole cells add as vectors: the sums of the row
  // tangent (lanes 0-2), of the column tangent (3-5), the counts of jumps (6) and holes (7). Unsigned,
  // so that sums wrap (defined) instead of overflowing: differences of them are still exact.
  static constexpr int kLanes = 8;
  struct alignas(32) Cell {
    std::uint32_t lane[kLanes];
  };
  // What one row band works in, reused across frames. The integral image's rows live in a ring of
  // (2 r + 2) rows: a pixel's window needs the rows r above and r below it only, and a ring that
  // fits in cache is much faster than the whole (width + 1) x (height + 1) image.
  struct Band {
    std::vector<Cell> ring;
    int largest_radius = 1;                              // of its pixels' windows, in grid cells
    std::vector<const Cell*> window_top, window_bottom;  // ring rows per window radius
    // One grid row: three vectors of sums a pixel.
    std::vector<float __attribute__((vector_size(16)))> sums;
    std::vector<int> radii;  // of the grid row's windows, 0 for none
  };
  // The last frame's grid: every step-th pixel of every step-th row, its rows `stride` apart.
  struct Grid {
    int image_width = 0, image_height = 0, step = 1, width = 0, height = 0, stride = 0;
  };
  struct Frame;  // the frame's constants, shared by the bands (normals.cpp)
  void compute_band(const Frame& frame, int first_grid_row, int end_grid_row, Band& band) const;
  void check_grid_of(const OrganizedCloud& cloud) const;
  template <class Body>
  static void for_each_grid_row(const Grid& grid, ThreadPool* pool, Body&& body);

  NormalParams params_;
  std::vector<Band> bands_;
  Grid grid_;
  std::vector<Vec3f> grid_normals_;        // the grid's normals, NaN where none
  std::vector<std::uint8_t> grid_facing_;  // and their facing flags (as compute's `facing`)
};

}  // namespace tablegrasp::perception
