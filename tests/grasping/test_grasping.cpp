// Grasp planner: robot parameters, the 2D obstacle grid against a brute-force scan, the gripper
// frame and waypoints, the article's protocols checked against the true shapes on fixed subsets,
// and the "no grasp, and why" cases.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "common/scenes.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/perception/objects.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp::grasping {
namespace {

using test::error_of;

TEST(RobotParams, InvalidFieldsAreRefusedByName) {
  RobotParams r;
  r.arm.max_reach_m = 0.9;  // longer than the arm
  EXPECT_NE(error_of([&] { r.validate(); }).find("robot.arm.max_reach_m"), std::string::npos);
  r = RobotParams{};
  r.gripper.max_opening_m = -0.1;
  EXPECT_NE(error_of([&] { r.validate(); }).find("robot.gripper.max_opening_m"), std::string::npos);
  r = RobotParams{};
  r.arm.right_arm = r.arm.left_arm = false;
  EXPECT_NE(error_of([&] { r.validate(); }).find("no arm"), std::string::npos);
  r = RobotParams{};
  r.arm.min_yaw_deg = 100;
  EXPECT_NE(error_of([&] { r.validate(); }).find("robot.arm.max_yaw_deg"), std::string::npos);
  GraspParams g;
  g.cone_opening_deg = NAN;
  EXPECT_NE(error_of([&] { GraspPlanner planner(RobotParams{}, g); }).find("grasping.cone_opening_deg"),
            std::string::npos);
  EXPECT_NE(error_of([] { RobotParams::preset("pr2"); }).find("cosero, single_arm"), std::string::npos);
  for (const std::string& name : RobotParams::preset_names()) EXPECT_NO_THROW(RobotParams::preset(name).validate());
}

TEST(RobotParams, ArmsMirrorAndTheTorsoFollowsTheSurface) {
  const RobotParams r = RobotParams::cosero();
  const Vec3d right = r.shoulder(Arm::kRight, 0.7), left = r.shoulder(Arm::kLeft, 0.7);
  EXPECT_LT(right.y(), 0);
  EXPECT_DOUBLE_EQ(right.y(), -left.y());
  EXPECT_NEAR(right.z(), 0.7 + r.arm.shoulder_above_surface_m, 1e-12);
  EXPECT_DOUBLE_EQ(r.shoulder(Arm::kRight, 5.0).z(), r.arm.max_shoulder_height_m);  // clamped to the lift range
  const Vec2d yr = r.yaw_range_rad(Arm::kRight), yl = r.yaw_range_rad(Arm::kLeft);
  EXPECT_NEAR(yr.x(), 0.0, 1e-12);
  EXPECT_NEAR(yr.y(), M_PI / 2, 1e-12);
  EXPECT_NEAR(yl.x(), -M_PI / 2, 1e-12);
  EXPECT_NEAR(yl.y(), 0.0, 1e-12);
}

// The target's own points and the unlabelled ones in its box are no obstacles; another object's are,
// also inside the box (one standing on the target); and none lower than min_height_m (what a stacked
// target stands on).
TEST(TargetExclusion, KeepsOtherObjectsAndDropsWhatTheTargetStandsOn) {
  TargetExclusion ex;
  ex.label = 3;
  ex.half_extent = Vec2d(0.05, 0.02);
  EXPECT_TRUE(ex.excludes(0.01f, 0.0f, 0.1f, 3));
  EXPECT_TRUE(ex.excludes(0.01f, 0.0f, 0.1f, 0));
  EXPECT_FALSE(ex.excludes(0.01f, 0.0f, 0.1f, 4));
  EXPECT_FALSE(ex.excludes(0.2f, 0.0f, 0.1f, 0));
  EXPECT_TRUE(ex.excludes(0.2f, 0.0f, 0.1f, 3));
  ex.min_height_m = 0.08f;
  EXPECT_TRUE(ex.excludes(0.2f, 0.0f, 0.07f, 4));
  EXPECT_FALSE(ex.excludes(0.2f, 0.0f, 0.09f, 4));
}

// A random organized "cloud" of obstacle points within `half` of the origin in x and y, their
// heights above the plane (every 50th NaN) and labels (every 7th pixel one of three objects').
struct RandomObstacles {
  OrganizedCloud cloud;
  std::vector<float> height;
  std::vector<std::uint16_t> labels;
};
RandomObstacles random_obstacles(int width, int height, float half, std::mt19937_64& rng) {
  RandomObstacles r;
  r.cloud.width = width, r.cloud.height = height;
  std::uniform_real_distribution<float> xy(-half, half), h(-0.05f, 0.8f);
  for (int i = 0; i < r.cloud.size(); ++i) {
    r.cloud.points.emplace_back(xy(rng), xy(rng), 0.0f);
    r.cloud.depth_m.push_back(1.0f);
    r.height.push_back(i % 50 == 0 ? NAN : h(rng));
    r.labels.push_back(std::uint16_t(i % 7 == 0 ? 1 + i % 3 : 0));
  }
  return r;
}

TEST(ObstacleMap, AgreesWithAScanOfEveryPoint) {
  std::mt19937_64 rng(5);
  const RandomObstacles obstacles = random_obstacles(200, 100, 1.0f, rng);
  const OrganizedCloud& cloud = obstacles.cloud;
  const std::vector<float>& height = obstacles.height;
  const std::vector<std::uint16_t>& labels = obstacles.labels;
  ObstacleMap map;
  map.build(cloud.points, height, labels, 0.02, 0.6, Vec2d::Zero(), 0.9, 0.01);
  auto is_obstacle = [&](int i) {
    const Vec3f& p = cloud.points[i];
    if (std::abs(p.x()) >= 0.9 || std::abs(p.y()) >= 0.9) return false;
    return labels[i] > 0 || (height[i] >= 0.02f && height[i] <= 0.6f);
  };
  int kept = 0;
  for (int i = 0; i < cloud.size(); ++i) kept += is_obstacle(i);
  EXPECT_EQ(map.num_points(), kept);
  std::uniform_real_distribution<double> centre(-1.0, 1.0), radius(0.0, 0.05);
  int blocked = 0;
  for (int q = 0; q < 300; ++q) {
    TargetExclusion ex;
    ex.label = std::uint16_t(q % 4);
    ex.centre = Vec2d(centre(rng), centre(rng));
    ex.half_extent = Vec2d(0.05, 0.02);
    if (q % 3 == 0) ex.min_height_m = 0.05f;
    const Vec2d c(centre(rng), centre(rng));
    const double r = radius(rng);
    // A random convex polygon: a triangle, counter-clockwise.
    std::vector<Vec2d> tri{c, c + Vec2d(0.1, radius(rng)), c + Vec2d(radius(rng), 0.1)};
    bool circle_expected = true, polygon_expected = true;
    for (int i = 0; i < cloud.size(); ++i) {
      if (!is_obstacle(i)) continue;
      const Vec3f& p = cloud.points[i];
      if (ex.excludes(p.x(), p.y(), height[i], labels[i])) continue;
      const Vec2d d = Vec2d(p.x(), p.y());
      if ((d - c).squaredNorm() <= r * r) circle_expected = false;
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        const Vec2d& a = tri[k];
        const Vec2d& b = tri[(k + 1) % 3];
        inside = inside && (b.x() - a.x()) * (d.y() - a.y()) - (b.y() - a.y()) * (d.x() - a.x()) >= 0;
      }
      if (inside) polygon_expected = false;
    }
    EXPECT_EQ(map.circle_free(c, r, ex), circle_expected) << "query " << q;
    EXPECT_EQ(map.polygon_free(tri, ex), polygon_expected) << "query " << q;
    blocked += !circle_expected + !polygon_expected;
  }
  EXPECT_GT(blocked, 50);  // the queries exercise both outcomes
  EXPECT_LT(blocked, 550);
}

