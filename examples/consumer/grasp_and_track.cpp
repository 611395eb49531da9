// Built against the installed tablegrasp package (examples/consumer/CMakeLists.txt): segment one
// frame, plan a grasp for every object, and track the objects over two frames.
// Usage: grasp_and_track FRAME_depth.png FRAME_camera.json
#include <tablegrasp/grasping/grasp_planner.hpp>
#include <tablegrasp/io/camera_file.hpp>
#include <tablegrasp/pipeline/pipeline.hpp>
#include <tablegrasp/tracking/detections.hpp>
#include <tablegrasp/tracking/tracker.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DEPTH.png CAMERA.json\n", argv[0]);
    return 2;
  }
  namespace tg = tablegrasp;
  try {
    const tg::Camera camera = tg::io::read_camera_file(argv[2]);
    const tg::DepthImage depth = tg::io::read_depth_png(argv[1], camera);
    tg::Pipeline pipeline;
    const tg::SegmentationResult& r = pipeline.segment(depth, camera);
    if (!r.plane.found) {
      std::printf("no support plane: %s\n", r.plane.reason.c_str());
      return 1;
    }
    std::printf("plane at %.3f m, %zu objects\n", r.plane.height_m, r.objects.size());

    tg::grasping::GraspPlanner planner;  // the Cosero preset
    planner.set_frame(pipeline.grasp_frame());
    int grasped = 0;
    for (const tg::grasping::ObjectGrasps& g : planner.plan_all()) {
      if (const tg::grasping::GraspCandidate* c = g.chosen()) {
        const tg::Vec3d p = c->pose.translation();
        std::printf("object %d: %s grasp at %.3f %.3f %.3f, width %.3f m\n", g.object_id,
                    tg::grasping::grasp_type_name(c->type), p.x(), p.y(), p.z(), c->width_m);
        ++grasped;
      } else {
        std::printf("object %d: no grasp (%s)\n", g.object_id, g.reason.c_str());
      }
    }

    // The same frame twice, the robot standing still: every object keeps its track.
    tg::tracking::Tracker tracker;
    tg::Camera view = camera;
    view.T_base_camera = r.T_base_camera;
    std::vector<tg::tracking::Detection> detections;
    tg::tracking::detections_of(r.objects, detections);
    tracker.update(detections, std::nullopt, 1.0 / 30, &view);
    const auto& tracks = tracker.update(detections, tg::Pose::Identity(), 1.0 / 30, &view);
    int confirmed = 0;
    for (const auto& t : tracks)
      if (t.status == tg::tracking::TrackStatus::kConfirmed && t.detection >= 0) ++confirmed;
    std::printf("tracks: %d confirmed of %zu objects\n", confirmed, r.objects.size());
    return grasped > 0 && confirmed == int(r.objects.size()) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
