// Grasp planning benchmarks at 640x480: one object (sampling, filtering, ranking) on each of the
// article's eight objects, the per-frame obstacle projection, and a whole frame with ten objects.
// The baseline, measured in the same run: the same candidates' collision regions tested by a scan
// of every obstacle point (what the grid replaces). Run: build/bench/tablegrasp_bench
//   --benchmark_filter=Grasp --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp::grasping {
namespace {

// A segmented frame kept for the benchmarks (fixtures only; the library has no statics).
struct SegmentedFrame {
  Pipeline pipeline;
  const SegmentationResult* result = nullptr;
};

SegmentedFrame& segmented(sim::Family family, int index, bool at_table) {
  static std::map<std::pair<int, int>, std::unique_ptr<SegmentedFrame>> frames;
  auto& slot = frames[{int(family), index}];
  if (slot) return *slot;
  sim::SceneParams params;
  params.robot_at_table = at_table;
  sim::Scene scene = sim::generate_scene(family, 2026, index, params);
  const sim::Rendering r = sim::render(scene, sim::SensorParams{}, 7);
  slot = std::make_unique<SegmentedFrame>();
  slot->result = &slot->pipeline.segment(r.depth, scene.camera);
  return *slot;
}

// The tabletop scene (robot at the table) with the most objects among the first few.
SegmentedFrame& ten_objects() {
  int best = 0;
  std::size_t most = 0;
  for (int index = 0; index < 40; ++index) {
    sim::SceneParams params;
    params.robot_at_table = true;
    const std::size_t n = sim::generate_scene(sim::Family::kTabletop, 2026, index, params).objects.size();
    if (n > most) most = n, best = index;
  }
  return segmented(sim::Family::kTabletop, best, true);
}

// Article scene: object range(0) of the eight at orientation step 1.
void BM_GraspPlanObject(benchmark::State& state) {
  SegmentedFrame& f = segmented(sim::Family::kArticle, int(state.range(0)) * 12 + 1, false);
  GraspPlanner planner;
  planner.set_frame(f.pipeline.grasp_frame());
  // The largest segment (a cup's handle may come out as a fragment of its own).
  int largest = 0;
  for (int i = 0; i < int(f.result->objects.size()); ++i)
    if (f.result->objects[i].pixels.size() > f.result->objects[largest].pixels.size()) largest = i;
  std::size_t feasible = 0, candidates = 0;
  for (auto _ : state) {
    const ObjectGrasps plan = planner.plan(largest);
    feasible = plan.ranked.size(), candidates = plan.candidates.size();
  }
  state.SetLabel(sim::article_object_types()[std::size_t(state.range(0))]);
  state.counters["candidates"] = double(candidates);
  state.counters["feasible"] = double(feasible);
}
BENCHMARK(BM_GraspPlanObject)->DenseRange(0, 7)->Unit(benchmark::kMicrosecond);

void BM_GraspObstacleMap(benchmark::State& state) {
  SegmentedFrame& f = ten_objects();
  GraspPlanner planner;
  for (auto _ : state) planner.set_frame(f.pipeline.grasp_frame());
  state.counters["obstacle_points"] = double(planner.obstacles().num_points());
}
BENCHMARK(BM_GraspObstacleMap)->Unit(benchmark::kMicrosecond);

void BM_GraspPlanFrame(benchmark::State& state) {
  SegmentedFrame& f = ten_objects();
  GraspPlanner planner;
  for (auto _ : state) {
    planner.set_frame(f.pipeline.grasp_frame());
    benchmark::DoNotOptimize(planner.plan_all().size());
  }
  state.counters["objects"] = double(f.result->objects.size());
}
BENCHMARK(BM_GraspPlanFrame)->Unit(benchmark::kMicrosecond);

// Collision tests of one object's candidates: through the grid (range 1) or the baseline scan of
// every obstacle point (range 0).
void BM_GraspCollisionTests(benchmark::State& state) {
  SegmentedFrame& f = ten_objects();
  GraspPlanner planner;
  planner.set_frame(f.pipeline.grasp_frame());
  const perception::ObjectSegment& object = f.result->objects[0];
  const ObjectGrasps plan = planner.plan(0);
  const TargetExclusion exclude = planner.target_exclusion(object);
  std::vector<GraspPlanner::CollisionRegions> regions;
  for (const GraspCandidate& c : plan.candidates) regions.push_back(planner.collision_regions(c));
  const bool grid = state.range(0) == 1;
  const auto points = planner.obstacles().points();
  auto scan_free = [&](auto inside) {
    for (const auto& p : points)
      if (inside(Vec2d(p.x, p.y)) && !exclude.excludes(p.x, p.y, p.height, p.label)) return false;
    return true;
  };
  int free = 0;
  for (auto _ : state) {
    free = 0;
    for (const auto& r : regions) {
      if (grid) {
        free += planner.obstacles().circle_free(r.grasp, r.gripper_radius, exclude) &&
                planner.obstacles().polygon_free(r.forearm, exclude) &&
                planner.obstacles().circle_free(r.shoulder, r.shoulder_radius, exclude);
      } else {
        auto in_circle = [](const Vec2d& c, double radius) {
          return [=](const Vec2d& p) { return (p - c).squaredNorm() <= radius * radius; };
        };
        auto in_polygon = [&](const Vec2d& p) {
          for (std::size_t i = 0; i < r.forearm.size(); ++i) {
            const Vec2d& a = r.forearm[i];
            const Vec2d& b = r.forearm[(i + 1) % r.forearm.size()];
            if ((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()) < 0) return false;
          }
          return true;
        };
        free += scan_free(in_circle(r.grasp, r.gripper_radius)) && scan_free(in_polygon) &&
                scan_free(in_circle(r.shoulder, r.shoulder_radius));
      }
    }
  }
  state.SetLabel(grid ? "grid" : "baseline: scan all points");
  state.counters["candidates"] = double(regions.size());
  state.counters["free"] = free;
}
BENCHMARK(BM_GraspCollisionTests)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tablegrasp::grasping
