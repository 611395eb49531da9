#include "tablegrasp/tracking/tracker.hpp"

#include <cmath>
#include <numbers>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/tracking/hungarian.hpp"

namespace tablegrasp::tracking {

using Mat6 = Eigen::Matrix<double, 6, 6>;

void TrackerParams::visit(ParamVisitor& v) {
  v.field("acceleration_noise_m_per_s2", acceleration_noise_m_per_s2, "white-noise acceleration of the objects");
  v.field("measurement_noise_m", measurement_noise_m, "position noise of a detection");
  v.field("measurement_noise_per_extent", measurement_noise_per_extent, "extra position noise per metre of the detection's largest extent");
  v.field("initial_speed_sigma_m_per_s", initial_speed_sigma_m_per_s, "velocity uncertainty of a new track");
  v.field("odometry_translation_noise_m", odometry_translation_noise_m, "odometry position noise per frame");
  v.field("odometry_rotation_noise_deg", odometry_rotation_noise_deg, "odometry heading noise per frame");
  v.field("gate_chi2", gate_chi2, "squared Mahalanobis distance beyond which a detection never joins a track");
  v.field("max_association_distance_m", max_association_distance_m, "distance beyond which a detection never joins a track");
  v.field("extent_weight", extent_weight, "association cost per 5 cm of extent difference");
  v.field("lost_frame_cost", lost_frame_cost, "association cost per frame (up to 10) a track went without a detection");
  v.field("extent_smoothing", extent_smoothing, "weight of a new extent in the track's smoothed extent");
  v.field("coasting_velocity_decay", coasting_velocity_decay, "a coasting track's velocity shrinks by this factor per frame (objects on tables stop)");
  v.field("confirm_hits", confirm_hits, "hits that confirm a tentative track");
  v.field("max_tentative_misses", max_tentative_misses, "misses after which a tentative track is dropped (more than this)");
  v.field("max_misses", max_misses, "frames in view a confirmed track coasts without detections before it is dropped");
  v.field("max_unseen_frames", max_unseen_frames, "frames out of the camera's view a track is kept");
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
  if (confirm_hits < 1) check::fail("tracker.confirm_hits", confirm_hits, "must be >= 1");
  if (max_tentative_misses < 0) check::fail("tracker.max_tentative_misses", max_tentative_misses, "must be >= 0");
  if (max_misses < 0) check::fail("tracker.max_misses", max_misses, "must be >= 0");
  if (max_unseen_frames < 0) check::fail("tracker.max_unseen_frames", max_unseen_frames, "must be >= 0");
  check::positive("tracker.frame_period_s", frame_period_s);
}

const char* track_status_name(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative: return "tentative";
    case TrackStatus::kConfirmed: return "confirmed";
    case TrackStatus::kCoasting: return "coasting";
  }
  return "?";
}

Tracker::Tracker(const TrackerParams& params) : params_(params) { params_.validate(); }

void Tracker::reset() {
  tracks_.clear();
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
  // The robot moved by T_prev_curr: a point p_prev of the old base frame is T_curr_prev p_prev.
  const Pose T_curr_prev = T_prev_curr ? Pose(T_prev_curr->inverse()) : Pose::Identity();
  const Mat3d R = T_curr_prev.linear();
  Mat6 J = Mat6::Zero();
  J.block<3, 3>(0, 0) = J.block<3, 3>(3, 3) = R;
  const double rot_noise = params_.odometry_rotation_noise_deg * std::numbers::pi / 180.0;
  for (Track& t : tracks_) {
    Eigen::Matrix<double, 6, 1> x;
    x << t.position, t.velocity;
    x = F * x;
    Mat6 P = F * t.covariance * F.transpose() + Q;
    if (T_prev_curr) {
      t.position = T_curr_prev * Vec3d(x.head<3>());
      t.velocity = R * x.tail<3>();
      P = J * P * J.transpose();
      // Odometry error: a translation error plus a heading error swinging the track around the robot.
      const double lever = rot_noise * t.position.head<2>().norm();
      P.block<3, 3>(0, 0) += Mat3d::Identity() * (params_.odometry_translation_noise_m * params_.odometry_translation_noise_m + lever * lever);
    } else {
      t.position = x.head<3>();
      t.velocity = x.tail<3>();
    }
    t.covariance = P;
    t.detection = -1;
    ++t.age;
  }
}

namespace {

// Whether a base-frame point projects into the camera's image (with a small margin).
bool in_view(const Camera& camera, const Vec3d& p_base) {
  const Vec3d c = camera.T_base_camera->inverse() * p_base;
  if (c.z() <= 0.1) return false;
  const auto& k = camera.intrinsics;
  const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
  const double margin = 0.02 * k.width;
  return u >= margin && v >= margin && u <= k.width - margin && v <= k.height - margin;
}

// Position noise of a detection: larger for larger objects, whose visible part shifts with the view.
double measurement_sigma(const TrackerParams& p, const Detection& d) {
  return p.measurement_noise_m + p.measurement_noise_per_extent * d.extent_m.maxCoeff();
}

// Innovation covariance of a detection against a track.
Mat3d innovation_covariance(const TrackerParams& p, const Track& t, const Detection& d) {
  const double sigma = measurement_sigma(p, d);
  return t.covariance.block<3, 3>(0, 0) + Mat3d::Identity() * sigma * sigma;
}

}  // namespace