// Built on a pool (bands of pixels staged on its threads), the map holds the same points in the
// same order as built on one thread, whatever the thread count.
TEST(ObstacleMap, SameMapWhateverTheThreadCount) {
  std::mt19937_64 rng(11);
  const RandomObstacles obstacles = random_obstacles(400, 300, 1.2f, rng);  // enough pixels for several bands
  const OrganizedCloud& cloud = obstacles.cloud;
  const std::vector<float>& height = obstacles.height;
  const std::vector<std::uint16_t>& labels = obstacles.labels;
  std::uniform_real_distribution<float> xy(-1.2f, 1.2f);
  ObstacleMap one;
  one.build(cloud.points, height, labels, 0.02, 0.6, Vec2d(0.1, -0.1), 0.9, 0.01);
  ASSERT_GT(one.num_points(), 10000);
  for (int threads : {2, 3, 7}) {
    ThreadPool pool(threads);
    ObstacleMap many;
    for (int round = 0; round < 2; ++round) {  // the second round reuses the buffers
      many.build(cloud.points, height, labels, 0.02, 0.6, Vec2d(0.1, -0.1), 0.9, 0.01, &pool);
      ASSERT_EQ(many.num_points(), one.num_points()) << threads << " threads";
      int differing = 0;
      for (int k = 0; k < one.num_points(); ++k) {
        const ObstacleMap::Point &a = one.points()[std::size_t(k)], &b = many.points()[std::size_t(k)];
        const bool same_height = a.height == b.height || (std::isnan(a.height) && std::isnan(b.height));
        differing += a.x != b.x || a.y != b.y || !same_height || a.label != b.label;
      }
      EXPECT_EQ(differing, 0) << threads << " threads";
      for (int q = 0; q < 50; ++q) {
        const Vec2d c(xy(rng), xy(rng));
        TargetExclusion ex;
        ex.label = std::uint16_t(q % 4);
        EXPECT_EQ(many.circle_free(c, 0.01, ex), one.circle_free(c, 0.01, ex));
      }
    }
  }
}

