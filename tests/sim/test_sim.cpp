#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <set>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp::sim {
namespace {

Pose at(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() = Vec3d(x, y, z);
  return T;
}

TEST(Shapes, RayFromAboveHitsEachShapeAtItsTop) {
  const Vec3d origin(0, 0, 2), down(0, 0, -1);
  double t;
  Vec3d n;
  struct Case {
    Shape shape;
    double top;
  };
  const Case cases[] = {
      {Shape::box(at(0, 0, 0.5), Vec3d(0.1, 0.2, 0.5), 2), 1.0},
      {Shape::cylinder(at(0, 0, 0.1), 0.05, 0.1, 2), 0.2},
      {Shape::sphere(Vec3d(0, 0, 0.3), 0.3, 2), 0.6},
      {Shape::capsule(Vec3d(-0.2, 0, 0.05), Vec3d(0.2, 0, 0.05), 0.05, 2), 0.1},
      {Shape::ellipsoid(at(0, 0, 0), Vec3d(0.3, 0.2, 0.05), 2), 0.05},
      // Looking into a bowl: the inner surface at the bottom, inner radius below the rim.
      {Shape::bowl(at(0, 0, 0.1), 0.1, 0.01, 2), 0.1 - 0.09},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(c.shape.intersect(origin, down, 0, 1e9, t, n)) << shape_kind_name(c.shape.kind);
    EXPECT_NEAR(t, 2.0 - c.top, 1e-9) << shape_kind_name(c.shape.kind);
    EXPECT_NEAR(n.z(), 1.0, 1e-9) << shape_kind_name(c.shape.kind);
    EXPECT_TRUE(c.shape.contains(origin + (t + 1e-4) * down, 1e-6)) << shape_kind_name(c.shape.kind);
    EXPECT_FALSE(c.shape.contains(origin + (t - 1e-3) * down)) << shape_kind_name(c.shape.kind);
  }
}

TEST(Shapes, SideHitsAndMisses) {
  double t;
  Vec3d n;
  const Shape cylinder = Shape::cylinder(Pose::Identity(), 0.05, 0.1, 2);
  ASSERT_TRUE(cylinder.intersect(Vec3d(-1, 0, 0), Vec3d(1, 0, 0), 0, 1e9, t, n));
  EXPECT_NEAR(t, 0.95, 1e-12);
  EXPECT_NEAR(n.x(), -1.0, 1e-12);
  EXPECT_FALSE(cylinder.intersect(Vec3d(-1, 0, 0.2), Vec3d(1, 0, 0), 0, 1e9, t, n));
  EXPECT_FALSE(cylinder.intersect(Vec3d(-1, 0, 0), Vec3d(1, 0, 0), 0, 0.5, t, n));  // beyond t_max
  // A bowl seen from the side: its outer wall.
  const Shape bowl = Shape::bowl(Pose::Identity(), 0.1, 0.01, 2);
  ASSERT_TRUE(bowl.intersect(Vec3d(-1, 0, -0.05), Vec3d(1, 0, 0), 0, 1e9, t, n));
  EXPECT_NEAR(t, 1.0 - std::sqrt(0.01 - 0.0025), 1e-9);
  EXPECT_FALSE(bowl.intersect(Vec3d(-1, 0, 0.05), Vec3d(1, 0, 0), 0, 1e9, t, n));  // above the rim
}

// A hand-made scene: the camera 1 m straight above a box on a large floor.
Scene box_from_above(double l, double w, double h) {
  Scene scene;
  scene.camera.intrinsics = {640, 480, 525, 525, 319.5, 239.5};
  Pose T = at(0, 0, 1.0 + h);
  T.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // optical z down, x = -y base, y = -x base
  scene.camera.T_base_camera = T;
  scene.environment.push_back(Shape::box(at(0, 0, -0.01), Vec3d(5, 5, 0.01), kLabelSupport));
  ObjectTruth o;
  o.label = kFirstObjectLabel;
  o.type = "box";
  o.dimensions_m = Vec3d(l, w, h);
  o.parts.push_back(Shape::box(at(0, 0, h / 2), Vec3d(l / 2, w / 2, h / 2), o.label));
  scene.objects.push_back(o);
  return scene;
}

TEST(Render, ObjectOfKnownSizeHasTheRightFootprint) {
  Scene scene = box_from_above(0.2, 0.1, 0.3);
  SensorParams exact;
  exact.noise_free = true;
  const Rendering r = render(scene, exact, 0);
  // The top face is 1 m from the camera: 0.2 m x 0.1 m covers (525 * 0.2) x (525 * 0.1) pixels.
  const double expected = 525 * 0.2 * 525 * 0.1;
  EXPECT_NEAR(scene.objects[0].num_pixels, expected, 0.03 * expected);
  EXPECT_EQ(scene.objects[0].num_valid_pixels, scene.objects[0].num_pixels);
  const int centre = 240 * 640 + 320;
  EXPECT_EQ(r.labels[centre], kFirstObjectLabel);
  EXPECT_NEAR(r.depth.depth_m(centre), 1.0, 0.001);
  int counted = 0;
  for (auto l : r.labels) counted += l == kFirstObjectLabel;
  EXPECT_EQ(counted, scene.objects[0].num_pixels);
  EXPECT_EQ(r.labels[0], kLabelSupport);
}

TEST(Render, NoiseMatchesTheModel) {
  // A plane facing the camera at 2 m; quantization made negligible to see the Gaussian alone.
  Scene scene = box_from_above(0.01, 0.01, 0.01);
  scene.objects.clear();
  scene.camera.T_base_camera->translation().z() = 2.0;
  SensorParams sensor;
  sensor.disparity_subpixel = 1 << 20;
  sensor.dropout_fraction = 0.0;
  sensor.baseline_m = 0.075;
  const Rendering r = render(scene, sensor, 42);
  std::vector<double> errors;
  for (int v = 200; v < 280; ++v)
    for (int u = 280; u < 360; ++u) errors.push_back(r.depth.depth_m(v * 640 + u) - 2.0);
  const double mean = std::accumulate(errors.begin(), errors.end(), 0.0) / errors.size();
  double var = 0;
  for (double e : errors) var += (e - mean) * (e - mean);
  const double sigma = std::sqrt(var / errors.size());
  const double model = 0.0012 + 0.0019 * 1.6 * 1.6;
  EXPECT_NEAR(sigma, model, 0.08 * model);  // 1 mm PNG rounding adds a little
  EXPECT_NEAR(mean, 0.0, 0.0005);
}

TEST(Render, DisparityIsQuantized) {
  Scene scene = box_from_above(0.01, 0.01, 0.01);
  scene.objects.clear();
  scene.camera.T_base_camera->translation().z() = 2.0;
  SensorParams sensor;
  sensor.dropout_fraction = 0.0;
  const Rendering r = render(scene, sensor, 1);
  // Kinect at 2 m: disparity steps of 1/8 px make depth steps of about z^2 / (8 b f) = 12.7 mm.
  std::set<int> levels;
  for (int v = 200; v < 280; ++v)
    for (int u = 280; u < 360; ++u) levels.insert(r.depth.uint16_data()[v * 640 + u]);
  EXPECT_LE(levels.size(), 6u);
  EXPECT_GE(levels.size(), 2u);
}

TEST(Render, RangeDropoutsAndShadows) {
  Scene scene = box_from_above(0.2, 0.1, 0.3);
  SensorParams sensor;
  sensor.dropout_fraction = 0.1;
  render(scene, sensor, 3);
  const double kept = double(scene.objects[0].num_valid_pixels) / scene.objects[0].num_pixels;
  EXPECT_NEAR(kept, 0.9, 0.02);
  // The projector beside the camera casts a shadow band on the floor next to the box.
  sensor.dropout_fraction = 0.0;
  const Rendering r = render(scene, sensor, 3);
  int floor_invalid = 0;
  for (int i = 0; i < 640 * 480; ++i) floor_invalid += r.labels[i] == kLabelSupport && r.depth.uint16_data()[i] == 0;
  EXPECT_GT(floor_invalid, 200);
  sensor.max_range_m = 1.0;  // the floor at 1.3 m is out of range
  const Rendering near = render(scene, sensor, 3);
  EXPECT_EQ(near.depth.uint16_data()[0], 0);
}

TEST(Generator, SameSeedSameScene) {
  SceneParams params;
  SensorParams sensor;
  for (const auto& name : family_names()) {
    Scene a = generate_scene(family_from_name(name), 5, 3, params);
    Scene b = generate_scene(family_from_name(name), 5, 3, params);
    const Rendering ra = render(a, sensor, 9), rb = render(b, sensor, 9);
    EXPECT_TRUE(
        std::equal(ra.depth.uint16_data().begin(), ra.depth.uint16_data().end(), rb.depth.uint16_data().begin()))
        << name;
    EXPECT_EQ(ra.labels, rb.labels) << name;
  }
  Scene c = generate_scene(Family::kTabletop, 6, 3, params);
  Scene d = generate_scene(Family::kTabletop, 5, 3, params);
  const auto rc = render(c, sensor, 9), rd = render(d, sensor, 9);
  EXPECT_FALSE(
      std::equal(rc.depth.uint16_data().begin(), rc.depth.uint16_data().end(), rd.depth.uint16_data().begin()));
}

TEST(Generator, FamiliesHaveWhatTheySay) {
  SceneParams params;
  SensorParams sensor;
  for (int seed = 0; seed < 5; ++seed) {
    Scene empty = generate_scene(Family::kEmptyTable, seed, 0, params);
    EXPECT_TRUE(empty.objects.empty());
    EXPECT_TRUE(empty.support.present);
    Scene none = generate_scene(Family::kNoTable, seed, 0, params);
    EXPECT_FALSE(none.support.present);
    Scene single = generate_scene(Family::kSingle, seed, 0, params);
    EXPECT_EQ(single.objects.size(), 1u);
    Scene far = generate_scene(Family::kFarTable, seed, 0, params);
    ASSERT_TRUE(far.support.present);
    for (const auto& o : far.objects) EXPECT_GT(o.pose.translation().head<2>().norm(), 2.2);
    Scene table = generate_scene(Family::kTabletop, seed, 0, params);
    render(table, sensor, 0);
    for (const auto& o : table.objects) {
      EXPECT_GT(o.num_pixels, 0) << o.type;
      EXPECT_NEAR(o.pose.translation().z(), table.support.height_m, 1e-12);
    }
  }
  // Article family: object = index / 12, orientation = 30 degrees * (index % 12).
  for (int index : {0, 13, 50, 95}) {
    Scene s = generate_scene(Family::kArticle, 1, index, params);
    ASSERT_EQ(s.objects.size(), 1u);
    EXPECT_EQ(s.objects[0].type, article_object_types()[index / 12]);
    const double yaw = std::atan2(s.objects[0].pose.linear()(1, 0), s.objects[0].pose.linear()(0, 0));
    const double camera_yaw_tolerance = 0.13;
    EXPECT_NEAR(std::remainder(yaw - (index % 12) * M_PI / 6, 2 * M_PI), 0.0, 0.18 + camera_yaw_tolerance) << index;
  }
  // Shelf: the object 0.2 m from a side wall, 0.15 m from the back.
  Scene shelf = generate_scene(Family::kShelf, 2, 13, params);
  ASSERT_EQ(shelf.objects.size(), 1u);
  EXPECT_EQ(shelf.support.kind, "shelf");
}

TEST(Generator, ClutterKeepsItsGaps) {
  SceneParams params;
  for (int seed = 0; seed < 10; ++seed) {
    const Scene s = generate_scene(Family::kClutter, seed, 0, params);
    EXPECT_GE(s.objects.size(), 2u);
    for (std::size_t a = 0; a < s.objects.size(); ++a)
      for (std::size_t b = a + 1; b < s.objects.size(); ++b) {
        const double centres = (s.objects[a].pose.translation() - s.objects[b].pose.translation()).norm();
        const double radii =
            0.5 * (s.objects[a].dimensions_m.head<2>().norm() + s.objects[b].dimensions_m.head<2>().norm());
        EXPECT_GE(centres - radii, params.clutter_min_gap_m - 1e-9);
      }
  }
}

TEST(Generator, RejectsBadParameters) {
  SceneParams params;
  params.image_width_px = 0;
  EXPECT_THROW(generate_scene(Family::kTabletop, 0, 0, params), InvalidArgument);
  params = SceneParams();
  params.max_pitch_deg = 10;  // below min_pitch_deg
  EXPECT_THROW(generate_scene(Family::kTabletop, 0, 0, params), InvalidArgument);
  EXPECT_THROW(family_from_name("kitchen"), InvalidArgument);
  SensorParams sensor;
  sensor.dropout_fraction = 2;
  Scene s = generate_scene(Family::kTabletop, 0, 0, SceneParams());
  EXPECT_THROW(render(s, sensor, 0), InvalidArgument);
}

}  // namespace
}  // namespace tablegrasp::sim
