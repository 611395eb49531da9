#include "tablegrasp/tracking/tracker.hpp"
#include "tablegrasp/core/math.hpp"

#include <algorithm>
#include <cmath>

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/tracking/hungarian.hpp"

namespace tablegrasp::tracking {

using Mat6 = Eigen::Matrix<double, 6, 6>;

void TrackerParams::visit(ParamVisitor& v) {
  v.field("acceleration_noise_m_per_s2", acceleration_noise_m_per_s2, "white-noise acceleration of the objects");
  v.field("measurement_noise_m", measurement_noise_m, "position noise of a detection");
  v.field("measurement_noise_per_extent", measurement_noise_per_extent,
          "extra position noise per metre of the detection's largest extent");
  v.field("initial_speed_sigma_m_per_s", initial_speed_sigma_m_per_s, "velocity uncertainty of a new track");
  v.field("odometry_translation_noise_m", odometry_translation_noise_m, "odometry position noise per frame");
  v.field("odometry_rotation_noise_deg", odometry_rotation_noise_deg, "odometry heading noise per frame");
  v.field("gate_chi2", gate_chi2, "squared Mahalanobis distance beyond which a detection never joins a track");
  v.field("max_association_distance_m", max_association_distance_m,
          "distance beyond which a detection never joins a track");
  v.field(
      "extent_weight", extent_weight,
      "association cost per 5 cm of extent difference (of a detection cut by the image border: where it is larger)");
  v.field("lost_frame_cost", lost_frame_cost,
          "association cost per frame (up to 10) a track went undetected in view (not out of view)");
  v.field("extent_smoothing", extent_smoothing, "weight of a new extent in the track's smoothed extent");
  v.field("coasting_velocity_decay", coasting_velocity_decay,
          "a coasting track's velocity shrinks by this factor per frame (objects on tables stop)");
  v.field("correct_odometry", correct_odometry,
          "align the established tracks to their detections each frame (static objects as landmarks)");
  v.field("max_correction_m", max_correction_m, "largest shift of that alignment");
  v.field("max_correction_deg", max_correction_deg, "largest turn of that alignment");
  v.field("confirm_hits", confirm_hits, "hits that confirm a tentative track");
  v.field("max_tentative_misses", max_tentative_misses,
          "misses after which a tentative track is dropped (more than this)");
  v.field("max_misses", max_misses, "frames in view a confirmed track coasts without detections before it is dropped");
  v.field("max_unseen_frames", max_unseen_frames, "frames out of the camera's view a track is kept");
  v.field("memory_frames", memory_frames,
          "frames a confirmed track is remembered where it stood after it was dropped (0: never)");
  v.field("memory_distance_m", memory_distance_m,
          "a new detection within this distance of a remembered track's footprint takes its identity (and only one "
          "as near may take a track undetected for max_misses / 2 frames)");
  v.field("frame_period_s", frame_period_s, "time step when frames carry no time");
}

void TrackerParams::validate() const {
  check::non_negative("tracker.acceleration_noise_m_per_s2", acceleration_noise_m_per_s2);
  check::positive("tracker.measurement_noise_m", measurement_noise_m);
  check::non_negative("tracker.measurement_noise_per_extent", measurement_noise_per_extent);
  check::positive("tracker.initial_speed_sigma_m_per_s", initial_speed_sigma_m_per_s);
  check::non_negative("tracker.odometry_translation_noise_m", odometry_translation_noise_m);
  check::non_negative("tracker.odometry_rotation_noise_deg", odometry_rotation_noise_deg);
  check::positive("tracker.gate_chi2", gate_chi2);
  check::positive("tracker.max_association_distance_m", max_association_distance_m);
  check::non_negative("tracker.extent_weight", extent_weight);
  check::non_negative("tracker.lost_frame_cost", lost_frame_cost);
  check::in_range("tracker.extent_smoothing", extent_smoothing, 0.0, 1.0);
  check::in_range("tracker.coasting_velocity_decay", coasting_velocity_decay, 0.0, 1.0);
  check::non_negative("tracker.max_correction_m", max_correction_m);
  check::in_range("tracker.max_correction_deg", max_correction_deg, 0.0, 45.0);
  if (confirm_hits < 1) check::fail("tracker.confirm_hits", confirm_hits, "must be >= 1");
  if (max_tentative_misses < 0) check::fail("tracker.max_tentative_misses", max_tentative_misses, "must be >= 0");
  if (max_misses < 0) check::fail("tracker.max_misses", max_misses, "must be >= 0");
  if (max_unseen_frames < 0) check::fail("tracker.max_unseen_frames", max_unseen_frames, "must be >= 0");
  if (memory_frames < 0) check::fail("tracker.memory_frames", memory_frames, "must be >= 0");
  check::in_range("tracker.memory_distance_m", memory_distance_m, 0.0, 1.0);
  check::positive("tracker.frame_period_s", frame_period_s);
}

Detection detection_of_box(const Pose& box_pose, const Vec3d& extent_m) {
  const Vec3d major = box_pose.linear().col(0);
  return {box_pose.translation(), extent_m, std::atan2(major.y(), major.x())};
}

const char* track_status_name(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative: return "tentative";
    case TrackStatus::kConfirmed: return "confirmed";
    case TrackStatus::kCoasting: return "coasting";
  }
  return "?";
}

