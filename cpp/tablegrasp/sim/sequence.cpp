#include "tablegrasp/sim/sequence.hpp"
#include "tablegrasp/core/math.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::sim {

void SequenceParams::visit(ParamVisitor& v) {
  v.field("frames", frames, "frames in a sequence");
  v.field("frame_period_s", frame_period_s, "time between frames");
  v.field("drive_amplitude_m", drive_amplitude_m, "the robot drives back and forth this far along x");
  v.field("sidestep_amplitude_m", sidestep_amplitude_m, "...and this far along y");
  v.field("turn_amplitude_deg", turn_amplitude_deg, "...and turns this far either way");
  v.field("odometry_noise_m", odometry_noise_m, "odometry translation noise per frame and axis");
  v.field("odometry_noise_deg", odometry_noise_deg, "odometry heading noise per frame");
  v.field("odometry_scale_error", odometry_scale_error, "odometry overestimates the travel by this fraction");
  v.field("moved_object_shift_m", moved_object_shift_m, "one object is moved this far by hand mid-sequence (0: none)");
  v.field("blank_frame", blank_frame, "one frame without depth");
}

void SequenceParams::validate() const {
  if (frames < 2 || frames > 100000) check::fail("sequence.frames", frames, "must be in [2, 100000]");
  check::positive("sequence.frame_period_s", frame_period_s);
  check::in_range("sequence.drive_amplitude_m", drive_amplitude_m, 0.0, 1.0);
  check::in_range("sequence.sidestep_amplitude_m", sidestep_amplitude_m, 0.0, 1.0);
  check::in_range("sequence.turn_amplitude_deg", turn_amplitude_deg, 0.0, 90.0);
  check::non_negative("sequence.odometry_noise_m", odometry_noise_m);
  check::non_negative("sequence.odometry_noise_deg", odometry_noise_deg);
  check::in_range("sequence.odometry_scale_error", odometry_scale_error, -0.5, 0.5);
  check::in_range("sequence.moved_object_shift_m", moved_object_shift_m, 0.0, 1.0);
}

void SynthParams::visit(ParamVisitor& v) {
  v.section("scene", "synthetic scene layout", [this](ParamVisitor& s) { scene.visit(s); });
  v.section("sensor", "simulated depth sensor", [this](ParamVisitor& s) { sensor.visit(s); });
  v.section("sequence", "synthetic sequences (synth --sequence)", [this](ParamVisitor& s) { sequence.visit(s); });
}

void SynthParams::validate() const {
  scene.validate();
  sensor.validate();
  sequence.validate();
}

namespace {

Pose planar(double x, double y, double yaw) { return planar_pose(x, y, 0.0, yaw); }

void move_shapes(const Pose& T, std::vector<Shape>& shapes) {
  for (Shape& s : shapes) s.T_world_shape = T * s.T_world_shape;
}

// Where a hand puts `moved` down, `shift_m` from where it stood: towards the surface's middle if
// that spot is free (on the surface, kMinGap clear of every other object), else the free
// direction nearest to it; else the direction with the most room (crowded tables).
Vec2d hand_move_step(const Scene& world, const ObjectTruth& moved, double shift_m) {
  constexpr double kMinGap = 0.03, kEdgeMargin = 0.02;
  const Vec2d from = moved.pose.translation().head<2>();
  const double r = moved.footprint_radius();
  Vec2d centre = Vec2d::Zero();
  for (const Vec2d& p : world.support.outline) centre += p / double(world.support.outline.size());
  // Room at a spot: the least of its clearance to the others and its distance inside the outline
  // (counter-clockwise, so the inside is to each edge's left), both beyond what is needed.
  const auto room = [&](const Vec2d& xy) {
    double least = std::numeric_limits<double>::infinity();
    const auto& outline = world.support.outline;
    for (std::size_t i = 0; i < outline.size(); ++i) {
      const Vec2d a = outline[i], edge = (outline[(i + 1) % outline.size()] - a).normalized();
      least = std::min(least, edge.x() * (xy - a).y() - edge.y() * (xy - a).x() - r - kEdgeMargin);
    }
    for (const ObjectTruth& other : world.objects)
      if (other.label != moved.label)
        least =
            std::min(least, (other.pose.translation().head<2>() - xy).norm() - r - other.footprint_radius() - kMinGap);
    return least;
  };
  const Vec2d towards = centre - from;
  const double heading = towards.norm() > 1e-6 ? std::atan2(towards.y(), towards.x()) : 0.0;
  Vec2d best = Vec2d::Zero();
  double best_room = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 24; ++k) {  // 0, +15, -15, +30, ..., 180 degrees off the middle
    const double a = heading + (k % 2 ? 1 : -1) * ((k + 1) / 2) * kPi / 12;
    const Vec2d step = shift_m * Vec2d(std::cos(a), std::sin(a));
    const double spot_room = room(from + step);
    if (spot_room >= 0) return step;
    if (spot_room > best_room) best_room = spot_room, best = step;
  }
  return best;
}

}  // namespace

