#pragma once
// The tests' nanoflann adaptor (the reference clustering): a kd-tree over a vector of 3D float
// points, pinned to nanoflann's 1.4 API. The library itself uses none (a kd-tree allocates its
// nodes on every build; the planner's neighbour grid reuses its buffers).
#include <cstdint>
#include <nanoflann.hpp>
#include <vector>

#include "tablegrasp/core/types.hpp"

static_assert(NANOFLANN_VERSION >= 0x140 && NANOFLANN_VERSION < 0x150, "tablegrasp uses nanoflann's 1.4 API");

namespace tablegrasp::detail {

struct PointCloudAdaptor {
  const std::vector<Vec3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using PointKdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloudAdaptor>,
                                                        PointCloudAdaptor, 3, std::uint32_t>;
// Radius-search results: (index, squared distance).
using KdMatches = std::vector<std::pair<std::uint32_t, float>>;

}  // namespace tablegrasp::detail