Tracker::Tracker(const TrackerParams& params) : params_(params) {
  params_.validate();
  memory_.reserve(kMaxRemembered);
}

void Tracker::reset() {
  tracks_.clear();
  memory_.clear();
  next_id_ = 1;
}

void Tracker::predict(const std::optional<Pose>& T_prev_curr, double dt) {
  // Constant velocity with white-noise acceleration.
  Mat6 F = Mat6::Identity();
  F.block<3, 3>(0, 3) = Mat3d::Identity() * dt;
  const double q = params_.acceleration_noise_m_per_s2 * params_.acceleration_noise_m_per_s2;
  Mat6 Q = Mat6::Zero();
  Q.block<3, 3>(0, 0) = Mat3d::Identity() * q * dt * dt * dt / 3;
  Q.block<3, 3>(0, 3) = Q.block<3, 3>(3, 0) = Mat3d::Identity() * q * dt * dt / 2;
  Q.block<3, 3>(3, 3) = Mat3d::Identity() * q * dt;
  const double rot_noise = deg_to_rad(params_.odometry_rotation_noise_deg);
  for (Track& t : tracks_) {
    t.detection = -1;
    ++t.age;
    // A track that went undetected is taken to stand still (objects on tables stop; its velocity
    // decays): neither its position nor its uncertainty moves with its velocity, and the
    // uncertainty grows with the odometry's only. Else after a long hiding it would take any
    // neighbour's detection (the velocity's uncertainty alone spreads it by decimetres a second).
    if (t.misses + t.unseen > 0) continue;
    Eigen::Matrix<double, 6, 1> x;
    x << t.position, t.velocity;
    x = F * x;
    t.position = x.head<3>();
    t.velocity = x.tail<3>();
    t.covariance = F * t.covariance * F.transpose() + Q;
  }
  for (Track& m : memory_) ++m.unseen;
  std::erase_if(memory_, [&](const Track& m) { return m.unseen > params_.memory_frames; });
  if (!T_prev_curr) return;
  // The robot moved by T_prev_curr: a point p_prev of the old base frame is T_curr_prev p_prev.
  move_tracks(Pose(T_prev_curr->inverse()));
  for (Track& t : tracks_) {
    // Odometry error: a translation error plus a heading error swinging the track around the robot.
    const double lever = rot_noise * t.position.head<2>().norm();
    t.covariance.block<3, 3>(0, 0) +=
        Mat3d::Identity() *
        (params_.odometry_translation_noise_m * params_.odometry_translation_noise_m + lever * lever);
  }
}

// Every track, the remembered ones too, into a new base frame: a point p of the old one is
// T_new_old p there.
void Tracker::move_tracks(const Pose& T_new_old) {
  const Mat3d R = T_new_old.linear();
  Mat6 J = Mat6::Zero();
  J.block<3, 3>(0, 0) = J.block<3, 3>(3, 3) = R;
  const double turn = std::atan2(R(1, 0), R(0, 0));
  for (std::vector<Track>* tracks : {&tracks_, &memory_})
    for (Track& t : *tracks) {
      t.position = T_new_old * t.position;
      t.velocity = R * t.velocity;
      t.yaw_rad += turn;
      t.covariance = J * t.covariance * J.transpose();
    }
}

