#include "tablegrasp/sim/shapes.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::sim {
namespace {

constexpr const char* kShapeNames[] = {"box", "cylinder", "sphere", "bowl", "capsule", "ellipsoid"};

// The best crossing found so far, in the shape's frame.
struct Crossing {
  double t_min, t;
  Vec3d normal = Vec3d::Zero();
  bool found = false;
  void offer(double candidate, const Vec3d& n) {
    if (candidate > t_min && candidate < t) {
      t = candidate;
      normal = n;
      found = true;
    }
  }
};

// Both roots of |o + t d|^2 = r^2, offered when `keep(point)` accepts them.
template <class Keep>
void sphere_roots(const Vec3d& o, const Vec3d& d, double r, Crossing& c, Keep keep) {
  const double a = d.squaredNorm(), b = o.dot(d), cc = o.squaredNorm() - r * r;
  const double disc = b * b - a * cc;
  if (disc < 0.0) return;
  const double s = std::sqrt(disc);
  for (double t : {(-b - s) / a, (-b + s) / a}) {
    const Vec3d p = o + t * d;
    if (keep(p)) c.offer(t, p / r);
  }
}

// Roots of the infinite cylinder x^2 + y^2 = r^2, offered when |z| <= half_height.
void cylinder_side(const Vec3d& o, const Vec3d& d, double r, double half_height, Crossing& c) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-300) return;
  const double b = o.x() * d.x() + o.y() * d.y(), cc = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * cc;
  if (disc < 0.0) return;
  const double s = std::sqrt(disc);
  for (double t : {(-b - s) / a, (-b + s) / a}) {
    const Vec3d p = o + t * d;
    if (std::abs(p.z()) <= half_height) c.offer(t, Vec3d(p.x(), p.y(), 0.0) / r);
  }
}

// The plane z = z0, offered when `keep(point)` accepts the crossing.
template <class Keep>
void z_plane(const Vec3d& o, const Vec3d& d, double z0, Crossing& c, Keep keep) {
  if (std::abs(d.z()) < 1e-300) return;
  const double t = (z0 - o.z()) / d.z();
  const Vec3d p = o + t * d;
  if (keep(p)) c.offer(t, Vec3d::UnitZ());
}

void box_crossing(const Vec3d& o, const Vec3d& d, const Vec3d& h, Crossing& c) {
  double t_enter = -1e300, t_exit = 1e300;
  int enter_axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (std::abs(o[k]) > h[k]) return;
      continue;
    }
    double t0 = (-h[k] - o[k]) / d[k], t1 = (h[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_enter) {
      t_enter = t0;
      enter_axis = k;
    }
    t_exit = std::min(t_exit, t1);
  }
  if (t_enter > t_exit || enter_axis < 0) return;
  Vec3d n = Vec3d::Zero();
  n[enter_axis] = 1.0;
  c.offer(t_enter, n);
}

}  // namespace

const char* shape_kind_name(ShapeKind kind) { return kShapeNames[int(kind)]; }

ShapeKind shape_kind_from_name(const char* name) {
  for (int k = 0; k < 6; ++k)
    if (std::strcmp(kShapeNames[k], name) == 0) return ShapeKind(k);
  throw InvalidArgument(std::string("unknown shape kind '") + name + "'");
}

Shape Shape::box(const Pose& T, const Vec3d& half_extents, std::uint16_t label) {
  return {ShapeKind::kBox, T, half_extents, label};
}
Shape Shape::cylinder(const Pose& T, double radius, double half_height, std::uint16_t label) {
  return {ShapeKind::kCylinder, T, Vec3d(radius, radius, half_height), label};
}
Shape Shape::sphere(const Vec3d& centre, double radius, std::uint16_t label) {
  Pose T = Pose::Identity();
  T.translation() = centre;
  return {ShapeKind::kSphere, T, Vec3d::Constant(radius), label};
}
Shape Shape::bowl(const Pose& T, double outer_radius, double thickness, std::uint16_t label) {
  return {ShapeKind::kBowl, T, Vec3d(outer_radius, thickness, 0.0), label};
}
Shape Shape::capsule(const Vec3d& a, const Vec3d& b, double radius, std::uint16_t label) {
  Pose T = Pose::Identity();
  T.translation() = 0.5 * (a + b);
  T.linear() = Quatd::FromTwoVectors(Vec3d::UnitZ(), b - a).toRotationMatrix();
  return {ShapeKind::kCapsule, T, Vec3d(radius, radius, 0.5 * (b - a).norm()), label};
}
Shape Shape::ellipsoid(const Pose& T, const Vec3d& semi_axes, std::uint16_t label) {
  return {ShapeKind::kEllipsoid, T, semi_axes, label};
}

