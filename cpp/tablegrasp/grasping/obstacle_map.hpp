#pragma once
// Obstacle points projected once per frame into a 2D grid on the base's x-y plane (article
// section 5.2.2), so each collision test visits only the cells under its region: rows whose span
// holds no point are skipped through per-row prefix counts, and cells that hold only the target's
// points are skipped whole.
#include <cmath>
#include <cstdint>
#include <vector>

#include "tablegrasp/core/thread_pool.hpp"
#include "tablegrasp/core/types.hpp"
#include "tablegrasp/core/view.hpp"

namespace tablegrasp::grasping {

// Points that never count as obstacles for one query: the target's own (its label), any
// unlabelled point inside its footprint box grown by a margin (fringe pixels of the target), and
// those lower than min_height_m (what a stacked target stands on, below the fingers).
struct TargetExclusion {
  std::uint16_t label = 0;            // 0: exclude no label
  Vec2d centre = Vec2d::Zero();       // footprint box, base x-y
  Vec2d axis = Vec2d::UnitX();        // unit major axis
  Vec2d half_extent = Vec2d::Zero();  // along major, minor; 0: no box
  float min_height_m = -HUGE_VALF;    // above the plane
  bool excludes(float x, float y, float height, std::uint16_t point_label) const {
    if (height < min_height_m || (label != 0 && point_label == label)) return true;
    if (point_label != 0) return false;  // another object's point, however near
    const Vec2d d(x - centre.x(), y - centre.y());
    return std::abs(d.dot(axis)) <= half_extent.x() && std::abs(axis.x() * d.y() - axis.y() * d.x()) <= half_extent.y();
  }
};

class ObstacleMap {
 public:
  struct Point {
    float x, y;
    float height;         // above the plane
    std::uint16_t label;  // object id, 0 for points that belong to no object
  };

  // Keeps every valid point that is an object (labels[i] > 0) or lies between min_height_m and
  // max_height_m above the plane (height[i]), within `radius_m` of `centre` (the workspace).
  // `points`, `height` and `labels` are per pixel of one organized frame (base frame). With a
  // pool, bands of the pixels are staged on its threads; the map is the same either way.
  void build(View<Vec3f> points, View<float> height, View<std::uint16_t> labels, double min_height_m,
             double max_height_m, const Vec2d& centre, double radius_m, double cell_m, ThreadPool* pool = nullptr);

  // True when no obstacle point (other than the excluded ones) lies inside the circle.
  bool circle_free(const Vec2d& centre, double radius, const TargetExclusion& exclude) const;
  // True when no obstacle point lies inside the convex polygon (counter-clockwise, at most 16 vertices).
  bool polygon_free(const std::vector<Vec2d>& polygon, const TargetExclusion& exclude) const;

  int num_points() const { return int(points_.size()); }
  const std::vector<Point>& points() const { return points_; }
  double cell_m() const { return cell_; }

 private:
  // Visits the points of row `row` in columns [c0, c1]; `inside` tests one point; returns false as
  // soon as a non-excluded point is inside.
  template <class Inside>
  bool row_free(int row, int c0, int c1, const TargetExclusion& exclude, const Inside& inside) const;

  double cell_ = 0.01;
  Vec2d origin_ = Vec2d::Zero();  // lower corner of cell (0, 0)
  int cols_ = 0, rows_ = 0;
  std::vector<int> cell_start_;  // CSR: the points of cell c are points_[cell_start_[c] .. cell_start_[c + 1])
  std::vector<int> row_prefix_;  // per row, cols_ + 1 running counts of points
  std::vector<std::uint16_t> sole_label_;  // the one label all of a cell's points share, or kMixed
  std::vector<Point> points_;
  // Scratch while building (kept: no allocation per frame): each band's obstacles and their cells.
  struct Staged {
    std::vector<Point> points;
    std::vector<int> cells;
  };
  std::vector<Staged> staged_;
  std::vector<int> fill_;
};

}  // namespace tablegrasp::grasping
