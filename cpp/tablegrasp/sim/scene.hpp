#pragma once
// A synthetic scene and its ground truth: the support surface, every object's type, pose,
// dimensions and analytic parts, and the camera that looks at it.
#include <cstdint>
#include <string>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/sim/shapes.hpp"

namespace tablegrasp::sim {

constexpr std::uint16_t kLabelBackground = 0;
constexpr std::uint16_t kLabelSupport = 1;
constexpr std::uint16_t kFirstObjectLabel = 2;

struct ObjectTruth {
  std::uint16_t label = kFirstObjectLabel;  // its pixels in the label image
  std::string type;                         // "cup", "banana", "box", ...
  Pose pose = Pose::Identity();             // base frame; origin on the surface under the object, z up
  Vec3d dimensions_m = Vec3d::Zero();       // bounding box in the object frame (x, y, z extents)
  std::vector<Shape> parts;                 // the analytic solid, base frame
  int num_pixels = 0;                       // filled by the renderer
  int num_valid_pixels = 0;                 // ... of those, with valid depth
  int surface = 0;                          // what it stands on: 0 Scene::support, k Scene::more_supports[k - 1]

  // Radius of the circle around its footprint (half the box's diagonal seen from above).
  double footprint_radius() const { return 0.5 * dimensions_m.head<2>().norm(); }
};

struct SupportTruth {
  bool present = false;        // false: no horizontal support surface at all besides the floor
  std::string kind;            // "table", "shelf", "floor"
  double height_m = 0.0;       // plane z = height_m in the base frame (normal +z)
  std::vector<Vec2d> outline;  // the surface polygon in base x/y, counter-clockwise
};

struct Scene {
  std::string family;
  std::uint64_t seed = 0;
  int index = 0;
  Camera camera;                   // with T_base_camera
  std::vector<Shape> environment;  // floor, walls, table, shelf (labels 0 or 1)
  std::vector<ObjectTruth> objects;
  SupportTruth support;
  std::vector<SupportTruth> more_supports;  // further support surfaces (a side table), labelled as support too
};

}  // namespace tablegrasp::sim