namespace {

// Points nearer the camera than this are not in its view (depth cameras see nothing that close).
constexpr double kMinViewDepth_m = 0.1;
// The image's border margin for "in view", as a share of its width.
constexpr double kViewMarginShare = 0.02;
// Association cost: the extent difference is counted in units of this...
constexpr double kExtentCostUnit_m = 0.05;
// ...and frames missed in view up to this many.
constexpr int kMaxLostFramesCost = 10;
// Two boxes on one line of sight are two objects when they lie this much farther apart along it
// than their half depths.
constexpr double kLineOfSightSlack_m = 0.02;
// A cut detection is no part of a track's object when taller than it by more than this, or this
// share of its height (see may_be_part_of).
constexpr double kPartExcess_m = 0.05;
constexpr double kPartExcessShare = 0.5;
// A cut detection's top this near a track's is its object's (see uncut_position).
constexpr double kUncutTopTolerance_m = 0.02;
// The assignment's cost of a gated (forbidden) pair.
constexpr double kForbiddenCost = 1e18;
// Odometry correction: tracks with at least this many hits are landmarks...
constexpr int kMinLandmarkHits = 3;
// ...and those within this many sigmas of the first fit take part in the second.
constexpr double kLandmarkInlierSigmas = 3.0;

// Whether a base-frame point projects into the camera's image (with a small margin).
bool in_view(const Camera& camera, const Pose& T_camera_base, const Vec3d& p_base) {
  const Vec3d c = T_camera_base * p_base;
  if (c.z() <= kMinViewDepth_m) return false;
  const auto& k = camera.intrinsics;
  const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
  const double margin = kViewMarginShare * k.width;
  return u >= margin && v >= margin && u <= k.width - margin && v <= k.height - margin;
}

// The whole box in the image: its centre and its eight corners (x along the major axis, at `yaw`).
// `base_only`: its four lower corners only (its footprint on the table).
bool wholly_in_view(const Camera& camera, const Pose& T_camera_base, const Vec3d& centre, const Vec3d& extent,
                    double yaw, bool base_only = false) {
  if (!in_view(camera, T_camera_base, centre)) return false;
  const Vec3d major(std::cos(yaw), std::sin(yaw), 0), minor(-major.y(), major.x(), 0);
  for (int c = 0; c < (base_only ? 4 : 8); ++c) {
    const Vec3d corner = centre + (c & 1 ? 0.5 : -0.5) * extent.x() * major +
                         (c & 2 ? 0.5 : -0.5) * extent.y() * minor + Vec3d(0, 0, (c & 4 ? 0.5 : -0.5) * extent.z());
    if (!in_view(camera, T_camera_base, corner)) return false;
  }
  return true;
}

// A box's size along a horizontal unit direction (x along its major axis, at `yaw`).
double size_along(const Vec3d& extent, double yaw, const Vec2d& direction) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return extent.x() * std::abs(c * direction.x() + s * direction.y()) +
         extent.y() * std::abs(-s * direction.x() + c * direction.y());
}

// Whether one of two boxes stands behind the other on the camera's line of sight (horizontally):
// farther from the eye by more than their half depths and a slack, and within the nearer one's
// half width across the ray (it hides the other). Then they are two objects: one does not move
// from behind another to in front of it between frames. A board put down in front of a cup is not
// the cup, nor is the cup coming out from behind the board when it goes. Returns 1 when q is the
// farther, -1 when p is, 0 when neither hides the other.
int which_is_behind(const Vec3d& eye, const Vec3d& p, const Vec3d& p_extent, double p_yaw, const Vec3d& q,
                    const Vec3d& q_extent, double q_yaw) {
  const Vec2d ray = (0.5 * (p + q) - eye).head<2>();
  if (!(ray.norm() > kMinViewDepth_m)) return 0;
  const Vec2d along = ray.normalized(), across(-along.y(), along.x());
  const Vec2d offset = (q - p).head<2>();
  const double behind = offset.dot(along);  // > 0: q is farther
  const double half_depths = 0.5 * (size_along(p_extent, p_yaw, along) + size_along(q_extent, q_yaw, along));
  if (std::abs(behind) <= half_depths + kLineOfSightSlack_m) return 0;
  const double nearer_width = behind > 0 ? size_along(p_extent, p_yaw, across) : size_along(q_extent, q_yaw, across);
  if (std::abs(offset.dot(across)) >= 0.5 * nearer_width) return 0;
  return behind > 0 ? 1 : -1;
}

// A point's horizontal offset from a track's centre along its major and its minor axis.
Vec2d offset_in_axes(const Track& t, const Vec3d& p) {
  const Vec2d offset = (p - t.position).head<2>();
  const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
  return {c * offset.x() + s * offset.y(), -s * offset.x() + c * offset.y()};
}

// A detection's box size along a track's major and minor axis.
Vec2d size_in_axes(const Track& t, const Detection& d) {
  const double turn = d.yaw_rad - t.yaw_rad, c = std::abs(std::cos(turn)), s = std::abs(std::sin(turn));
  return {c * d.extent_m.x() + s * d.extent_m.y(), s * d.extent_m.x() + c * d.extent_m.y()};
}

// Whether a detection is a piece of a track's object: its centre within the track's width and
// height, and its footprint overlapping the track's along the track's major axis (a pen split in
// two halves).
bool piece_of(const Track& t, const Detection& d) {
  const Vec2d offset = offset_in_axes(t, d.position);
  return std::abs(offset.y()) <= t.extent_m.y() / 2 &&
         std::abs(offset.x()) <= t.extent_m.x() / 2 + size_in_axes(t, d).x() / 2 &&
         std::abs(d.position.z() - t.position.z()) <= t.extent_m.z() / 2;  // not what stands on it
}

// The major axis is a line: the heading difference folded into [-pi/2, pi/2).
double axis_difference(double to, double from) { return std::remainder(to - from, kPi); }