// ---- a frame from the user's own segmentation ---------------------------------------------------

// A frame filled by hand, as a user with their own segmentation would: the cloud back-projected
// with core alone, the plane and the objects' pixels from the generated scene's truth, each
// object's shape from perception::ObjectExtractor::describe, no heights (the planner computes them).
struct HandFrame {
  test::RenderedScene view;
  OrganizedCloud cloud;
  perception::SupportPlane plane;
  std::vector<perception::ObjectSegment> objects;
  std::vector<std::uint16_t> labels;

  Frame frame() const {
    Frame f;
    f.width = cloud.width;
    f.height = cloud.height;
    f.points = cloud.points;
    f.labels = labels;
    f.plane = plane;
    f.objects = objects;
    return f;
  }
};

HandFrame hand_frame(sim::Family family, int index) {
  HandFrame h;
  sim::SceneParams params;
  params.robot_at_table = true;
  h.view.scene = sim::generate_scene(family, 2026, index, params);
  h.view.rendering = sim::render(h.view.scene, sim::SensorParams{}, 7);
  const Camera& camera = h.view.scene.camera;
  back_project(h.view.rendering.depth, camera.intrinsics, *camera.T_base_camera, h.cloud);
  h.plane.found = true;
  h.plane.plane.normal = Vec3d::UnitZ();
  h.plane.plane.offset = -h.view.scene.support.height_m;
  h.plane.height_m = h.view.scene.support.height_m;
  h.labels.assign(std::size_t(h.cloud.size()), 0);
  perception::ObjectExtractor describer(perception::ObjectParams{});
  for (const sim::ObjectTruth& truth : h.view.scene.objects) {
    perception::ObjectSegment o;
    o.id = int(h.objects.size()) + 1;
    for (int i = 0; i < h.cloud.size(); ++i)
      if (h.view.rendering.labels[std::size_t(i)] == truth.label && h.cloud.valid(i)) o.pixels.push_back(i);
    if (o.pixels.size() < 50) continue;
    for (int i : o.pixels) h.labels[std::size_t(i)] = std::uint16_t(o.id);
    describer.describe(h.cloud, h.plane.plane, o);
    h.objects.push_back(std::move(o));
  }
  return h;
}

TEST(GraspPlanner, PlansFromAFrameBuiltByHand) {
  int chosen = 0, near_truth = 0;
  for (int index : {1 * 12 + 3, 2 * 12 + 5, 4 * 12 + 1, 6 * 12}) {  // filter box, cup, glue, cloth
    const HandFrame h = hand_frame(sim::Family::kArticle, index);
    ASSERT_EQ(h.objects.size(), 1u) << index;
    GraspPlanner planner;
    planner.set_frame(h.frame());
    const std::vector<ObjectGrasps> plans = planner.plan_all();
    ASSERT_EQ(plans.size(), 1u);
    if (const GraspCandidate* c = plans[0].chosen()) {
      ++chosen;
      const sim::ObjectTruth& truth = h.view.scene.objects[0];  // the grasp is on the object
      near_truth += (c->pose.translation().head<2>() - truth.pose.translation().head<2>()).norm() <
                    truth.footprint_radius() + 0.01;
      EXPECT_GT(c->pose.translation().z(), h.plane.height_m);
      EXPECT_FALSE(plans[0].waypoints.empty());
    }
  }
  EXPECT_EQ(chosen, 4);
  EXPECT_EQ(near_truth, chosen);
}

// Objects planned in parallel on a pool, on obstacles projected on it, get the very plans they get
// one after the other.
TEST(GraspPlanner, SamePlansWhenObjectsArePlannedInParallel) {
  HandFrame h;
  for (int index = 0; h.objects.size() < 4; ++index) h = hand_frame(sim::Family::kClutter, index);
  GraspPlanner serial, parallel;
  serial.set_frame(h.frame());
  ThreadPool pool(3);
  parallel.set_frame(h.frame(), &pool);  // its obstacles projected on the pool too
  const std::vector<ObjectGrasps> one = serial.plan_all();
  std::vector<ObjectGrasps> many;
  for (int round = 0; round < 2; ++round) {  // the second round reuses the buffers
    parallel.plan_all(many, &pool);
    ASSERT_EQ(many.size(), one.size());
    for (std::size_t k = 0; k < one.size(); ++k) {
      EXPECT_EQ(many[k].object_id, one[k].object_id);
      EXPECT_EQ(many[k].ranked, one[k].ranked);
      EXPECT_EQ(many[k].rejections, one[k].rejections);
      EXPECT_EQ(many[k].reason, one[k].reason);
      ASSERT_EQ(many[k].candidates.size(), one[k].candidates.size());
      for (std::size_t c = 0; c < one[k].candidates.size(); ++c) {
        EXPECT_EQ(many[k].candidates[c].pose.matrix(), one[k].candidates[c].pose.matrix());
        EXPECT_EQ(many[k].candidates[c].score, one[k].candidates[c].score);
      }
    }
  }
}

