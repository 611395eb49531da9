#include "tablegrasp/perception/plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tablegrasp/core/detail/buffers.hpp"

namespace tablegrasp::perception {

Plane PlaneAccumulator::fit(const Vec3d& up) const {
  const Vec3d mean_rel = sum_ / count_;
  Mat3d outer;
  outer << outer_[0], outer_[1], outer_[2], outer_[1], outer_[3], outer_[4], outer_[2], outer_[4], outer_[5];
  const Mat3d covariance = outer / count_ - mean_rel * mean_rel.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3d> solver(covariance);
  Plane plane;
  plane.normal = solver.eigenvectors().col(0);
  if (plane.normal.dot(up) < 0.0) plane.normal = -plane.normal;
  plane.offset = -plane.normal.dot(mean());
  return plane;
}

void convex_hull(std::vector<Vec2d>& points, std::vector<Vec2d>& hull) {
  std::sort(points.begin(), points.end(),
            [](const Vec2d& a, const Vec2d& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) {
    hull.assign(points.begin(), points.end());
    return;
  }
  const auto cross = [](const Vec2d& o, const Vec2d& a, const Vec2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  detail::reserve_with_headroom(hull, 2 * points.size());
  hull.resize(2 * points.size());
  std::size_t k = 0;
  for (const Vec2d& p : points) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
}

std::vector<Vec2d> convex_hull(std::vector<Vec2d> points) {
  std::vector<Vec2d> hull;
  convex_hull(points, hull);
  return hull;
}

void simplify_convex_polygon(std::vector<Vec2d>& polygon, double tolerance) {
  bool changed = true;
  while (changed && polygon.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < polygon.size() && polygon.size() > 3; ++i) {
      const Vec2d& a = polygon[(i + polygon.size() - 1) % polygon.size()];
      const Vec2d& b = polygon[(i + 1) % polygon.size()];
      const Vec2d ab = b - a;
      const double length = ab.norm();
      if (length < 1e-12) continue;
      const Vec2d ap = polygon[i] - a;
      if (std::abs(ab.x() * ap.y() - ab.y() * ap.x()) / length < tolerance) {
        polygon.erase(polygon.begin() + std::ptrdiff_t(i));
        changed = true;
      }
    }
  }
}

ConvexRegion::ConvexRegion(const std::vector<Vec2d>& hull, double margin, const std::vector<std::uint8_t>& skip_edge) {
  assign(hull, margin, skip_edge);
}

void ConvexRegion::assign(const std::vector<Vec2d>& hull, double margin, const std::vector<std::uint8_t>& skip_edge) {
  edges_.clear();
  valid_ = hull.size() >= 3;
  if (!valid_) return;
  detail::reserve_with_headroom(edges_, hull.size());
  for (std::size_t i = 0; i < hull.size(); ++i) {
    if (i < skip_edge.size() && skip_edge[i]) continue;
    const Vec2d& a = hull[i];
    const Vec2d& b = hull[(i + 1) % hull.size()];
    const Vec2d along = b - a;
    const double length = along.norm();
    if (length < 1e-9) continue;
    const Vec2d inward(-along.y() / length, along.x() / length);  // left of a counter-clockwise edge
    edges_.push_back({inward, inward.dot(a) + margin});
  }
}

}  // namespace tablegrasp::perception