// Whether a detection's centre lies within a track's footprint widened by `margin`, and within
// half its height (at least `margin`) of its centre.
bool within_footprint(const Track& t, const Detection& d, double margin) {
  const Vec2d offset = offset_in_axes(t, d.position);
  return std::abs(offset.x()) <= t.extent_m.x() / 2 + margin && std::abs(offset.y()) <= t.extent_m.y() / 2 + margin &&
         std::abs(d.position.z() - t.position.z()) <= std::max(margin, t.extent_m.z() / 2);
}

// Whether `front` stands before `back` seen from the eye: nearer along the ray to back's centre,
// overlapping it across that ray, and as tall (a camera looks down over lower things).
bool hides(const Vec3d& eye, const Track& front, const Track& back) {
  if (front.position.z() + 0.5 * front.extent_m.z() < back.position.z() + 0.5 * back.extent_m.z()) return false;
  const Vec2d ray = (back.position - eye).head<2>();
  if (!(ray.norm() > kMinViewDepth_m)) return false;
  const Vec2d along = ray.normalized(), across(-along.y(), along.x());
  const Vec2d offset = (front.position - back.position).head<2>();
  if (!(offset.dot(along) < 0)) return false;
  return std::abs(offset.dot(across)) <
         0.5 * (size_along(front.extent_m, front.yaw_rad, across) + size_along(back.extent_m, back.yaw_rad, across));
}

// Position noise of a detection: larger for larger objects, whose visible part shifts with the view.
double measurement_sigma(const TrackerParams& p, const Detection& d) {
  return p.measurement_noise_m + p.measurement_noise_per_extent * d.extent_m.maxCoeff();
}

// The part of an object cut off by the image border shifts its detected centre by up to half its
// size: a cut detection measures a track's position this much more loosely.
double cut_slack(const Track& t, bool cut) { return cut ? 0.5 * t.extent_m.head<2>().maxCoeff() : 0.0; }

// A detection cut by the image border is the visible part of its object, its centre shifted
// away from the border. Along each of the track's horizontal axes where the visible part is
// shorter than the track's object and only one of its ends lies at the border, the object's
// centre is half the object's size from the other end, the real one. (A box leaving the view
// otherwise drags its track inwards by up to half its length.) Only when the part's top is the
// object's (the border cut its footprint only): a lower part may be of some other object coming
// into view where the track's left it.
Vec3d uncut_position(const Track& t, const Detection& d, const Camera& camera, const Pose& T_camera_base) {
  Vec3d position = d.position;
  const auto top = [](const Vec3d& centre, const Vec3d& extent) { return centre.z() + 0.5 * extent.z(); };
  if (!(std::abs(top(d.position, d.extent_m) - top(t.position, t.extent_m)) <= kUncutTopTolerance_m)) return position;
  const Vec2d major(std::cos(t.yaw_rad), std::sin(t.yaw_rad)), minor(-major.y(), major.x());
  const Vec2d seen_size = size_in_axes(t, d);
  for (int axis = 0; axis < 2; ++axis) {
    const Vec2d u = axis == 0 ? major : minor;
    const double seen = seen_size[axis], whole = t.extent_m[axis];
    if (!(whole > seen)) continue;
    const Vec3d half_seen(0.5 * seen * u.x(), 0.5 * seen * u.y(), 0.0);
    const bool plus_cut = !in_view(camera, T_camera_base, d.position + half_seen);
    const bool minus_cut = !in_view(camera, T_camera_base, d.position - half_seen);
    if (plus_cut == minus_cut) continue;
    position.head<2>() += (plus_cut ? 0.5 : -0.5) * (whole - seen) * u;
  }
  return position;
}

// Where a detection puts a track's object: its centre, or for one cut by the image border (with
// the view known) its uncut centre.
Vec3d measured_position(const Track& t, const Detection& d, bool cut, const Camera* view, const Pose& T_camera_base) {
  return cut && view ? uncut_position(t, d, *view, T_camera_base) : d.position;
}

// Whether a detection cut by the image border can be the visible part of a track's object: no
// taller than the object (beyond a tolerance for noise and a merged neighbour). A taller one is
// some other object coming into view where the track's is leaving it: a board put down in front
// of a box. (Its footprint and its top say less: the border cuts the footprint, and at the top
// and bottom of the image the top of a tall object too.) Tracks never seen whole know no height.
bool may_be_part_of(const Track& t, const Detection& d) {
  return !t.seen_whole || d.extent_m.z() <= t.extent_m.z() + std::max(kPartExcess_m, kPartExcessShare * t.extent_m.z());
}

// Innovation covariance of a detection against a track.
Mat3d innovation_covariance(const TrackerParams& p, const Track& t, const Detection& d, bool cut) {
  const double sigma = measurement_sigma(p, d) + cut_slack(t, cut);
  return t.covariance.block<3, 3>(0, 0) + Mat3d::Identity() * sigma * sigma;
}

}  // namespace

