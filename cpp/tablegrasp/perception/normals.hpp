#pragma once
// Surface normals on an organized cloud by integral images (article section 4.2; Holzer et al.):
// two tangent maps (row and column differences of 3D points, 2 x 3 channels), one integral image
// per channel, the window's average tangents in constant time (2 x 4 x 3 reads), the normal as their
// cross product, oriented towards the camera. A seventh integral image counts the "broken" pixels
// (invalid, or a depth jump larger than max_depth_change_factor * depth) so that no normal is
// computed across a discontinuity. Cost linear in the number of pixels, whatever the window.
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/params.hpp"

namespace tablegrasp::perception {

struct NormalParams {
  int smoothing_radius_px = 5;            // half size of the square window (fixed window)
  double max_depth_change_factor = 0.02;  // neighbours differing by more than this * depth break the window
  bool depth_dependent_window = false;    // window of a constant metric size instead of constant pixels
  double smoothing_radius_m = 0.02;       // ...of this half size (depth_dependent_window only)

  void visit(ParamVisitor& v);
  void validate() const;
};

class NormalEstimator {
 public:
  explicit NormalEstimator(const NormalParams& params);
  // Writes one normal per pixel into `normals` (NaN where there is none), reusing its buffer.
  // `focal_px` is needed for the depth-dependent window only.
  void compute(const OrganizedCloud& cloud, std::vector<Vec3f>& normals, double focal_px = 0.0);

 private:
  // One integral-image cell: sums of the row tangent, the column tangent, and the broken count.
  struct Cell {
    float row[3];
    float col[3];
    float broken;
    float pad;
  };
  NormalParams params_;
  std::vector<Cell> integral_;  // (width + 1) x (height + 1), reused across frames
};

}  // namespace tablegrasp::perception
