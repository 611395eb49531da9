// The whole loop a robot runs per frame, at 640x480 on a table with ten objects: segment, track,
// and plan a grasp for every object (obstacle map included), with the split per step. Four noisy
// renderings of the scene take turns, as a standing robot sees it. Run: build/bench/tablegrasp_bench
//   --benchmark_filter=Loop --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "median.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/perception/clustering.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp {
namespace {

using bench::median;

struct LoopScene {
  sim::Scene scene;
  std::vector<DepthImage> frames;
};

// The first generated tabletop scene (robot at the table) with ten objects.
const LoopScene& ten_object_scene() {
  static LoopScene s;  // benchmark fixture only; the library has no statics
  if (!s.frames.empty()) return s;
  sim::SceneParams params;
  params.robot_at_table = true;
  for (int index = 0;; ++index) {
    s.scene = sim::generate_scene(sim::Family::kTabletop, 2026, index, params);
    if (s.scene.objects.size() == 10) break;
  }
  for (std::uint64_t noise = 1; noise <= 4; ++noise) s.frames.push_back(sim::render(s.scene, {}, noise).depth);
  return s;
}

void BM_Loop(benchmark::State& state) {
  const LoopScene& s = ten_object_scene();
  PipelineParams params;
  params.threads = int(state.range(1));
  Pipeline pipeline(params);
  tracking::Tracker tracker;
  grasping::GraspPlanner planner;
  grasping::Frame frame;
  std::vector<tracking::Detection> detections;
  std::vector<grasping::ObjectGrasps> plans;
  std::vector<double> segment_ms, track_ms, plan_ms, normals_ms, plane_ms, objects_ms;
  std::vector<double> objects, planned;  // per frame: the four renderings differ
  std::size_t k = 0;
  for (auto _ : state) {
    Stopwatch clock;
    const SegmentationResult& r = pipeline.segment(s.frames[k++ % s.frames.size()], s.scene.camera);
    segment_ms.push_back(clock.elapsed_ms());
    normals_ms.push_back(r.timing.normals_ms);
    plane_ms.push_back(r.timing.plane_ms);
    objects_ms.push_back(r.timing.objects_ms);
    clock.restart();
    tracking::detections_of(r.objects, detections);
    tracker.update(detections, Pose::Identity(), 1.0 / 30, &s.scene.camera);
    track_ms.push_back(clock.elapsed_ms());
    clock.restart();
    pipeline.grasp_frame(frame);
    planner.set_frame(frame, &pipeline.thread_pool());
    planner.plan_all(plans, &pipeline.thread_pool());
    plan_ms.push_back(clock.elapsed_ms());
    objects.push_back(double(r.objects.size()));
    planned.push_back(double(std::count_if(plans.begin(), plans.end(), [](const auto& p) { return p.chosen(); })));
  }
  state.counters["segment_ms"] = median(segment_ms);
  state.counters["normals_ms"] = median(normals_ms);  // the segmentation's larger stages, within segment_ms
  state.counters["plane_ms"] = median(plane_ms);
  state.counters["objects_ms"] = median(objects_ms);
  state.counters["track_ms"] = median(track_ms);
  state.counters["plan_ms"] = median(plan_ms);
  state.counters["objects"] = median(objects);  // medians over the frames, as the times
  state.counters["planned"] = median(planned);
}
// Arguments: width (640), threads.
BENCHMARK(BM_Loop)->Args({640, 1})->Args({640, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The clustering alone on the loop's frame, the ten objects' pixels its candidates (the objects
// stage's largest step), on range(0) threads.
void BM_LoopClustering(benchmark::State& state) {
  const LoopScene& s = ten_object_scene();
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(s.frames[0], s.scene.camera);
  std::vector<std::uint8_t> mask(r.labels.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = r.labels[i] != 0;
  const perception::ObjectParams& p = pipeline.params().objects;
  const perception::OrganizedClustering::Tolerance tolerance{p.cluster_tolerance_m, p.cluster_tolerance_per_m2,
                                                             p.cluster_tolerance_per_px, s.scene.camera.intrinsics.fx};
  ThreadPool pool(int(state.range(0)));
  perception::OrganizedClustering clustering;
  std::vector<std::vector<int>> clusters;
  int found = 0;
  for (auto _ : state)
    found = clustering.cluster(pipeline.cloud(), mask, tolerance, p.min_points, p.cluster_window_px, clusters, nullptr,
                               &pool);
  state.counters["clusters"] = found;
}
BENCHMARK(BM_LoopClustering)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tablegrasp