const std::vector<Track>& Tracker::update(const std::vector<Detection>& detections,
                                          const std::optional<Pose>& T_prev_curr, double dt_s, const Camera* view) {
  if (view && !view->T_base_camera) view = nullptr;  // no pose: every track counts as in view
  if (T_prev_curr) check_rigid(*T_prev_curr, "odometry T_prev_curr");
  if (std::isnan(dt_s)) dt_s = params_.frame_period_s;
  if (!std::isfinite(dt_s)) throw InvalidArgument("tracker: time step is infinite");
  if (dt_s < 0) throw InvalidArgument("tracker: time went backwards (dt = " + std::to_string(dt_s) + " s)");
  for (const Detection& d : detections)
    if (!d.position.allFinite() || !d.extent_m.allFinite())
      throw InvalidArgument("tracker: a detection has a non-finite position or extent");

  predict(T_prev_curr, dt_s);

  // Cost of every (track, detection) pair: squared Mahalanobis distance plus extent difference;
  // gated pairs are forbidden.
  const int n = int(tracks_.size()), m = int(detections.size());
  constexpr double kForbidden = 1e18;
  cost_.assign(std::size_t(n) * m, kForbidden);
  const double max_d2 = params_.max_association_distance_m * params_.max_association_distance_m;
  for (int a = 0; a < n; ++a) {
    const Track& t = tracks_[a];
    for (int b = 0; b < m; ++b) {
      const Detection& d = detections[b];
      const Vec3d y = d.position - t.position;
      if (y.squaredNorm() > max_d2) continue;
      const double d2 = y.dot(innovation_covariance(params_, t, d).ldlt().solve(y));
      if (!(d2 <= params_.gate_chi2)) continue;
      cost_[std::size_t(a) * m + b] = d2 + params_.extent_weight * (d.extent_m - t.extent_m).cwiseAbs().sum() / 0.05 +
                                      params_.lost_frame_cost * std::min(10, t.misses + t.unseen);
    }
  }
  const std::vector<int> match = solve_assignment(cost_, n, m, kForbidden);

  // Correct the matched tracks.
  detection_used_.assign(m, 0);
  for (int a = 0; a < n; ++a) {
    Track& t = tracks_[a];
    const int b = match[a];
    if (b < 0) {
      if (view && !in_view(*view, t.position)) ++t.unseen;
      else ++t.misses;
      if (t.status == TrackStatus::kConfirmed) t.status = TrackStatus::kCoasting;
      t.velocity *= params_.coasting_velocity_decay;
      continue;
    }
    t.unseen = 0;
    detection_used_[b] = 1;
    const Detection& d = detections[b];
    // H = [I 0]: P H^T is P's first three columns, H P its first three rows.
    const Eigen::Matrix<double, 6, 3> K = t.covariance.block<6, 3>(0, 0) * innovation_covariance(params_, t, d).inverse();
    Eigen::Matrix<double, 6, 1> x;
    x << t.position, t.velocity;
    x += K * (d.position - t.position);
    t.position = x.head<3>();
    t.velocity = x.tail<3>();
    t.covariance -= (K * t.covariance.block<3, 6>(0, 0)).eval();
    t.covariance = 0.5 * (t.covariance + t.covariance.transpose()).eval();
    t.extent_m = (1 - params_.extent_smoothing) * t.extent_m + params_.extent_smoothing * d.extent_m;
    t.detection = b;
    ++t.hits;
    t.misses = 0;
    if (t.status == TrackStatus::kCoasting || (t.status == TrackStatus::kTentative && t.hits >= params_.confirm_hits))
      t.status = TrackStatus::kConfirmed;
  }
  // Drop lost tracks; start tentative ones from the unmatched detections.
  std::erase_if(tracks_, [&](const Track& t) {
    if (t.status == TrackStatus::kTentative) return t.misses + t.unseen > params_.max_tentative_misses;
    return t.misses > params_.max_misses || t.unseen > params_.max_unseen_frames;
  });
  for (int b = 0; b < m; ++b) {
    if (detection_used_[b]) continue;
    Track t;
    t.id = next_id_++;
    t.position = detections[b].position;
    t.extent_m = detections[b].extent_m;
    const double sigma = measurement_sigma(params_, detections[b]);
    t.covariance.setZero();
    t.covariance.block<3, 3>(0, 0) = Mat3d::Identity() * sigma * sigma;
    t.covariance.block<3, 3>(3, 3) = Mat3d::Identity() * params_.initial_speed_sigma_m_per_s * params_.initial_speed_sigma_m_per_s;
    t.detection = b;
    t.hits = 1;
    if (params_.confirm_hits <= 1) t.status = TrackStatus::kConfirmed;
    tracks_.push_back(t);
  }
  return tracks_;
}

}  // namespace tablegrasp::tracking