TEST(GraspPlanner, ALabelledFrameDescribesItsObjectsAsByHand) {
  const HandFrame h = hand_frame(sim::Family::kArticle, 2 * 12 + 5);
  const LabelledFrame labelled(h.cloud.width, h.cloud.height, h.cloud.points, h.labels, h.plane.plane,
                               h.plane.height_m);
  ASSERT_EQ(labelled.objects().size(), h.objects.size());
  EXPECT_EQ(labelled.objects()[0].pixels, h.objects[0].pixels);
  EXPECT_TRUE(labelled.objects()[0].box_pose.isApprox(h.objects[0].box_pose));
  GraspPlanner a, b;
  a.set_frame(h.frame());
  b.set_frame(labelled.view());
  const ObjectGrasps pa = a.plan(0), pb = b.plan(0);
  ASSERT_NE(pa.chosen(), nullptr);
  ASSERT_NE(pb.chosen(), nullptr);
  EXPECT_TRUE(pa.chosen()->pose.isApprox(pb.chosen()->pose));
  EXPECT_THROW(LabelledFrame(3, 3, {}, {}, h.plane.plane), InvalidArgument);
  EXPECT_THROW(
      LabelledFrame(h.cloud.width, h.cloud.height, h.cloud.points, h.labels, perception::Plane{Vec3d::UnitX(), 0}),
      InvalidArgument);
}

TEST(GraspPlanner, KeepsWhatItNeedsOfTheFrame) {
  HandFrame h = hand_frame(sim::Family::kArticle, 1 * 12 + 3);
  GraspPlanner planner;
  planner.set_frame(h.frame());
  const ObjectGrasps before = planner.plan(0);
  ASSERT_NE(before.chosen(), nullptr);
  // The owner reuses its buffers for the next frame: the planner's answer must not change.
  std::fill(h.cloud.points.begin(), h.cloud.points.end(), Vec3f::Zero());
  std::fill(h.labels.begin(), h.labels.end(), std::uint16_t(0));
  h.objects.clear();
  const ObjectGrasps after = planner.plan(0);
  ASSERT_NE(after.chosen(), nullptr);
  EXPECT_TRUE(after.chosen()->pose.isApprox(before.chosen()->pose));
  EXPECT_EQ(after.candidates.size(), before.candidates.size());
}

TEST(GraspPlanner, RefusesAFrameThatDoesNotFitTogether) {
  const HandFrame h = hand_frame(sim::Family::kArticle, 1 * 12 + 3);
  GraspPlanner planner;
  Frame f = h.frame();
  f.width -= 1;
  EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("do not fill its image"), std::string::npos);
  f = h.frame();
  f.labels = View<std::uint16_t>(h.labels.data(), 10);
  EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("label count"), std::string::npos);
  f = h.frame();
  const std::vector<float> few_heights(10, 0.0f);
  f.heights = few_heights;
  EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("heights"), std::string::npos);
  std::vector<perception::ObjectSegment> objects = h.objects;
  objects[0].pixels.push_back(h.cloud.size());
  f = h.frame();
  f.objects = objects;
  EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("outside the image"), std::string::npos);
  objects = h.objects;
  objects[0].id = 0;
  f.objects = objects;
  EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("object id 0"), std::string::npos);
  for (const double base : {-0.01, double(NAN), double(INFINITY)}) {
    objects = h.objects;
    objects[0].base_m = base;
    f.objects = objects;
    EXPECT_NE(error_of([&] { planner.set_frame(f); }).find("base_m"), std::string::npos) << base;
    EXPECT_NE(
        error_of([&] { perception::ObjectExtractor({}).describe(h.cloud, h.plane.plane, objects[0]); }).find("base_m"),
        std::string::npos)
        << base;
  }
  EXPECT_NE(error_of([&] { planner.plan(0); }).find("set_frame"), std::string::npos);  // nothing taken
  perception::ObjectSegment empty;
  EXPECT_NE(
      error_of([&] { perception::ObjectExtractor({}).describe(h.cloud, h.plane.plane, empty); }).find("no pixels"),
      std::string::npos);
}

}  // namespace
}  // namespace tablegrasp::grasping