// The planar turn and shift that best moves the established tracks onto their detections
// (weighted least squares, Kabsch in 2D; a shift only with fewer than three), twice with the
// pairs that fit within three sigmas; applied to every track when small enough to be odometry
// error. Cut detections and young tracks take no part. The tracks are taken where they would be
// without their own motion this frame: the turn and shift are the robot's, and what is left of
// the innovations corrects the velocities.
void Tracker::correct_odometry(const std::vector<Detection>& detections, const std::vector<int>& match, double dt) {
  landmarks_.clear();
  detail::reserve_with_headroom(landmarks_, std::max(tracks_.size(), detections.size()));
  for (int a = 0; a < int(tracks_.size()); ++a)
    if (match[a] >= 0 && !detection_cut_[match[a]] && tracks_[a].hits >= kMinLandmarkHits) landmarks_.push_back(a);
  const auto still = [&](int a) -> Vec2d { return (tracks_[a].position - tracks_[a].velocity * dt).head<2>(); };
  Pose correction = Pose::Identity();
  for (int pass = 0; pass < 2; ++pass) {
    if (landmarks_.size() < 2) return;
    double weight_sum = 0;
    Vec2d track_mean = Vec2d::Zero(), detection_mean = Vec2d::Zero();
    const auto weight = [&](int a) {
      const double sigma = measurement_sigma(params_, detections[match[a]]);
      return 1.0 / (sigma * sigma);
    };
    for (int a : landmarks_) {
      const double w = weight(a);
      weight_sum += w;
      track_mean += w * still(a);
      detection_mean += w * detections[match[a]].position.head<2>();
    }
    track_mean /= weight_sum, detection_mean /= weight_sum;
    double turn = 0;
    if (landmarks_.size() >= 3) {
      double sxx = 0, sxy = 0;  // cross terms of the centred pairs: cos and sin parts
      for (int a : landmarks_) {
        const Vec2d p = still(a) - track_mean, q = detections[match[a]].position.head<2>() - detection_mean;
        sxx += weight(a) * p.dot(q);
        sxy += weight(a) * (p.x() * q.y() - p.y() * q.x());
      }
      turn = std::atan2(sxy, sxx);
    }
    const Eigen::Rotation2Dd R(turn);
    const Vec2d shift = detection_mean - R * track_mean;
    correction = planar_pose(shift.x(), shift.y(), 0.0, turn);
    if (pass == 0)
      std::erase_if(landmarks_, [&](int a) {
        const double sigma = measurement_sigma(params_, detections[match[a]]);
        return (correction * Vec3d(still(a).x(), still(a).y(), 0) - detections[match[a]].position).head<2>().norm() >
               kLandmarkInlierSigmas * sigma;
      });
  }
  const double turn_deg = rad_to_deg(std::abs(std::atan2(correction.linear()(1, 0), correction.linear()(0, 0))));
  if (correction.translation().norm() > params_.max_correction_m || turn_deg > params_.max_correction_deg) return;
  move_tracks(correction);
}

const std::vector<Track>& Tracker::update(const std::vector<Detection>& detections,
                                          const std::optional<Pose>& T_prev_curr, double dt_s, const Camera* view) {
  if (view && !view->T_base_camera) view = nullptr;  // no pose: every track counts as in view
  dt_s = checked_time_step(detections, T_prev_curr, dt_s);
  predict(T_prev_curr, dt_s);
  const Pose T_camera_base = view ? Pose(view->T_base_camera->inverse()) : Pose::Identity();
  mark_cut_detections(detections, view, T_camera_base);
  // The remembered tracks take part in the association, as rows after the live ones: a detection
  // where one stood is that object again, not a neighbour's track grown loose while hidden.
  const std::size_t live = tracks_.size();
  detail::reserve_with_headroom(tracks_, live + memory_.size());
  tracks_.insert(tracks_.end(), memory_.begin(), memory_.end());
  memory_.clear();
  association_costs(detections, live, view, T_camera_base);
  const std::vector<int>& solved =
      assignment_.solve(cost_, int(tracks_.size()), int(detections.size()), kForbiddenCost);
  // Room for the next frame too: its rows will be about this frame's plus its new tracks.
  detail::reserve_with_headroom(match_, tracks_.size() + detections.size());
  match_.assign(solved.begin(), solved.end());
  release_pieces(detections, match_);
  const std::vector<int>& match = match_;
  if (params_.correct_odometry) correct_odometry(detections, match, dt_s);
  correct_tracks(detections, match, view, T_camera_base, live);
  return_to_memory(match, live);
  drop_lost_tracks();
  start_tracks(detections);
  return tracks_;
}

