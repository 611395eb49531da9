#pragma once
// Multi-object tracker (article section 4.3): one hypothesis per object with a constant-velocity
// Kalman filter over 3D position and velocity in the base frame. Prediction moves every
// hypothesis by the robot's own motion (odometry); each frame's detections are associated one to
// one with the hypotheses by the Hungarian method on a gated Mahalanobis + extent cost.
#include <cstdint>
#include <optional>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/types.hpp"
#include "tablegrasp/tracking/hungarian.hpp"

namespace tablegrasp::tracking {

struct TrackerParams {
  double acceleration_noise_m_per_s2 = 0.2;     // white-noise acceleration of objects (they are pushed, moved by hand)
  double measurement_noise_m = 0.01;            // position noise of a detection...
  double measurement_noise_per_extent = 0.1;    // ...plus this times its largest extent (the visible part shifts)
  double initial_speed_sigma_m_per_s = 0.1;     // velocity uncertainty of a new track
  double odometry_translation_noise_m = 0.005;  // per frame, added to every track's position
  double odometry_rotation_noise_deg = 0.3;     // per frame, times the track's distance from the robot
  double gate_chi2 = 16.0;                      // squared Mahalanobis distance beyond which a pair is never made
  double max_association_distance_m = 0.15;     // ...nor beyond this distance
  double extent_weight = 0.3;                   // cost per 5 cm of extent difference (summed over the axes)
  double lost_frame_cost = 1.0;                 // cost per frame a track went undetected in view (up to 10)
  double extent_smoothing = 0.3;                // weight of a new extent in the smoothed one
  double coasting_velocity_decay = 0.5;         // a coasting track's velocity shrinks by this factor per frame
  bool correct_odometry = true;                 // align the established tracks to their detections each frame
  double max_correction_m = 0.05;               // ...by at most this shift...
  double max_correction_deg = 3.0;              // ...and this turn (larger: the odometry is trusted)
  int confirm_hits = 1;                         // a new track is confirmed after this many hits (1: at once)
  int max_tentative_misses = 0;                 // a tentative track is dropped after more misses than this
  int max_misses = 10;                          // a confirmed track coasts up to this many missed frames in view
  int max_unseen_frames = 600;                  // ...and up to this many out of the camera's view
  int memory_frames = 600;                      // a dropped confirmed track is remembered this long (0: never)
  double memory_distance_m = 0.05;              // ...and a new detection this near its footprint takes its identity
                                                // (only one as near may take a track undetected for max_misses / 2)
  double frame_period_s = 0.1;                  // time step when the frames carry no time

  void visit(ParamVisitor& v);
  void validate() const;
};

enum class TrackStatus : std::uint8_t { kTentative, kConfirmed, kCoasting };
const char* track_status_name(TrackStatus status);

struct Detection {
  Vec3d position = Vec3d::Zero();  // base frame, metres (an object's box centre)
  Vec3d extent_m = Vec3d::Zero();  // box size along its major axis, minor axis, up
  double yaw_rad = 0.0;            // heading of the box's major axis in the base frame
};

// The detection of an object box (centre, x the major axis, z up) of size `extent_m`.
Detection detection_of_box(const Pose& box_pose, const Vec3d& extent_m);

struct Track {
  int id = 0;  // stable, 1, 2, ... in order of creation
  TrackStatus status = TrackStatus::kTentative;
  Vec3d position = Vec3d::Zero();  // current base frame
  Vec3d velocity = Vec3d::Zero();  // m/s, in the current base frame's axes
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  Vec3d extent_m = Vec3d::Zero();  // smoothed, along the major axis, minor axis, up
  double yaw_rad = 0.0;            // smoothed heading of the major axis, in the current base frame
  int age = 0;                     // frames since creation
  int hits = 0, misses = 0;        // detections associated; consecutive frames in view without
  int unseen = 0;                  // consecutive frames out of the camera's view
  int detection = -1;              // index of this frame's detection that updated it, or -1
  bool last_seen_cut = false;      // its last detection was cut by the image border
  bool seen_whole = false;         // some detection of it was not cut (its extent is its object's)
  int hidden_by = 0;               // the track in front of it when it was last missed in view (0: none)
};

class Tracker {
 public:
  explicit Tracker(const TrackerParams& params = {});

