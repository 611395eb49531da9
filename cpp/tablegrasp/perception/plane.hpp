#pragma once
// Planes, the least-squares plane fit and the 2D convex hull used by the support-plane stage.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp::perception {

// n . p + offset = 0, |n| = 1.
struct Plane {
  Vec3d normal = Vec3d::UnitZ();
  double offset = 0.0;
  double signed_distance(const Vec3d& p) const { return normal.dot(p) + offset; }
  float signed_distance(const Vec3f& p) const {
    return float(normal.x()) * p.x() + float(normal.y()) * p.y() + float(normal.z()) * p.z() + float(offset);
  }
  // The z of the plane's point above (x, y); infinite or NaN for a vertical plane.
  double height_at(double x, double y) const { return -(offset + normal.x() * x + normal.y() * y) / normal.z(); }
  double height_at(const Vec2d& xy) const { return height_at(xy.x(), xy.y()); }
};

// The plane in float, for per-pixel loops.
struct PlaneF {
  explicit PlaneF(const Plane& p) : normal(p.normal.cast<float>()), offset(float(p.offset)) {}
  Vec3f normal;
  float offset;
  float signed_distance(const Vec3f& p) const { return normal.dot(p) + offset; }
};

// Accumulates points (double) for a least-squares plane: the normal is the covariance's
// eigenvector of the smallest eigenvalue.
class PlaneAccumulator {
 public:
  void add(const Vec3f& p) {
    const double x = double(p.x()) - origin_.x(), y = double(p.y()) - origin_.y(), z = double(p.z()) - origin_.z();
    sum_ += Vec3d(x, y, z);
    // The outer product's six distinct entries: xx xy xz yy yz zz.
    outer_[0] += x * x, outer_[1] += x * y, outer_[2] += x * z;
    outer_[3] += y * y, outer_[4] += y * z, outer_[5] += z * z;
    ++count_;
  }
  void reset(const Vec3d& origin) {
    origin_ = origin;  // accumulate relative to a point near the data for precision
    sum_.setZero();
    outer_.fill(0.0);
    count_ = 0;
  }
  int count() const { return count_; }
  Vec3d mean() const { return origin_ + sum_ / count_; }
  // Orients the normal along `up` (n . up > 0).
  Plane fit(const Vec3d& up) const;

 private:
  Vec3d origin_ = Vec3d::Zero(), sum_ = Vec3d::Zero();
  std::array<double, 6> outer_{};  // xx xy xz yy yz zz
  int count_ = 0;
};

// Convex hull of 2D points (Andrew's monotone chain), counter-clockwise, without collinear points.
std::vector<Vec2d> convex_hull(std::vector<Vec2d> points);
// The same into `hull`, reusing its storage; `points` is sorted and deduplicated on the way.
void convex_hull(std::vector<Vec2d>& points, std::vector<Vec2d>& hull);

// Drops the vertices of a convex polygon that lie within `tolerance` of the line through their
// neighbours (the polygon shrinks by less than that), so that inside tests have fewer edges.
// In place.
void simplify_convex_polygon(std::vector<Vec2d>& polygon, double tolerance);

// A convex polygon shrunk by `margin` (> 0 inwards) for inside tests. With `skip_edge` (one flag
// per edge, hull[i] to hull[i + 1]) the flagged edges bound nothing: the region is the
// intersection of the other edges' half-planes, unbounded if every edge is flagged.
class ConvexRegion {
 public:
  ConvexRegion() = default;
  ConvexRegion(const std::vector<Vec2d>& hull_ccw, double margin, const std::vector<std::uint8_t>& skip_edge = {});
  // The same in place (its storage reused).
  void assign(const std::vector<Vec2d>& hull_ccw, double margin, const std::vector<std::uint8_t>& skip_edge = {});
  bool contains(const Vec2d& p) const {
    // Inside the box every edge's test holds with room to spare: most points asked (an object's
    // feet on a table) need no edge.
    if (std::abs(p.x() - box_centre_.x()) <= box_half_.x() && std::abs(p.y() - box_centre_.y()) <= box_half_.y())
      return true;
    for (const Edge& e : edges_)
      if (e.normal.dot(p) < e.limit) return false;
    return valid_;
  }
  // How far inside p lies: its least distance to an edge's line, less the margin (negative
  // outside; for a default or degenerate region, -infinity).
  double depth(const Vec2d& p) const {
    double least = valid_ ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    for (const Edge& e : edges_) least = std::min(least, e.normal.dot(p) - e.limit);
    return least;
  }

 private:
  struct Edge {
    Vec2d normal;  // inward unit normal
    double limit;  // normal . p >= limit inside
  };
  // An axis-aligned box inside the region (every edge's test passes for its points); half sizes
  // below zero without one.
  void inscribe_box(const std::vector<Vec2d>& hull);

  std::vector<Edge> edges_;
  bool valid_ = false;  // built from a polygon (a default or degenerate region contains nothing)
  Vec2d box_centre_ = Vec2d::Zero(), box_half_ = Vec2d::Constant(-1.0);
};

}  // namespace tablegrasp::perception