// The time step to predict by, after checking the frame's inputs.
double Tracker::checked_time_step(const std::vector<Detection>& detections, const std::optional<Pose>& T_prev_curr,
                                  double dt_s) const {
  if (T_prev_curr) check_rigid(*T_prev_curr, "odometry T_prev_curr");
  if (std::isnan(dt_s)) dt_s = params_.frame_period_s;
  if (!std::isfinite(dt_s)) throw InvalidArgument("tracker: time step is infinite");
  if (dt_s < 0) throw InvalidArgument("tracker: time went backwards (dt = " + std::to_string(dt_s) + " s)");
  for (const Detection& d : detections)
    if (!d.position.allFinite() || !d.extent_m.allFinite() || !std::isfinite(d.yaw_rad))
      throw InvalidArgument("tracker: a detection has a non-finite position, extent or heading");
  return dt_s;
}

// Detections cut by the image border (part of the footprint outside it).
void Tracker::mark_cut_detections(const std::vector<Detection>& detections, const Camera* view,
                                  const Pose& T_camera_base) {
  detail::reserve_with_headroom(detection_cut_, detections.size());
  detail::reserve_with_headroom(footprint_cut_, detections.size());
  detection_cut_.assign(detections.size(), 0);
  footprint_cut_.assign(detections.size(), 0);
  if (!view) return;
  for (std::size_t b = 0; b < detections.size(); ++b) {
    const Detection& d = detections[b];
    detection_cut_[b] = !wholly_in_view(*view, T_camera_base, d.position, d.extent_m, d.yaw_rad);
    footprint_cut_[b] =
        detection_cut_[b] && !wholly_in_view(*view, T_camera_base, d.position, d.extent_m, d.yaw_rad, true);
  }
}

// Cost of every (track, detection) pair: squared Mahalanobis distance plus extent difference plus
// the frames the track went undetected in view (out of view is no sign that its object is gone);
// gated pairs are forbidden. Rows from `live` on are remembered tracks (see remembered_cost).
void Tracker::association_costs(const std::vector<Detection>& detections, std::size_t live, const Camera* view,
                                const Pose& T_camera_base) {
  const Vec3d eye = view ? Vec3d(view->T_base_camera->translation()) : Vec3d::Zero();
  const int held_after = std::max(1, params_.max_misses / 2);
  const int n = int(tracks_.size()), m = int(detections.size());
  // Room for the next frame too: its tracks will be about as many as this frame's detections.
  const std::size_t side = std::size_t(std::max(n, m));
  detail::reserve_with_headroom(cost_, side * side);
  cost_.assign(std::size_t(n) * m, kForbiddenCost);
  for (int a = 0; a < n; ++a) {
    const Track& t = tracks_[a];
    for (int b = 0; b < m; ++b) {
      const Detection& d = detections[b];
      if (std::size_t(a) >= live) {
        cost_[std::size_t(a) * m + b] = remembered_cost(t, d, detection_cut_[b]);
        continue;
      }
      if (detection_cut_[b] && !may_be_part_of(t, d)) continue;
      const double max_distance = params_.max_association_distance_m + cut_slack(t, detection_cut_[b]);
      // Putting a cut detection back whole moves it by at most half the track's footprint.
      const double reach = max_distance + (detection_cut_[b] ? 0.5 * t.extent_m.head<2>().norm() : 0.0);
      if ((d.position - t.position).squaredNorm() > reach * reach) continue;
      // Undetected for half the frames it may coast in view, a track is held to where it stood,
      // as it will be once remembered: a neighbour's detection nearby is not its object.
      if (t.misses + t.unseen >= held_after && !within_footprint(t, d, params_.memory_distance_m)) continue;
      const Vec3d y = measured_position(t, d, detection_cut_[b], view, T_camera_base) - t.position;
      if (y.squaredNorm() > max_distance * max_distance) continue;
      const double d2 = y.dot(innovation_covariance(params_, t, d, detection_cut_[b]).ldlt().solve(y));
      if (!(d2 <= params_.gate_chi2)) continue;
      if (view && shields(t, d, live, eye)) continue;
      // One behind the other on a line of sight: two objects. A detection whose footprint the
      // image border cuts (the visible part of its object: its centre is not the object's) only
      // when it is the farther one, coming out from behind the track's object.
      const int behind =
          view ? which_is_behind(eye, t.position, t.extent_m, t.yaw_rad, d.position, d.extent_m, d.yaw_rad) : 0;
      if (behind > 0 || (behind < 0 && !footprint_cut_[b])) continue;
      cost_[std::size_t(a) * m + b] =
          d2 + extent_cost(t, d, detection_cut_[b]) + params_.lost_frame_cost * std::min(kMaxLostFramesCost, t.misses);
    }
  }
}

