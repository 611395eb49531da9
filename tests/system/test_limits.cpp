// Limits a user can rely on: absurd but valid inputs finish, with a result or a typed error, in
// bounded time (ctest's timeout) and memory: a 4000 x 3000 frame, 200 objects on one table, a
// tracker fed 10,000 frames, and every stage with parameters at the edges of their ranges.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "common/scenes.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp {
namespace {

using test::render_scene;

// The process's peak resident memory (VmHWM), in MiB.
double peak_memory_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// A rendered frame scaled up by nearest neighbour to width x height, the intrinsics with it.
struct ScaledFrame {
  DepthImage depth;
  Camera camera;
};
ScaledFrame scale_up(const test::RenderedScene& f, int width, int height) {
  const DepthImage& d = f.rendering.depth;
  const View<std::uint16_t> in = d.uint16_data();
  std::vector<std::uint16_t> out(std::size_t(width) * height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      out[std::size_t(v) * width + u] = in[std::size_t(v * d.height() / height) * d.width() + u * d.width() / width];
  ScaledFrame s{DepthImage::from_uint16(width, height, std::move(out), d.depth_scale_m()), f.scene.camera};
  CameraIntrinsics& k = s.camera.intrinsics;
  const double sx = double(width) / d.width(), sy = double(height) / d.height();
  k = {width, height, k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5, (k.cy + 0.5) * sy - 0.5};
  return s;
}

TEST(Limits, A4000x3000FrameIsSegmentedAndPlannedInBoundedMemory) {
  const auto f = render_scene(sim::Family::kTabletop, 5, 0);
  const ScaledFrame big = scale_up(f, 4000, 3000);
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(big.depth, big.camera);
  ASSERT_TRUE(r.plane.found) << r.plane.reason;
  int seen = 0;
  for (const auto& o : f.scene.objects) seen += o.num_valid_pixels >= 200;
  EXPECT_GE(int(r.objects.size()), seen);
  grasping::GraspPlanner planner;
  planner.set_frame(pipeline.grasp_frame());
  int planned = 0;
  for (const auto& g : planner.plan_all()) planned += g.chosen() != nullptr;
  EXPECT_GT(planned, 0);
  // 12 million pixels: the cloud, normals, heights and labels are about 40 bytes a pixel.
  const double peak = peak_memory_mib();
  std::cout << "4000 x 3000: " << r.objects.size() << " objects, peak memory " << peak << " MiB\n";
  EXPECT_LT(peak, 4096.0);
}

TEST(Limits, TwoHundredObjectsOnOneTable) {
  auto f = render_scene(sim::Family::kTabletop, 6, 0, true);
  // A grid of small boxes over the table's middle, 8 cm apart (4 cm gaps).
  sim::Scene& scene = f.scene;
  scene.objects.clear();
  Eigen::AlignedBox2d table;
  for (const Vec2d& p : scene.support.outline) table.extend(p);
  const Vec2d centre = table.center();
  std::uint16_t label = sim::kFirstObjectLabel;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) {
      sim::ObjectTruth o;
      o.label = label++;
      o.type = "box";
      o.dimensions_m = Vec3d(0.03, 0.03, 0.05);
      o.pose = planar_pose(centre.x() + 0.08 * (j - 4.5), centre.y() + 0.08 * (i - 9.5), scene.support.height_m, 0.0);
      Pose box = o.pose;
      box.translation().z() += 0.025;
      o.parts.push_back(sim::Shape::box(box, Vec3d(0.015, 0.015, 0.025), o.label));
      scene.objects.push_back(o);
    }
  sim::SensorParams sensor;
  sensor.noise_free = true;
  const sim::Rendering rendering = sim::render(scene, sensor, 1);
  int visible = 0;
  for (const auto& o : scene.objects) visible += o.num_valid_pixels >= 30;
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(rendering.depth, scene.camera);
  ASSERT_TRUE(r.plane.found) << r.plane.reason;
  std::cout << visible << " boxes visible, " << r.objects.size() << " objects found\n";
  // Not all: boxes hiding most of the table leave a small hull, and those beyond it are lost (the
  // support region from the objects' footprints is issue 14's). The point here is that 200 are handled.
  EXPECT_GE(visible, 100);
  EXPECT_GE(int(r.objects.size()), 50);
  grasping::GraspPlanner planner;
  planner.set_frame(pipeline.grasp_frame());
  EXPECT_EQ(planner.plan_all().size(), r.objects.size());
  tracking::Tracker tracker;
  EXPECT_EQ(tracker.update(tracking::detections_of(r.objects), std::nullopt, 0.1).size(), r.objects.size());
}

// Ten objects that stay and, every frame, up to three that come and go at random places: after
// 10,000 frames the track list stays bounded and the ten keep their identities.
TEST(Limits, TrackerFedTenThousandFrames) {
  tracking::Tracker tracker;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> place(-2.0, 2.0), noise(-0.003, 0.003);
  std::vector<tracking::Detection> stay(10), frame;
  for (int k = 0; k < 10; ++k)
    stay[k] = {Vec3d(1.0 + 0.2 * (k % 5), -0.4 + 0.2 * (k / 5), 0.8), Vec3d(0.06, 0.06, 0.1), 0.0};
  std::vector<int> ids;
  std::size_t most_tracks = 0;
  for (int t = 0; t < 10000; ++t) {
    frame.clear();
    for (const auto& d : stay) frame.push_back({d.position + Vec3d(noise(rng), noise(rng), 0.0), d.extent_m, 0.0});
    for (int extra = int(rng() % 4); extra > 0; --extra)
      frame.push_back({Vec3d(4.0 + 0.5 * place(rng), place(rng), 0.8), Vec3d(0.05, 0.05, 0.05), 0.0});
    const auto& tracks = tracker.update(frame, std::nullopt, 0.1);
    most_tracks = std::max(most_tracks, tracks.size());
    if (t == 10) {
      for (const auto& track : tracks)
        if (track.detection >= 0 && track.detection < 10) ids.push_back(track.id);
    }
  }
  ASSERT_EQ(ids.size(), 10u);
  for (int id : ids) {
    const auto& tracks = tracker.tracks();
    EXPECT_TRUE(std::any_of(tracks.begin(), tracks.end(), [&](const auto& track) { return track.id == id; }))
        << "track " << id << " was lost";
  }
  // Each extra detection starts a track that coasts max_misses frames at most.
  EXPECT_LE(most_tracks, std::size_t(10 + 3 * (tracking::TrackerParams{}.max_misses + 2)));
}

// Every stage at the edges of its parameters' ranges: a result or a typed error, never a crash or
// a hang.
TEST(Limits, ParametersAtTheEdgesOfTheirRanges) {
  const auto f = render_scene(sim::Family::kClutter, 7, 0, false, 160);
  Camera no_pose = f.scene.camera;
  no_pose.T_base_camera.reset();
  struct Edge {
    std::string name;
    std::function<void(PipelineParams&, grasping::GraspParams&)> set;
  };
  const std::vector<Edge> edges = {
      {"normals.smoothing_radius_px=100",
       [](auto& p, auto&) { p.normals.depth_dependent_window = false, p.normals.smoothing_radius_px = 100; }},
      {"normals.smoothing_radius_px=1",
       [](auto& p, auto&) { p.normals.depth_dependent_window = false, p.normals.smoothing_radius_px = 1; }},
      {"normals.smoothing_radius_m=10", [](auto& p, auto&) { p.normals.smoothing_radius_m = 10.0; }},
      {"normals.stride_px=8", [](auto& p, auto&) { p.normals.stride_px = 8; }},
      {"support_plane.max_iterations=100000", [](auto& p, auto&) { p.support_plane.max_iterations = 100000; }},
      {"support_plane.max_tilt_deg=0.1", [](auto& p, auto&) { p.support_plane.max_tilt_deg = 0.1; }},
      {"support_plane.max_tilt_deg=80", [](auto& p, auto&) { p.support_plane.max_tilt_deg = 80; }},
      {"support_plane.score_sample_points=1e9",
       [](auto& p, auto&) { p.support_plane.score_sample_points = 1000000000; }},
      {"support_plane.min_inliers=3", [](auto& p, auto&) { p.support_plane.min_inliers = 3; }},
      {"support_plane.max_distance_m=1e9", [](auto& p, auto&) { p.support_plane.max_distance_m = 1e9; }},
      {"objects.cluster_window_px=10", [](auto& p, auto&) { p.objects.cluster_window_px = 10; }},
      {"objects.cluster_tolerance_m=1e6", [](auto& p, auto&) { p.objects.cluster_tolerance_m = 1e6; }},
      {"objects.min_height_m=1e-9", [](auto& p, auto&) { p.objects.min_height_m = 1e-9; }},
      {"objects.min_points=1", [](auto& p, auto&) { p.objects.min_points = 1, p.objects.min_size_m = 0; }},
      {"objects.fragment_merge_factor=10", [](auto& p, auto&) { p.objects.fragment_merge_factor = 10; }},
      {"max_up_angle_deg=89", [](auto& p, auto&) { p.max_up_angle_deg = 89; }},
      {"grasping.num_side_samples=3600", [](auto&, auto& g) { g.num_side_samples = 3600; }},
      {"grasping.num_side_samples=0", [](auto&, auto& g) { g.num_side_samples = 0; }},
      {"grasping.reach_waypoints=100", [](auto&, auto& g) { g.reach_waypoints = 100; }},
      {"grasping.collision_cell_m=0.002", [](auto&, auto& g) { g.collision_cell_m = 0.002; }},
      {"grasping.collision_cell_m=0.2", [](auto&, auto& g) { g.collision_cell_m = 0.2; }},
      {"grasping.top_voxel_m=0.001", [](auto&, auto& g) { g.top_voxel_m = 0.001, g.object_voxel_m = 0.001; }},
      {"grasping.top_band_m=1", [](auto&, auto& g) { g.top_band_m = 1.0, g.top_voxel_m = 0.5; }},
      {"grasping.cone_opening_deg=170", [](auto&, auto& g) { g.cone_opening_deg = 170; }},
      {"grasping.obstacle_max_height_m=5", [](auto&, auto& g) { g.obstacle_max_height_m = 5; }},
  };
  for (const Edge& edge : edges) {
    SCOPED_TRACE(edge.name);
    PipelineParams params;
    grasping::GraspParams grasp_params;
    edge.set(params, grasp_params);
    for (const Camera* camera : {&f.scene.camera, static_cast<const Camera*>(&no_pose)}) {
      Pipeline pipeline(params);
      const SegmentationResult& r = pipeline.segment(f.rendering.depth, *camera);
      EXPECT_EQ(r.labels.size(), std::size_t(r.width) * r.height);
      grasping::GraspPlanner planner(grasping::RobotParams::cosero(), grasp_params);
      planner.set_frame(pipeline.grasp_frame());
      for (const auto& g : planner.plan_all()) EXPECT_TRUE(g.chosen() != nullptr || !g.reason.empty());
    }
  }
}

}  // namespace
}  // namespace tablegrasp
