#pragma once
// One object that runs a frame end to end: depth -> organized cloud -> normals -> support plane ->
// objects with shapes. It owns every buffer, so a stream of same-sized frames allocates nothing,
// and its threads (params.threads), which wait between frames. The result is the same whatever
// the thread count.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/stopwatch.hpp"
#include "tablegrasp/grasping/frame.hpp"
#include "tablegrasp/perception/normals.hpp"
#include "tablegrasp/perception/objects.hpp"
#include "tablegrasp/perception/support_plane.hpp"

namespace tablegrasp {

struct PipelineParams {
  perception::NormalParams normals;
  perception::SupportPlaneParams support_plane;
  perception::ObjectParams objects;
  double max_up_angle_deg = 70.0;  // unknown pose: the support plane's normal is within this of the image's up
  int threads = 1;                 // threads a frame runs on (the caller's included); 0: every core

  void visit(ParamVisitor& v);
  void validate() const;
};

struct StageTimings {
  double cloud_ms = 0, normals_ms = 0, pose_ms = 0, plane_ms = 0, objects_ms = 0, total_ms = 0;
};

struct SegmentationResult {
  perception::SupportPlane plane;  // the primary support surface (the article's one)
  // Every support surface found, the primary first (planes[0] is `plane`); more than one only with
  // support_plane.max_surfaces > 1. Empty when there is no plane.
  std::vector<perception::SupportPlane> planes;
  std::vector<perception::ObjectSegment> objects;       // ordered by surface; each knows its own
  std::vector<perception::RejectedStructure> rejected;  // structures that are no objects (walls), and why
  std::vector<std::uint16_t> labels;                    // per pixel: 0 none, i object i
  std::vector<std::uint8_t> plane_mask;                 // per pixel: nonzero on the plane (2 horizontal, 3 no normal)
  Pose T_base_camera = Pose::Identity();                // as given, or estimated
  bool pose_estimated = false;                          // true when the camera pose was estimated from the scene
  std::string pose_reason;                              // why the pose could not be estimated, when it could not
  int width = 0, height = 0;
  int num_valid = 0;       // valid depth pixels
  int num_candidates = 0;  // object candidate points before clustering
  StageTimings timing;

  // The surface object `object_id` stands on (for Pipeline::grasp_frame); 0 for an unknown id.
  int surface_of(int object_id) const {
    return object_id >= 1 && object_id <= int(objects.size()) ? objects[std::size_t(object_id - 1)].surface : 0;
  }
};

class Pipeline {
 public:
  explicit Pipeline(const PipelineParams& params = {});

  // Segments a depth frame. Without camera.T_base_camera the pose is estimated from the scene.
  // Throws InvalidArgument for an image that does not match the camera, or depth values so far
  // off (median beyond 0.1 .. 20 m) that the depth scale must be wrong.
  const SegmentationResult& segment(const DepthImage& depth, const Camera& camera);
  // Segments an organized cloud given in the camera frame (a PCD), with a pose or without one.
  const SegmentationResult& segment_cloud(const OrganizedCloud& cloud_in_camera,
                                          const std::optional<Pose>& T_base_camera, double focal_px);

  const OrganizedCloud& cloud() const { return cloud_; }  // the last frame's cloud, base frame
  // The last frame's normals, base frame (NaN where none; empty after a failed frame).
  const std::vector<Vec3f>& normals() const;
  // Every point's signed distance to the last frame's support plane (NaN without a plane).
  const std::vector<float>& heights() const { return height_; }
  // The same for the last frame's support surface `surface` (an index into planes).
  const std::vector<float>& heights(int surface) const;
  const PipelineParams& params() const { return params_; }
  // The pipeline's threads, for the caller's own per-frame work (the grasp planner's objects).
  ThreadPool& thread_pool() { return pool_; }
  // The last frame as the grasp planner takes it (GraspPlanner::set_frame): views of this
  // pipeline's buffers, valid until the next segment call. `surface`: the support surface (an index
  // into planes) whose objects are planned for, on that surface.
  grasping::Frame grasp_frame(int surface = 0) const;
  void grasp_frame(grasping::Frame& out, int surface = 0) const;  // into `out`, its plane's storage reused

 private:
  void forget_normals();
  void run(bool pose_known, double focal_px, const Stopwatch& total);
  // The support plane in a base frame estimated from the dominant plane facing up (see run).
  void find_support_in_estimated_frame(int dominant_support);
  bool seen_beyond_dominant(double level);
  // Surfaces beyond the primary one (support_plane.max_surfaces > 1), then each one's objects.
  void find_more_surfaces();
  bool over_found_surface(const perception::SupportPlane& surface, std::size_t count) const;
  void extract_objects(double focal_px);

  PipelineParams params_;
  ThreadPool pool_;
  perception::NormalEstimator normal_estimator_;
  perception::SupportPlaneFinder plane_finder_;
  perception::ObjectExtractor object_extractor_;
  OrganizedCloud cloud_;
  bool normals_on_grid_ = false;         // the last frame's normals are on normal_estimator_'s grid
  mutable std::vector<Vec3f> normals_;   // ...and written out per pixel when normals() is first asked
  std::vector<std::uint8_t> facing_up_;  // horizontal points (or, pose unknown, those facing the image's up)
  std::vector<float> height_;            // signed distance to the support plane per pixel
  // The dominant plane's result, kept while a plane under it is tried (pose estimated).
  perception::SupportPlane kept_plane_;
  std::vector<std::uint8_t> kept_mask_;
  std::vector<float> kept_height_;
  perception::ConvexRegion below_region_;  // the hull of the plane tried under it
  std::vector<int> column_edge_;           // per image column, a row (seen_beyond_dominant)
  perception::SupportPlane unbridged_;     // a further surface's own extent (find_more_surfaces)
  // Surfaces beyond the primary one: surface k's inlier mask and heights at k - 1.
  struct MoreSurface {
    std::vector<std::uint8_t> mask;
    std::vector<float> height;
  };
  std::vector<MoreSurface> more_surfaces_;
  std::vector<perception::ConvexRegion> surface_regions_;  // each surface's hull, grown by objects.hull_extension_m
  std::vector<std::uint8_t> taken_;                        // points on a surface found before, within its region
  std::vector<std::uint8_t> claimed_;  // points claimed by a surface above the one at hand (see extract_objects)
  perception::ConvexRegion claim_region_;
  std::vector<float> owned_height_;  // the heights above the surface at hand, NaN where claimed
  std::vector<std::uint16_t> surface_labels_;
  std::vector<std::vector<perception::ObjectSegment>> surface_objects_;  // per surface
  std::vector<float> depth_sample_;                                      // for the depth-scale plausibility check
  SegmentationResult result_;
};

}  // namespace tablegrasp
