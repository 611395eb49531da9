#pragma once
// Euclidean clustering on the image grid: a union-find pass joins each candidate pixel with the
// candidates in a small forward window of image neighbours whose 3D distance is within the
// tolerance. On an organized cloud this finds what a kd-tree Euclidean clustering finds (points
// within the tolerance are image neighbours) at a fraction of the cost.
#include <cstdint>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"

namespace tablegrasp::perception {

class OrganizedClustering {
 public:
  // `mask[i]` != 0 marks candidates. Two neighbours join when their distance is at most
  // tolerance_m + tolerance_per_m2 * z^2, z the nearer one's depth (sensor noise and disparity
  // steps grow with the square of the depth). Clusters of at least `min_points` pixels are written
  // to `clusters` (pixel indices in row order), ordered by their first pixel in row order.
  // `window_px`: neighbours up to this many pixels away are compared (>= 1).
  void cluster(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask, double tolerance_m,
               double tolerance_per_m2, int min_points, int window_px, std::vector<std::vector<int>>& clusters);

 private:
  std::vector<int> parent_, slot_;
};

}  // namespace tablegrasp::perception
