// Tracker benchmark: one update with N objects seen from a moving robot (odometry each frame).
#include <benchmark/benchmark.h>

#include <random>

#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::tracking {
namespace {

void BM_TrackerUpdate(benchmark::State& state) {
  const int n = int(state.range(0));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> place(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<Vec3d> world;
  for (int i = 0; i < n; ++i) world.emplace_back(1.2 + place(rng), place(rng), 0.8);
  Pose step = Pose::Identity();
  step.translation() = Vec3d(0.005, 0.002, 0);
  step.linear() = Eigen::AngleAxisd(0.004, Vec3d::UnitZ()).toRotationMatrix();
  Tracker tracker;
  // The camera 1 m up, looking along +x and 30 degrees down: the view tests run for every track.
  Camera camera;
  camera.intrinsics = {640, 480, 525, 525, 319.5, 239.5};
  Pose T_base_camera = Pose::Identity();
  T_base_camera.linear() = Eigen::AngleAxisd(M_PI / 6, Vec3d::UnitY()).toRotationMatrix() *
                           (Mat3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  T_base_camera.translation() = Vec3d(0, 0, 1.0);
  camera.T_base_camera = T_base_camera;
  Pose T_world_base = Pose::Identity();
  std::vector<Detection> detections(n);
  for (auto _ : state) {
    state.PauseTiming();
    T_world_base = T_world_base * step;
    for (int i = 0; i < n; ++i)
      detections[i] = {T_world_base.inverse() * world[i] + Vec3d(noise(rng), noise(rng), noise(rng)),
                       Vec3d(0.08, 0.06, 0.1)};
    state.ResumeTiming();
    benchmark::DoNotOptimize(tracker.update(detections, step, 0.1, &camera).data());
  }
  state.counters["tracks"] = double(tracker.tracks().size());
}
BENCHMARK(BM_TrackerUpdate)->Arg(1)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tablegrasp::tracking
