#include "tablegrasp/perception/plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/math.hpp"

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
  box_half_ = Vec2d::Constant(-1.0);  // no box until one is inscribed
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
  inscribe_box(hull);
}

// Centred on the hull's centroid (of its area: its vertices crowd where its outline curves, and
// their mean with them), the box of half sizes t (cos a, sin a) passes edge e's test
// while |n_x| t cos a + |n_y| t sin a <= n . centre - limit: the largest t per aspect angle a is the
// least of those over the edges. Of a few angles the box of largest area is kept. Each edge keeps
// a margin of 1e-9 of the coordinates' size, far above the rounding of n . p, so that a point in
// the box passes every edge's test as computed.
void ConvexRegion::inscribe_box(const std::vector<Vec2d>& hull) {
  if (!valid_ || edges_.empty()) return;
  Vec2d moment = Vec2d::Zero();
  double twice_area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2d a = hull[i] - hull[0], b = hull[(i + 1) % hull.size()] - hull[0];
    const double cross = a.x() * b.y() - a.y() * b.x();
    twice_area += cross, moment += cross * (a + b);
  }
  if (!(twice_area > 0.0)) return;
  const Vec2d centre = hull[0] + moment / (3.0 * twice_area);
  double scale = 1.0 + centre.cwiseAbs().maxCoeff();
  for (const Edge& e : edges_) scale = std::max(scale, std::abs(e.limit));
  const double room = 1e-9 * scale;
  constexpr int kAngles = 16;
  double best_area = 0.0;
  for (int k = 1; k < kAngles; ++k) {
    const double angle = 0.5 * kPi * k / kAngles, c = std::cos(angle), s = std::sin(angle);
    double t = std::numeric_limits<double>::infinity();
    for (const Edge& e : edges_)
      t = std::min(t,
                   (e.normal.dot(centre) - e.limit - room) / (std::abs(e.normal.x()) * c + std::abs(e.normal.y()) * s));
    if (!(t > 0.0) || !std::isfinite(t)) continue;
    if (t * t * c * s > best_area) best_area = t * t * c * s, box_half_ = Vec2d(t * c, t * s);
  }
  box_centre_ = centre;
}

}  // namespace tablegrasp::perception
