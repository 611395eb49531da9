// The ROS node's own cost per frame, without a roscore: FrameProcessor on a generated 640x480
// tabletop frame with five objects (the frame of bench/bench_segmentation.cpp), against the
// library's segmentation and tracking of the same frame in the same run. The node's part is
// converting the messages, filling the outputs and serializing them (what publish() does per
// subscriber). Run: build/ros/tablegrasp_ros_bench --benchmark_repetitions=10
//   --benchmark_report_aggregates_only=true   (docs/benchmarks.md)
#include <benchmark/benchmark.h>
#include <ros/serialization.h>

#include <chrono>
#include <cmath>

#include "node.hpp"
#include "ros_convert.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/tracking/detections.hpp"

namespace tablegrasp::ros_bridge {
namespace {

struct Frame {
  DepthImage depth;
  Camera camera;
  sensor_msgs::Image image;
  sensor_msgs::CameraInfo info;
};

const Frame& frame() {
  static Frame f;  // benchmark fixture only
  if (f.image.data.empty()) {
    for (std::uint64_t seed = 1;; ++seed) {
      sim::Scene scene = sim::generate_scene(sim::Family::kTabletop, seed, 0, sim::SceneParams{});
      if (scene.objects.size() != 5) continue;
      f.depth = sim::render(scene, sim::SensorParams{}, seed).depth;
      f.camera = scene.camera;
      break;
    }
    image_from_depth(f.depth, f.image);
    info_from_camera(f.camera.intrinsics, f.info);
    f.image.header.frame_id = f.info.header.frame_id = "camera";
  }
  return f;
}

template <class M>
std::size_t serialized_size(const M& message) {
  return ros::serialization::serializeMessage(message).num_bytes;
}

// The baseline: what the node calls the library for, on the same frame.
void BM_LibraryFrame(benchmark::State& state) {
  const Frame& f = frame();
  Pipeline pipeline;
  tracking::Tracker tracker;
  std::vector<tracking::Detection> detections;
  for (auto _ : state) {
    const SegmentationResult& r = pipeline.segment(f.depth, f.camera);
    tracking::detections_of(r.objects, detections);
    benchmark::DoNotOptimize(tracker.update(detections, std::nullopt, NAN, &f.camera).size());  // NaN: frame_period_s
  }
}
BENCHMARK(BM_LibraryFrame)->Unit(benchmark::kMillisecond);

// The node on the frame, one call per iteration, each stamped a tracker frame period after the last.
struct NodeRun {
  FrameProcessor processor{NodeOptions{}, LibraryParams{}};
  sensor_msgs::Image image = frame().image;
  sensor_msgs::CameraInfo info = frame().info;
  double t = 1.0;

  // One frame, its three outputs serialized (what publish() does per subscriber); returns the
  // seconds spent serializing.
  double step() {
    FramePoses poses;
    poses.T_base_camera = frame().camera.T_base_camera;
    image.header.stamp = info.header.stamp = ros::Time(t += tracking::TrackerParams{}.frame_period_s);
    processor.process_depth(image, info, poses);
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(serialized_size(processor.table()) + serialized_size(processor.objects()) +
                             serialized_size(processor.tracks()));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
};

// The node's whole frame: messages in, the library, messages out and serialized.
void BM_NodeFrame(benchmark::State& state) {
  NodeRun run;
  for (auto _ : state) run.step();
}
BENCHMARK(BM_NodeFrame)->Unit(benchmark::kMillisecond);

// Only the node's part of that frame (manual time: conversion, filling, serializing).
void BM_NodeOverhead(benchmark::State& state) {
  NodeRun run;
  for (auto _ : state) {
    const double serializing_s = run.step();
    const FrameTimings& timings = run.processor.timings();
    state.SetIterationTime(serializing_s + (timings.conversion_ms + timings.messages_ms) * 1e-3);
  }
}
// Fixed iterations: the manual time is a small part of each iteration's real time.
BENCHMARK(BM_NodeOverhead)->UseManualTime()->Iterations(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tablegrasp::ros_bridge

BENCHMARK_MAIN();