// A small detection that is a piece of an object another confirmed track holds this frame (inside
// its footprint, at its height, at most half its narrower side across: a cup's handle seen apart
// from the body in some frames) is no other object. It does not take a track that went undetected,
// whose gate grew while it was hidden, away from where that track's object stood; it starts no
// track either (start_tracks). Larger pieces are left alone: a stack's objects, seen as one in
// some frames and apart in others, are that large.
void Tracker::release_pieces(const std::vector<Detection>& detections, std::vector<int>& match) const {
  for (std::size_t a = 0; a < tracks_.size(); ++a) {
    const int b = match[a];
    const Track& t = tracks_[a];
    if (b < 0 || t.misses + t.unseen == 0) continue;
    const Detection& d = detections[std::size_t(b)];
    if (piece_of(t, d)) continue;  // where the track's own object stood: it coming back into view
    for (std::size_t o = 0; o < tracks_.size(); ++o)
      if (o != a && match[o] >= 0 && tracks_[o].status != TrackStatus::kTentative &&
          d.extent_m.head<2>().maxCoeff() <= 0.5 * tracks_[o].extent_m.head<2>().minCoeff() &&
          piece_of(tracks_[o], d)) {
        match[a] = -1;
        break;
      }
  }
}

// The Kalman update of the matched tracks; the unmatched ones coast (a miss when they were in
// view and not last seen cut, else unseen).
void Tracker::correct_tracks(const std::vector<Detection>& detections, const std::vector<int>& match,
                             const Camera* view, const Pose& T_camera_base, std::size_t live) {
  detail::reserve_with_headroom(detection_used_, detections.size());
  detection_used_.assign(detections.size(), 0);
  for (int a = 0; a < int(tracks_.size()); ++a) {
    Track& t = tracks_[a];
    const int b = match[a];
    if (std::size_t(a) >= live && b < 0) continue;  // still remembered
    if (b < 0) {
      if (view && (t.last_seen_cut || !wholly_in_view(*view, T_camera_base, t.position, t.extent_m, t.yaw_rad))) {
        ++t.unseen;
      } else {
        ++t.misses;
        t.hidden_by = view ? hider_of(a, match, live, view->T_base_camera->translation()) : 0;
      }
      if (t.status == TrackStatus::kConfirmed) t.status = TrackStatus::kCoasting;
      t.velocity *= params_.coasting_velocity_decay;
      continue;
    }
    t.unseen = 0;
    t.hidden_by = 0;
    detection_used_[b] = 1;
    const Detection& d = detections[b];
    const bool cut = t.last_seen_cut = detection_cut_[b];
    if (std::size_t(a) >= live) {
      restart_at(t, d);  // back where it stood: the detection tells where, as for a new track
    } else {
      // H = [I 0]: P H^T is P's first three columns, H P its first three rows.
      const Eigen::Matrix<double, 6, 3> K =
          t.covariance.block<6, 3>(0, 0) * innovation_covariance(params_, t, d, cut).inverse();
      Eigen::Matrix<double, 6, 1> x;
      x << t.position, t.velocity;
      x += K * (measured_position(t, d, cut, view, T_camera_base) - t.position);
      t.position = x.head<3>();
      t.velocity = x.tail<3>();
      t.covariance -= (K * t.covariance.block<3, 6>(0, 0)).eval();
      t.covariance = 0.5 * (t.covariance + t.covariance.transpose()).eval();
    }
    if (!cut) {  // a cut detection's box is the visible part's
      t.seen_whole = true;
      t.extent_m = (1 - params_.extent_smoothing) * t.extent_m + params_.extent_smoothing * d.extent_m;
      t.yaw_rad += params_.extent_smoothing * axis_difference(d.yaw_rad, t.yaw_rad);
    }
    t.detection = b;
    ++t.hits;
    t.misses = 0;
    if (t.status == TrackStatus::kCoasting || (t.status == TrackStatus::kTentative && t.hits >= params_.confirm_hits))
      t.status = TrackStatus::kConfirmed;
  }
}

// The remembered tracks (rows from `live` on) that no detection took go back to the memory.
void Tracker::return_to_memory(const std::vector<int>& match, std::size_t live) {
  std::size_t kept = live;
  for (std::size_t a = live; a < tracks_.size(); ++a) {
    if (match[a] < 0)
      memory_.push_back(tracks_[a]);
    else
      tracks_[kept++] = tracks_[a];
  }
  tracks_.resize(kept);
}

// Drops the tracks that went too long without detections; the confirmed ones are remembered where
// they stood (a static object hidden behind another one for a while is still there).
void Tracker::drop_lost_tracks() {
  std::erase_if(tracks_, [&](const Track& t) {
    if (t.status == TrackStatus::kTentative) return t.misses + t.unseen > params_.max_tentative_misses;
    if (t.misses <= params_.max_misses && t.unseen <= params_.max_unseen_frames) return false;
    if (params_.memory_frames > 0) {  // a confirmed track: an object
      if (memory_.size() >= kMaxRemembered)
        memory_.erase(std::max_element(memory_.begin(), memory_.end(),
                                       [](const Track& a, const Track& b) { return a.unseen < b.unseen; }));
      Track& m = memory_.emplace_back(t);
      m.unseen = 0;
      m.velocity.setZero();
    }
    return true;
  });
}