std::vector<SequenceFrame> generate_sequence(std::uint64_t seed, const SceneParams& scene_params,
                                             const SequenceParams& params) {
  params.validate();
  // The world is frame 0's base frame: a tabletop with a few objects, seen from its start pose.
  Scene world = generate_scene(Family::kTabletop, seed, 0, scene_params);
  for (std::uint64_t s = seed + 1; world.objects.size() < 3 && s < seed + 50; ++s)
    world = generate_scene(Family::kTabletop, s, 0, scene_params);
  std::mt19937_64 rng(seed ^ 0x5EC0E1CEull);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const double turn = deg_to_rad(params.turn_amplitude_deg);
  const double period = params.frames * params.frame_period_s;
  const int move_at = params.moved_object_shift_m > 0 ? params.frames / 2 : -1;
  const int blank_at = params.blank_frame ? params.frames / 3 : -1;
  const int moved_label = world.objects.empty() ? -1 : world.objects.back().label;

  std::vector<SequenceFrame> frames(params.frames);
  Pose previous_true = Pose::Identity();
  for (int k = 0; k < params.frames; ++k) {
    SequenceFrame& f = frames[k];
    f.time_s = k * params.frame_period_s;
    const double phase = 2 * kPi * f.time_s / period;
    // A smooth loop: back and forth, sideways, turning left and right (objects leave the view).
    f.T_world_base = planar(-params.drive_amplitude_m * (1 - std::cos(phase)),
                            params.sidestep_amplitude_m * std::sin(phase), turn * std::sin(2 * phase));
    if (k > 0) {
      const Pose true_step = previous_true.inverse() * f.T_world_base;
      const Vec3d t = true_step.translation() * (1 + params.odometry_scale_error);
      const double yaw =
          std::atan2(true_step.linear()(1, 0), true_step.linear()(0, 0)) * (1 + params.odometry_scale_error);
      const double noise_deg = params.odometry_noise_deg * gaussian(rng);
      f.odometry_T_prev_curr = planar(t.x() + params.odometry_noise_m * gaussian(rng),
                                      t.y() + params.odometry_noise_m * gaussian(rng), yaw + deg_to_rad(noise_deg));
    } else {
      f.odometry_T_prev_curr = Pose::Identity();
    }
    previous_true = f.T_world_base;
    if (k == move_at) {
      // Moved by hand to a free spot on the table, and left there.
      for (ObjectTruth& o : world.objects)
        if (o.label == moved_label) {
          const Vec2d step = hand_move_step(world, o, params.moved_object_shift_m);
          const Pose shift = planar(step.x(), step.y(), 0.0);
          o.pose = shift * o.pose;
          move_shapes(shift, o.parts);
        }
      f.moved_label = moved_label;
    }
    f.blank = k == blank_at;
    // This frame's scene in its own base frame; the camera rides on the robot.
    f.scene = world;
    f.scene.index = k;
    const Pose T_base_world = f.T_world_base.inverse();
    move_shapes(T_base_world, f.scene.environment);
    for (ObjectTruth& o : f.scene.objects) {
      o.pose = T_base_world * o.pose;
      move_shapes(T_base_world, o.parts);
    }
    for (Vec2d& p : f.scene.support.outline) p = (T_base_world * Vec3d(p.x(), p.y(), 0)).head<2>();
  }
  return frames;
}

}  // namespace tablegrasp::sim
