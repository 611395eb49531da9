// Steady state: once a stream of same-sized frames has been seen, Pipeline::segment,
// GraspPlanner::set_frame/plan and Tracker::update allocate nothing. The global allocator of this
// executable counts every allocation while a Counting scope is open (its own executable: the
// replaced operator new must not change the other tests).
#include <gtest/gtest.h>

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define __SANITIZE_ADDRESS__ 1
#endif
#endif

#include "common/scenes.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

std::atomic<bool> g_tracing{false};  // TABLEGRASP_TRACE_ALLOCATIONS=1: where each counted one comes from

void count_allocation() {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_tracing.exchange(false)) {  // off while printing: backtrace() may allocate
    void* frames[12];
    const int n = backtrace(frames, 12);
    backtrace_symbols_fd(frames, n, 2);
    write(2, "--\n", 3);
    g_tracing = true;
  }
}

// operator new on malloc, counted there (here under AddressSanitizer, and aligned ones).
void* counted_allocation(std::size_t size, std::size_t alignment = 0) {
  if (size == 0) size = 1;
  void* p = nullptr;
  if (alignment > alignof(std::max_align_t)) {
    count_allocation();
    p = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
  } else {
#if defined(__SANITIZE_ADDRESS__)
    count_allocation();
#endif
    p = std::malloc(size);
  }
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

// Counts the allocations made while it lives.
class Counting {
 public:
  // `trace`: print where each allocation comes from when TABLEGRASP_TRACE_ALLOCATIONS is set.
  explicit Counting(bool trace = false) {
    g_allocations = 0;
    g_tracing = trace && std::getenv("TABLEGRASP_TRACE_ALLOCATIONS") != nullptr;
    g_counting = true;
  }
  ~Counting() { stop(); }
  void stop() { g_counting = g_tracing = false; }
  long allocations() const { return g_allocations.load(); }
};

}  // namespace

// malloc too (nanoflann's pool, C libraries): glibc's own entry points underneath. Not under
// AddressSanitizer, whose runtime owns malloc; operator new is still counted there.
#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(p, size);
}
}
#endif

void* operator new(std::size_t size) { return counted_allocation(size); }
void* operator new[](std::size_t size) { return counted_allocation(size); }
void* operator new(std::size_t size, std::align_val_t a) { return counted_allocation(size, std::size_t(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return counted_allocation(size, std::size_t(a)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_allocation(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept { return operator new(size, t); }
// Every operator new above takes its memory from malloc, so free is the match. GCC, inlining gtest's
// test factory under the sanitizers, sees a new-expression meet this free and warns.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace tablegrasp {
namespace {

// A robot watching one table: the same scene seen with fresh sensor noise every frame, so object
// sizes, point counts and candidate numbers change a little from frame to frame.
struct Stream {
  explicit Stream(sim::Family family, std::uint64_t seed, int index, int width = 640) {
    f = test::render_scene(family, seed, index, false, width);
  }
  const DepthImage& frame(int k) {
    rendering = sim::render(f.scene, sim::SensorParams{}, 1000 + std::uint64_t(k));
    return rendering.depth;
  }
  test::RenderedScene f;
  sim::Rendering rendering;
};

struct Family {
  sim::Family family;
  int width;
};

class SteadyState : public ::testing::TestWithParam<Family> {};

// A frame that brings more objects (or tracks) than any before may grow a buffer: it is not
// counted, and most frames must be counted.
TEST_P(SteadyState, SegmentPlanAndTrackAllocateNothingAfterTheFirstFrame) {
  const Family p = GetParam();
  constexpr int kFrames = 8;  // after the first
  int total_planned = 0;
  for (int scene = 0; scene < 2; ++scene) {
    Stream stream(p.family, 77, scene, p.width);
    const Camera& camera = stream.f.scene.camera;
    Pipeline pipeline;
    grasping::GraspPlanner planner;
    tracking::Tracker tracker;
    std::vector<tracking::Detection> detections;
    grasping::ObjectGrasps grasps;
    grasping::Frame frame;
    long segment_allocations = 0, plan_allocations = 0, track_allocations = 0;
    int counted_frames = 0, counted_track_frames = 0, planned = 0;
    std::size_t most_objects = 0, most_tracks = 0;
    for (int k = 0; k <= kFrames; ++k) {
      const DepthImage& depth = stream.frame(k);
      Counting segmenting(k > 0);
      const SegmentationResult& r = pipeline.segment(depth, camera);
      const long segment = segmenting.allocations();
      segmenting.stop();
      ASSERT_TRUE(r.plane.found) << r.plane.reason;
      Counting planning(k > 0);
      pipeline.grasp_frame(frame);
      planner.set_frame(frame);
      for (int i = 0; i < int(r.objects.size()); ++i) {
        planner.plan(i, grasps);
        planned += grasps.chosen() != nullptr;
      }
      const long plan = planning.allocations();
      planning.stop();
      tracking::detections_of(r.objects, detections);
      Counting tracking(k > 0);
      const std::size_t tracks = tracker.update(detections, std::nullopt, 0.1, &camera).size();
      const long track = tracking.allocations();
      tracking.stop();
      if (k > 0 && r.objects.size() <= most_objects) {
        segment_allocations += segment, plan_allocations += plan, ++counted_frames;
        if (tracks <= most_tracks) track_allocations += track, ++counted_track_frames;
      }
      most_objects = std::max(most_objects, r.objects.size());
      most_tracks = std::max(most_tracks, tracks);
    }
    total_planned += planned;
    EXPECT_GE(counted_frames, kFrames - 2) << "scene " << scene;
    EXPECT_GE(counted_track_frames, kFrames - 3) << "scene " << scene;
    EXPECT_EQ(segment_allocations, 0) << "scene " << scene << ": Pipeline::segment";
    EXPECT_EQ(plan_allocations, 0) << "scene " << scene << ": Pipeline::grasp_frame, GraspPlanner::set_frame and plan";
    EXPECT_EQ(track_allocations, 0) << "scene " << scene << ": Tracker::update";
  }
  EXPECT_GT(total_planned, 0);
}

INSTANTIATE_TEST_SUITE_P(Families, SteadyState,
                         ::testing::Values(Family{sim::Family::kTabletop, 320}, Family{sim::Family::kClutter, 320},
                                           Family{sim::Family::kShelf, 320}, Family{sim::Family::kArticle, 160}),
                         [](const auto& test) {
                           return std::string(sim::family_name(test.param.family)) + "_" +
                                  std::to_string(test.param.width);
                         });

}  // namespace
}  // namespace tablegrasp
