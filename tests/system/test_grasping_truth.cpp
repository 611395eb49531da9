// Grasp planning on the pipeline's segmentation of generated scenes, every chosen grasp checked
// against the true shapes (eval::check_grasp): the article's table and shelf protocols on fixed
// subsets, random tables, the gripper frame and waypoints, determinism, and "no grasp, and why".
#include <gtest/gtest.h>

#include <memory>
#include <set>

#include "common/scenes.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/eval/grasp_check.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::grasping {
namespace {

using test::error_of;

// One scene run end to end: rendered, segmented, planned; each true object's trial checked.
struct Run {
  sim::Scene scene;
  sim::Rendering rendering;
  Pipeline pipeline;
  const SegmentationResult* segmentation = nullptr;  // the pipeline's
  GraspPlanner planner;
  std::vector<ObjectGrasps> plans;
  std::vector<eval::GraspTrial> trials;
};

void run_scene(Run& run) {
  run.rendering = sim::render(run.scene, sim::SensorParams{}, run.scene.seed * 7919 + std::uint64_t(run.scene.index));
  const SegmentationResult& seg = run.pipeline.segment(run.rendering.depth, run.scene.camera);
  run.segmentation = &seg;
  run.planner.set_frame(run.pipeline.grasp_frame());
  run.plans = run.planner.plan_all();
  run.trials = eval::grasp_trials(run.scene, run.rendering.labels, seg, run.plans, run.planner.robot());
}

std::unique_ptr<Run> run_generated(sim::Family family, int index, bool at_table = false, std::uint64_t seed = 2026) {
  auto run = std::make_unique<Run>();
  sim::SceneParams params;
  params.robot_at_table = at_table;
  run->scene = sim::generate_scene(family, seed, index, params);
  run_scene(*run);
  return run;
}

// The article scene's object replaced by `parts` (label 2) and rendered again.
std::unique_ptr<Run> run_with_object(int index, const std::string& type, const Vec3d& dimensions,
                                     const std::vector<sim::Shape>& extra_parts, const Vec2d& offset = Vec2d::Zero()) {
  auto run = std::make_unique<Run>();
  run->scene = sim::generate_scene(sim::Family::kArticle, 2026, index, sim::SceneParams{});
  sim::ObjectTruth& o = run->scene.objects.at(0);
  o.pose.translation().head<2>() += offset;
  o.type = type;
  o.dimensions_m = dimensions;
  o.parts.clear();
  Pose T = o.pose;
  T.translation().z() += dimensions.z() / 2;
  o.parts.push_back(sim::Shape::box(T, dimensions / 2, o.label));
  for (const auto& p : extra_parts) run->scene.environment.push_back(p);
  run_scene(*run);
  return run;
}

// The article's table protocol on two orientations per object: every grasp checked plausible, of
// the type its Table 1 reports (the tea box either).
TEST(GraspPlanner, ArticleObjectsGetPlausibleGraspsOfTheArticlesType) {
  const std::set<std::string> side{"filter_box", "cup", "glue"}, top{"banana", "bowl", "cloth", "pen"};
  for (int object = 0; object < 8; ++object)
    for (int step : {2, 7}) {
      const auto run = run_generated(sim::Family::kArticle, object * 12 + step);
      ASSERT_EQ(run->trials.size(), 1u);
      const eval::GraspTrial& t = run->trials[0];
      SCOPED_TRACE(t.object_type + " step " + std::to_string(step));
      ASSERT_TRUE(t.has_grasp) << t.no_grasp_reason;
      EXPECT_TRUE(t.check.plausible) << t.check.failure;
      if (side.count(t.object_type)) {
        EXPECT_EQ(t.grasp_type, GraspType::kSide);
      }
      if (top.count(t.object_type)) {
        EXPECT_EQ(t.grasp_type, GraspType::kTop);
      }
    }
}

// Shelf corners: whatever the planner chooses clears the walls; an orientation without a grasp
// says so.
TEST(GraspPlanner, ShelfCornerGraspsNeverRunIntoTheWalls) {
  int grasps = 0;
  for (int index : {0, 5, 13, 18, 24, 31, 40, 47, 50, 59, 77, 90}) {
    const auto run = run_generated(sim::Family::kShelf, index);
    for (const auto& t : run->trials) {
      if (!t.has_grasp) {
        EXPECT_FALSE(t.no_grasp_reason.empty());
        continue;
      }
      ++grasps;
      EXPECT_TRUE(t.check.plausible) << "shelf " << index << " " << t.object_type << ": " << t.check.failure;
    }
  }
  EXPECT_GE(grasps, 9);
}

TEST(GraspPlanner, RandomTablesChosenGraspsArePlausible) {
  int grasps = 0, plausible = 0;
  for (int index = 0; index < 12; ++index)
    for (sim::Family family : {sim::Family::kTabletop, sim::Family::kClutter}) {
      const auto run = run_generated(family, index, true);
      for (const auto& t : run->trials)
        if (t.has_grasp) ++grasps, plausible += t.check.plausible;
    }
  EXPECT_GE(grasps, 20);
  EXPECT_GE(plausible, 0.95 * grasps) << plausible << " of " << grasps;
}

// An object standing on another one is grasped above the top it stands on: every side grasp's
// fingers there, every top grasp's tips too. Side grasps were placed over the table, on the lower
// object, before its base was known.
TEST(GraspPlanner, AnObjectOnAnotherIsGraspedAboveIt) {
  int stacked = 0, side = 0;
  for (int index = 0; index < 10; ++index) {
    const auto run = run_generated(sim::Family::kStacked, index);
    const SegmentationResult& r = *run->segmentation;
    const double half_fingers = run->planner.robot().gripper.gripper_height_m / 2;
    for (std::size_t k = 0; k < r.objects.size(); ++k) {
      const perception::ObjectSegment& o = r.objects[k];
      if (o.base_m < 0.01) continue;
      ++stacked;
      const double lower_top = r.plane.plane.height_at(o.box_pose.translation().head<2>()) + o.base_m;
      for (const GraspCandidate& c : run->plans.at(k).candidates) {
        const double z = c.pose.translation().z();
        if (c.type == GraspType::kSide) {
          ++side;
          EXPECT_GE(z, lower_top + half_fingers - 1e-6) << "scene " << index << ", object " << o.id;
        } else {
          EXPECT_GT(z, lower_top) << "scene " << index << ", object " << o.id;
        }
      }
    }
  }
  EXPECT_GE(stacked, 8);
  EXPECT_GT(side, 0);
}

// Boxes on boxes and side by side: every chosen grasp plausible. Half were not while a thing
// standing on the target, inside its footprint, was no obstacle (a lower box's top grasp closed on
// the strip of its top beside the thing, a finger coming down into it).
TEST(GraspPlanner, StackedTablesChosenGraspsArePlausible) {
  int grasps = 0, plausible = 0;
  for (int index = 0; index < 20; ++index) {
    const auto run = run_generated(sim::Family::kStacked, index);
    for (const auto& t : run->trials)
      if (t.has_grasp) ++grasps, plausible += t.check.plausible;
  }
  EXPECT_GE(grasps, 5);
  EXPECT_EQ(plausible, grasps);
}

TEST(GraspPlanner, GripperFrameAndWaypointsFollowTheMotionPrimitives) {
  // A cup (side grasp), a banana (top grasp, pitched) and a pen (top grasp, straight down: too low
  // for the pitched fingers to reach its middle).
  for (int index : {3 * 12 + 4, 0 * 12 + 4, 7 * 12 + 4}) {
    const auto run = run_generated(sim::Family::kArticle, index);
    const GraspCandidate* c = run->plans.at(0).chosen();
    ASSERT_NE(c, nullptr);
    const Mat3d R = c->pose.linear();
    EXPECT_NEAR((R.col(0).cross(R.col(1)) - R.col(2)).norm(), 0.0, 1e-9);  // z = x cross y
    EXPECT_NEAR(R.col(1).z(), 0.0, 1e-9);                                  // closing axis horizontal
    const double pitch = rad_to_deg(std::asin(-R.col(0).z()));
    EXPECT_NEAR(pitch, c->type == GraspType::kSide ? 0.0 : index == 7 * 12 + 4 ? 90.0 : 45.0, 1e-6);
    const double yaw = std::atan2(-R.col(1).x(), R.col(1).y());  // the closing axis is the yaw's +90 degrees
    const Vec2d range = run->planner.robot().yaw_range_rad(c->arm);
    EXPECT_GE(yaw, range.x() - 1e-9);
    EXPECT_LE(yaw, range.y() + 1e-9);
    const std::vector<Waypoint>& w = run->plans[0].waypoints;
    std::vector<std::string> names;
    for (const auto& p : w) names.emplace_back(p.name);
    std::vector<std::string> expected{"start", "reach", "reach", "reach", "pre_grasp"};
    if (c->type == GraspType::kTop) expected.push_back("pre_grasp_pitched");
    for (const char* n : {"grasp", "close", "lift", "retreat"}) expected.push_back(n);
    EXPECT_EQ(names, expected);
    // Reaching keeps the gripper level, the yaw turning smoothly from the rest pose's to the grasp's.
    double last_yaw = 0.0;
    for (std::size_t k = 0; k < 5; ++k) {
      const Vec3d xk = w[k].pose.linear().col(0);
      EXPECT_NEAR(xk.z(), 0.0, 1e-9);
      const double yk = std::atan2(xk.y(), xk.x());
      EXPECT_LE(std::abs(yk), std::abs(yaw) + 1e-9);
      EXPECT_GE(std::abs(yk), std::abs(last_yaw) - 1e-9);
      last_yaw = yk;
    }
    EXPECT_NEAR(last_yaw, yaw, 1e-9);
    EXPECT_TRUE(w[4].pose.translation().isApprox(c->pre_grasp.translation()));
    const Waypoint& close = *std::find_if(w.begin(), w.end(), [](const Waypoint& p) { return p.name == "close"; });
    EXPECT_TRUE(close.pose.isApprox(c->pose));
    EXPECT_NEAR(close.opening_m, c->width_m, 1e-12);
    if (c->type == GraspType::kSide) {
      // The pre-grasp is behind the grasp along the approach, at the same height.
      const Vec3d back = c->pose.translation() - c->pre_grasp.translation(), x = R.col(0);
      EXPECT_GT(back.dot(x), run->planner.params().pre_grasp_distance_m - 1e-9);
      EXPECT_NEAR(back.normalized().dot(x), 1.0, 1e-9);
    } else {
      EXPECT_NEAR(c->pre_grasp.translation().z() - c->pose.translation().z(),
                  run->planner.params().pre_grasp_distance_m, run->planner.params().top_grasp_depth_m + 0.02);
    }
  }
}

TEST(GraspPlanner, SameFrameSamePlan) {
  const auto run = run_generated(sim::Family::kClutter, 3, true);
  const std::vector<ObjectGrasps> again = run->planner.plan_all();
  ASSERT_EQ(again.size(), run->plans.size());
  for (std::size_t i = 0; i < again.size(); ++i) {
    ASSERT_EQ(again[i].ranked, run->plans[i].ranked);
    ASSERT_EQ(again[i].candidates.size(), run->plans[i].candidates.size());
    for (std::size_t k = 0; k < again[i].candidates.size(); ++k)
      EXPECT_TRUE(again[i].candidates[k].pose.isApprox(run->plans[i].candidates[k].pose, 0.0));
  }
}

// The grasp check is not a rubber stamp: a plausible grasp moved off the object, or turned so the
// fingers cut into it, fails.
TEST(GraspCheck, RejectsGraspsOffTheObjectOrCuttingIntoIt) {
  const auto run = run_generated(sim::Family::kArticle, 1 * 12 + 3);  // the filter box, side grasp
  const eval::GraspTrial& t = run->trials.at(0);
  ASSERT_TRUE(t.check.plausible) << t.check.failure;
  const GraspCandidate chosen = *run->plans[0].chosen();
  GraspCandidate moved = chosen;
  moved.pose.translation() += Vec3d(0.0, 0.2, 0.0);
  moved.pre_grasp.translation() += Vec3d(0.0, 0.2, 0.0);
  EXPECT_FALSE(eval::check_grasp(run->scene, t.truth_index, moved, run->planner.robot()).plausible);
  // Closing across the box's long side (0.14 m) cannot fit the 0.11 m opening.
  const sim::ObjectTruth& box = run->scene.objects[t.truth_index];
  GraspCandidate across = chosen;
  const Vec3d minor = box.pose.linear().col(1);
  const double yaw = std::atan2(minor.y(), minor.x());
  across.pose.linear() = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix();
  across.pose.translation() =
      box.pose.translation() + Vec3d(0, 0, chosen.pose.translation().z() - box.pose.translation().z());
  across.pre_grasp = across.pose;
  across.pre_grasp.translation() -= 0.15 * across.pose.linear().col(0);
  const eval::GraspCheck check = eval::check_grasp(run->scene, t.truth_index, across, run->planner.robot());
  EXPECT_FALSE(check.plausible);
  EXPECT_NE(check.failure.find("wider"), std::string::npos) << check.failure;
}

TEST(GraspPlanner, NoGraspSaysWhy) {
  // Too wide every way for the gripper: 0.3 x 0.25 x 0.1 m.
  {
    const auto run = run_with_object(1, "wide_box", Vec3d(0.3, 0.25, 0.1), {});
    ASSERT_EQ(run->plans.size(), 1u);
    const ObjectGrasps& p = run->plans[0];
    EXPECT_EQ(p.chosen(), nullptr);
    EXPECT_NE(p.reason.find("width"), std::string::npos) << p.reason;
    EXPECT_GT(p.rejections[std::size_t(Rejection::kWidth)], 0);
  }
  // Out of reach: the same object type on a table 2.5 m away.
  {
    const auto run = run_generated(sim::Family::kFarTable, 1);
    ASSERT_FALSE(run->plans.empty());
    int out_of_reach = 0;
    for (const ObjectGrasps& p : run->plans) {
      EXPECT_EQ(p.chosen(), nullptr);
      EXPECT_FALSE(p.reason.empty());
      out_of_reach += p.rejections[std::size_t(Rejection::kReach)];
    }
    EXPECT_GT(out_of_reach, 0);
  }
  // Boxed in: a graspable box with walls close around it on every side.
  {
    const auto base = run_generated(sim::Family::kArticle, 1 * 12);
    const Pose at = base->scene.objects.at(0).pose;
    std::vector<sim::Shape> walls;
    for (int k = 0; k < 4; ++k) {
      const double a = k * M_PI / 2;
      Pose T = at;
      T.translation() += Vec3d(0.12 * std::cos(a), 0.12 * std::sin(a), 0.1);
      T.linear() = Eigen::AngleAxisd(a, Vec3d::UnitZ()).toRotationMatrix();
      walls.push_back(sim::Shape::box(T, Vec3d(0.005, 0.15, 0.1), 0));
    }
    const auto run = run_with_object(1 * 12, "boxed_in", Vec3d(0.06, 0.06, 0.1), walls);
    const eval::GraspTrial& t = run->trials.at(0);  // the walls on the table are segments too
    ASSERT_TRUE(t.detected);
    const ObjectGrasps& p = *std::find_if(run->plans.begin(), run->plans.end(),
                                          [&](const ObjectGrasps& g) { return g.object_id == t.segment_id; });
    EXPECT_EQ(p.chosen(), nullptr) << "boxed-in object got a grasp";
    EXPECT_GT(p.rejections[std::size_t(Rejection::kGripperCollision)] +
                  p.rejections[std::size_t(Rejection::kForearmCollision)],
              0);
  }
  // Empty scenes: nothing to plan, no crash; asking for an object that is not there is an error.
  for (sim::Family family : {sim::Family::kEmptyTable, sim::Family::kNoTable}) {
    const auto run = run_generated(family, 0);
    EXPECT_TRUE(run->plans.empty());
    EXPECT_NE(error_of([&] { run->planner.plan(0); }).find("no object at index 0"), std::string::npos);
  }
  GraspPlanner fresh;
  EXPECT_NE(error_of([&] { fresh.plan(0); }).find("set_frame"), std::string::npos);
}

}  // namespace
}  // namespace tablegrasp::grasping