  // One frame. `T_prev_curr`: the base's motion since the previous frame as odometry measured it
  // (nothing: no motion). `dt_s`: time since the previous frame (>= 0; NaN: frame_period_s).
  // `view`: the camera that saw the frame (with T_base_camera); a track not wholly inside its
  // image cannot have been seen (or only in part), nor one last seen cut by the image border (it
  // has most likely left the view), so it coasts without counting misses.
  // Objects stand still more often than odometry is exact: with correct_odometry, the established
  // tracks are aligned to their detections first (a planar turn and shift, robust to an object
  // that moved), which removes the odometry's per-frame error from every track.
  // A detection cut by the image border measures its track loosely (its box is the visible part):
  // standing as high as the track's object, its centre is put back where the part's far end and
  // the track's size say; taller than the object of a track seen whole, it is some other object's.
  // With the view known, a track and a detection one behind the other on the camera's line of
  // sight are two objects, never associated: a board put down in front of a cup is not the cup,
  // nor is the cup coming out from behind the board. A detection whose footprint the image border
  // cuts counts only when it is the farther one (its centre is its visible part's); one cut at its
  // top only (a tall board near the camera) counts both ways. A track that stood in
  // front of one missed in view does not take a detection beyond its back where that one stood:
  // a board taken away from in front of a box does not take the box's identity.
  // A track undetected for max_misses / 2 frames or more (in view or out of it) is held to where
  // it stood: only a detection within its footprint widened by memory_distance_m may take it.
  // A detection inside the footprint of a track another detection updated is a piece of that
  // object (the segmentation split it) and starts no track. A confirmed track dropped for want of
  // detections is remembered where it stood (see remembered()): a later detection there, no
  // larger than it, takes it back with its identity. Throws InvalidArgument for a non-rigid
  // or non-finite odometry, a negative dt (time going backwards) or a non-finite detection. Zero
  // detections are fine: the tracks coast.
  const std::vector<Track>& update(const std::vector<Detection>& detections, const std::optional<Pose>& T_prev_curr,
                                   double dt_s, const Camera* view = nullptr);

  const std::vector<Track>& tracks() const { return tracks_; }
  // Confirmed tracks dropped for want of detections (an object hidden behind another for longer
  // than max_misses), where they stood, in the current base frame; `unseen` counts the frames
  // since they were dropped. A new detection at such a spot takes the remembered identity.
  const std::vector<Track>& remembered() const { return memory_; }
  void reset();

 private:
  // The steps of update(), in order.
  double checked_time_step(const std::vector<Detection>& detections, const std::optional<Pose>& T_prev_curr,
                           double dt_s) const;
  void predict(const std::optional<Pose>& T_prev_curr, double dt);
  void mark_cut_detections(const std::vector<Detection>& detections, const Camera* view, const Pose& T_camera_base);
  void association_costs(const std::vector<Detection>& detections, std::size_t live, const Camera* view,
                         const Pose& T_camera_base);
  void release_pieces(const std::vector<Detection>& detections, std::vector<int>& match) const;
  void correct_tracks(const std::vector<Detection>& detections, const std::vector<int>& match, const Camera* view,
                      const Pose& T_camera_base, std::size_t live);
  void return_to_memory(const std::vector<int>& match, std::size_t live);
  void drop_lost_tracks();
  void start_tracks(const std::vector<Detection>& detections);
  int hider_of(int a, const std::vector<int>& match, std::size_t live, const Vec3d& eye) const;
  bool shields(const Track& t, const Detection& d, std::size_t live, const Vec3d& eye) const;
  double remembered_cost(const Track& m, const Detection& d, bool cut) const;
  double extent_cost(const Track& t, const Detection& d, bool cut) const;
  void restart_at(Track& t, const Detection& d) const;
  void move_tracks(const Pose& T_new_old);
  void correct_odometry(const std::vector<Detection>& detections, const std::vector<int>& match, double dt);

  TrackerParams params_;
  std::vector<Track> tracks_;
  static constexpr std::size_t kMaxRemembered = 64;  // the oldest are forgotten first
  std::vector<Track> memory_;                        // see remembered()
  int next_id_ = 1;
  std::vector<double> cost_;  // reused per frame
  AssignmentSolver assignment_;
  std::vector<int> match_;  // per track row: its detection this frame, or -1
  std::vector<char> detection_used_, detection_cut_;
  std::vector<char> footprint_cut_;  // cut detections whose footprint is cut too (not only their top)
  std::vector<int> landmarks_;       // tracks whose detections align the odometry this frame
};

}  // namespace tablegrasp::tracking