double Shape::bounding_radius() const {
  switch (kind) {
    case ShapeKind::kBox: return size.norm();
    case ShapeKind::kCylinder: return std::hypot(size.x(), size.z());
    case ShapeKind::kCapsule: return size.x() + size.z();
    case ShapeKind::kBowl: return size.x();
    case ShapeKind::kSphere:
    case ShapeKind::kEllipsoid: return size.maxCoeff();
  }
  return 0.0;
}

bool Shape::intersect(const Vec3d& origin, const Vec3d& direction, double t_min, double t_max, double& t,
                      Vec3d& normal) const {
  // Cheap rejection against the bounding sphere first: most rays miss most shapes.
  const Vec3d to_centre = T_world_shape.translation() - origin;
  const double along = to_centre.dot(direction) / direction.squaredNorm();
  const double radius = bounding_radius();
  if ((to_centre - along * direction).squaredNorm() > radius * radius) return false;

  const Mat3d R = T_world_shape.linear();
  const Vec3d o = R.transpose() * (-to_centre);
  const Vec3d d = R.transpose() * direction;
  Crossing c{t_min, t_max};
  const Vec3d& s = size;
  switch (kind) {
    case ShapeKind::kBox: box_crossing(o, d, s, c); break;
    case ShapeKind::kCylinder:
      cylinder_side(o, d, s.x(), s.z(), c);
      for (double z0 : {-s.z(), s.z()})
        z_plane(o, d, z0, c, [&](const Vec3d& p) { return p.x() * p.x() + p.y() * p.y() <= s.x() * s.x(); });
      break;
    case ShapeKind::kSphere: sphere_roots(o, d, s.x(), c, [](const Vec3d&) { return true; }); break;
    case ShapeKind::kCapsule:
      cylinder_side(o, d, s.x(), s.z(), c);
      for (double z0 : {-s.z(), s.z()}) {
        const Vec3d end(0, 0, z0);
        Crossing cap{t_min, c.t};
        sphere_roots(o - end, d, s.x(), cap, [](const Vec3d&) { return true; });
        if (cap.found) c.offer(cap.t, cap.normal);
      }
      break;
    case ShapeKind::kEllipsoid: {
      Crossing unit{t_min, t_max};
      sphere_roots(o.cwiseQuotient(s), d.cwiseQuotient(s), 1.0, unit, [](const Vec3d&) { return true; });
      if (unit.found) c.offer(unit.t, unit.normal.cwiseQuotient(s));  // gradient of the implicit form
      break;
    }
    case ShapeKind::kBowl: {
      const double outer = s.x(), inner = s.x() - s.y();
      sphere_roots(o, d, outer, c, [](const Vec3d& p) { return p.z() <= 0.0; });
      sphere_roots(o, d, inner, c, [](const Vec3d& p) { return p.z() <= 0.0; });
      z_plane(o, d, 0.0, c, [&](const Vec3d& p) {
        const double r2 = p.x() * p.x() + p.y() * p.y();
        return r2 <= outer * outer && r2 >= inner * inner;
      });
      break;
    }
  }
  if (!c.found) return false;
  t = c.t;
  normal = (R * c.normal).normalized();
  if (normal.dot(direction) > 0.0) normal = -normal;
  return true;
}

bool Shape::contains(const Vec3d& p_world, double padding_m) const {
  const Vec3d p = T_world_shape.inverse() * p_world;
  const Vec3d& s = size;
  const double pad = padding_m;
  switch (kind) {
    case ShapeKind::kBox: return (p.cwiseAbs() - s).maxCoeff() <= pad;
    case ShapeKind::kCylinder: return std::hypot(p.x(), p.y()) <= s.x() + pad && std::abs(p.z()) <= s.z() + pad;
    case ShapeKind::kSphere: return p.norm() <= s.x() + pad;
    case ShapeKind::kCapsule: {
      const double z = std::clamp(p.z(), -s.z(), s.z());
      return (p - Vec3d(0, 0, z)).norm() <= s.x() + pad;
    }
    case ShapeKind::kEllipsoid: return p.cwiseQuotient(s + Vec3d::Constant(pad)).norm() <= 1.0;
    case ShapeKind::kBowl: {
      const double r = p.norm();
      return p.z() <= pad && r <= s.x() + pad && r >= s.x() - s.y() - pad;
    }
  }
  return false;
}

}  // namespace tablegrasp::sim