// The live track, detected this frame, that stands in front of track `a` (missed in view this
// frame), or 0.
int Tracker::hider_of(int a, const std::vector<int>& match, std::size_t live, const Vec3d& eye) const {
  for (std::size_t o = 0; o < live; ++o)
    if (int(o) != a && match[o] >= 0 && tracks_[o].status != TrackStatus::kTentative &&
        hides(eye, tracks_[o], tracks_[a]))
      return tracks_[o].id;
  return 0;
}

// Whether a detection lies where an object stood that track `t` hid (an undetected or remembered
// track whose object was behind it): then it is that object coming out from behind it, not the
// track's own. A board taken away from in front of a box does not take the box's identity.
bool Tracker::shields(const Track& t, const Detection& d, std::size_t live, const Vec3d& eye) const {
  bool behind_hidden = false;
  for (std::size_t h = 0; h < tracks_.size() && !behind_hidden; ++h) {
    const Track& hidden = tracks_[h];
    behind_hidden = hidden.hidden_by == t.id && (h >= live || hidden.misses > 0) &&
                    within_footprint(hidden, d, params_.memory_distance_m);
  }
  if (!behind_hidden) return false;
  // Only a detection beyond the track's back (its own object's detection is about at its centre).
  const Vec2d ray = (t.position - eye).head<2>();
  if (!(ray.norm() > kMinViewDepth_m)) return false;
  const Vec2d along = ray.normalized();
  return (d.position - t.position).head<2>().dot(along) > 0.5 * size_along(t.extent_m, t.yaw_rad, along);
}

// The association cost of a remembered track and a detection: allowed when the detection's centre
// is within the track's footprint (widened by memory_distance_m) and half its height of where it
// stood, and the detection is no larger than it (a part of it may still be hidden); then the cost
// of a track lost for long plus the extent difference plus the squared offset in units of
// memory_distance_m.
double Tracker::remembered_cost(const Track& m, const Detection& d, bool cut) const {
  const double margin = params_.memory_distance_m;
  if (!within_footprint(m, d, margin)) return kForbiddenCost;
  if (d.extent_m.head<2>().maxCoeff() > m.extent_m.head<2>().maxCoeff() + 2 * margin ||
      d.extent_m.z() > m.extent_m.z() + margin)
    return kForbiddenCost;
  return params_.lost_frame_cost * kMaxLostFramesCost + extent_cost(m, d, cut) +
         (d.position - m.position).squaredNorm() / std::max(margin * margin, 1e-6);
}

// The association cost of the extent difference. A detection cut by the image border is the
// visible part of its object: smaller than the track along some axes, never larger. Counted both
// ways, a box coming into view was given to a thin neighbour's track, whose size its visible
// sliver matched, and the neighbours' identities cascaded.
double Tracker::extent_cost(const Track& t, const Detection& d, bool cut) const {
  const Vec3d difference = d.extent_m - t.extent_m;
  const double sum = cut ? difference.cwiseMax(0.0).sum() : difference.cwiseAbs().sum();
  return params_.extent_weight * sum / kExtentCostUnit_m;
}

// A track's state from a detection alone: at its position, standing still, as uncertain as it.
void Tracker::restart_at(Track& t, const Detection& d) const {
  t.position = d.position;
  t.velocity.setZero();
  const double sigma = measurement_sigma(params_, d);
  t.covariance.setZero();
  t.covariance.block<3, 3>(0, 0) = Mat3d::Identity() * sigma * sigma;
  t.covariance.block<3, 3>(3, 3) =
      Mat3d::Identity() * params_.initial_speed_sigma_m_per_s * params_.initial_speed_sigma_m_per_s;
}

// A new track per unmatched detection, unless it is a piece of an object a confirmed track follows.
void Tracker::start_tracks(const std::vector<Detection>& detections) {
  detail::reserve_with_headroom(
      tracks_, tracks_.size() + std::size_t(std::count(detection_used_.begin(), detection_used_.end(), 0)));
  for (std::size_t b = 0; b < detections.size(); ++b) {
    if (detection_used_[b]) continue;
    const Detection& d = detections[b];
    const auto split_off = [&](const Track& t) {
      return t.age > 0 && t.detection >= 0 && t.status == TrackStatus::kConfirmed && piece_of(t, d);
    };
    if (std::any_of(tracks_.begin(), tracks_.end(), split_off)) continue;
    Track t;
    t.id = next_id_++;
    restart_at(t, d);
    t.extent_m = d.extent_m;
    t.yaw_rad = d.yaw_rad;
    t.last_seen_cut = detection_cut_[b];
    t.seen_whole = !detection_cut_[b];
    t.detection = int(b);
    t.hits = 1;
    if (params_.confirm_hits <= 1) t.status = TrackStatus::kConfirmed;
    tracks_.push_back(t);
  }
}

}  // namespace tablegrasp::tracking
