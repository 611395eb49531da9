// The whole loop on fuzzed small frames: any size up to 64 x 48, any 16-bit or float depth, any
// intrinsics that pass validation, the camera pose given (any rigid one) or estimated; then every
// object planned and the tracker fed the frame twice (the second time with odometry).
#include <cmath>

#include "fuzz_common.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace {

// Pose from three angles and a translation: rigid by construction, whatever the bytes.
tablegrasp::Pose pose_from(tablegrasp::fuzz::Bytes& in) {
  using namespace tablegrasp;
  const double yaw = in.in_range(-kPi, kPi), pitch = in.in_range(-kPi, kPi), roll = in.in_range(-kPi, kPi);
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Vec3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3d::UnitY()) *
                Eigen::AngleAxisd(roll, Vec3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Vec3d(in.in_range(-3, 3), in.in_range(-3, 3), in.in_range(-1, 3));
  return T;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  fuzz::Bytes in(data, size);
  const int width = 1 + in.take<std::uint8_t>() % 64, height = 1 + in.take<std::uint8_t>() % 48;
  const std::uint8_t flags = in.take<std::uint8_t>();
  Camera camera;
  camera.intrinsics = {width, height, in.take<float>(), in.take<float>(), in.take<float>(), in.take<float>()};
  camera.depth_scale_m = flags & 2 ? 0.001 : std::abs(double(in.take<float>()));
  try {
    camera.validate();
  } catch (const Error&) {
    return 0;  // not a camera the library takes: only those that pass validation are of interest
  }
  if (flags & 1) camera.T_base_camera = pose_from(in);
  const std::size_t pixels = std::size_t(width) * height;
  fuzz::refused_or_done([&] {
    DepthImage depth;
    if (flags & 4) {
      std::vector<float> d(pixels);
      for (float& v : d) v = in.take<float>();
      depth = DepthImage::from_float(width, height, std::move(d));
    } else {
      std::vector<std::uint16_t> d(pixels);
      for (std::uint16_t& v : d) v = in.take<std::uint16_t>();
      depth = DepthImage::from_uint16(width, height, std::move(d), camera.depth_scale_m);
    }
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(depth, camera);
    if (r.labels.size() != pixels) __builtin_trap();
    for (const auto& object : r.objects)
      if (object.pixels.empty() || !object.box_pose.translation().allFinite()) __builtin_trap();

    grasping::GraspPlanner planner;
    planner.set_frame(pipeline.grasp_frame());
    for (int i = 0; i < int(r.objects.size()); ++i) planner.plan(i);

    tracking::Tracker tracker;
    const std::vector<tracking::Detection> detections = tracking::detections_of(r.objects);
    Camera view = camera;
    view.T_base_camera = r.T_base_camera;
    tracker.update(detections, std::nullopt, NAN, &view);
    tracker.update(detections, planar_pose(0.01, 0.0, 0.0, 0.02), 0.1, &view);
  });
  return 0;
}
