#pragma once
// Analytic solids for synthetic scenes, ray-cast exactly. Each shape lives in its own frame
// (centred; z is its axis) placed by T_world_shape.
#include <cstdint>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp::sim {

enum class ShapeKind : std::uint8_t {
  kBox,        // size = half extents
  kCylinder,   // size = (radius, radius, half height), axis z, closed
  kSphere,     // size = (radius, radius, radius)
  kBowl,       // size = (outer radius, wall thickness, 0): lower hemisphere shell, open at z = 0
  kCapsule,    // size = (radius, radius, half length of the axis segment), axis z
  kEllipsoid,  // size = semi-axes
};

const char* shape_kind_name(ShapeKind kind);
ShapeKind shape_kind_from_name(const char* name);  // throws InvalidArgument for an unknown name

struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  Pose T_world_shape = Pose::Identity();
  Vec3d size = Vec3d::Zero();
  std::uint16_t label = 0;  // 0 background, 1 support surface, 2.. objects

  static Shape box(const Pose& T, const Vec3d& half_extents, std::uint16_t label);
  static Shape cylinder(const Pose& T, double radius, double half_height, std::uint16_t label);
  static Shape sphere(const Vec3d& centre, double radius, std::uint16_t label);
  static Shape bowl(const Pose& T, double outer_radius, double thickness, std::uint16_t label);
  static Shape capsule(const Vec3d& a, const Vec3d& b, double radius, std::uint16_t label);
  static Shape ellipsoid(const Pose& T, const Vec3d& semi_axes, std::uint16_t label);

  double bounding_radius() const;  // around the frame origin
  // Nearest crossing of the ray origin + t * direction with the surface, for t in (t_min, t_max).
  // `normal` is the surface normal facing the ray, in the world frame.
  bool intersect(const Vec3d& origin, const Vec3d& direction, double t_min, double t_max, double& t,
                 Vec3d& normal) const;
  bool contains(const Vec3d& p_world, double padding_m = 0.0) const;
};

}  // namespace tablegrasp::sim
