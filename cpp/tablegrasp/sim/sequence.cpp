#include "tablegrasp/sim/sequence.hpp"
#include "tablegrasp/core/math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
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
  v.field("hide_frames", hide_frames,
          "from a sixth of the sequence on, a box stands this many frames in front of one object, hiding it (0: none)");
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
  if (hide_frames < 0) check::fail("sequence.hide_frames", hide_frames, "must be >= 0");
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

constexpr double kMinGap = 0.03, kEdgeMargin = 0.02;

// How far a footprint of radius `r` at `xy` is clear, beyond what it needs, of the surface's edge
// (the outline is counter-clockwise, so the inside is to each edge's left) and of every object
// but `except`: negative when it does not fit.
double room_at(const Scene& world, const Vec2d& xy, double r, int except) {
  double least = std::numeric_limits<double>::infinity();
  const auto& outline = world.support.outline;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec2d a = outline[i], edge = (outline[(i + 1) % outline.size()] - a).normalized();
    least = std::min(least, edge.x() * (xy - a).y() - edge.y() * (xy - a).x() - r - kEdgeMargin);
  }
  for (const ObjectTruth& other : world.objects)
    if (other.label != except)
      least =
          std::min(least, (other.pose.translation().head<2>() - xy).norm() - r - other.footprint_radius() - kMinGap);
  return least;
}

// Whether `o` stands on the surface itself with nothing on it (a hand can move it, a box hide it).
bool stands_alone(const Scene& world, const ObjectTruth& o) {
  constexpr double kTolerance_m = 1e-3;
  if (std::abs(o.pose.translation().z() - world.support.height_m) > kTolerance_m) return false;
  for (const ObjectTruth& other : world.objects)
    if (other.label != o.label && other.pose.translation().z() > o.pose.translation().z() + kTolerance_m &&
        (other.pose.translation() - o.pose.translation()).head<2>().norm() < o.footprint_radius())
      return false;
  return true;
}

// Where a hand puts `moved` down, `shift_m` from where it stood: towards the surface's middle if
// that spot is free (on the surface, kMinGap clear of every other object), else the free
// direction nearest to it; else the direction with the most room (crowded tables).
Vec2d hand_move_step(const Scene& world, const ObjectTruth& moved, double shift_m) {
  const Vec2d from = moved.pose.translation().head<2>();
  Vec2d centre = Vec2d::Zero();
  for (const Vec2d& p : world.support.outline) centre += p / double(world.support.outline.size());
  const auto room = [&](const Vec2d& xy) { return room_at(world, xy, moved.footprint_radius(), moved.label); };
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

// Whether `p` projects well inside the image (a tenth of its size from the border) of the camera
// at `T_world_camera`.
bool well_in_view(const Camera& camera, const Pose& T_world_camera, const Vec3d& p) {
  const Vec3d c = T_world_camera.inverse() * p;
  const auto& k = camera.intrinsics;
  if (c.z() <= 0) return false;
  const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
  return u > 0.1 * k.width && u < 0.9 * k.width && v > 0.1 * k.height && v < 0.9 * k.height;
}

// A box standing between the camera at `T_world_camera` and one of the objects well in its view,
// wider and taller than it so that it hides it, 3 cm in front of it; none when no such object has
// room for one in front. Returns the box and the hidden object's label.
std::optional<std::pair<ObjectTruth, int>> box_hiding_an_object(const Scene& world, const Pose& T_world_camera,
                                                                int except) {
  constexpr double kThickness_m = 0.04, kGap_m = 0.03, kMaxHeight_m = 0.45;
  const Vec2d camera_xy = T_world_camera.translation().head<2>();
  for (const ObjectTruth& target : world.objects) {
    if (target.label == except || !stands_alone(world, target) ||
        !well_in_view(world.camera, T_world_camera, target.pose.translation()))
      continue;
    const Vec2d at = target.pose.translation().head<2>(), towards_camera = (camera_xy - at).normalized();
    const double width = std::clamp(2 * target.footprint_radius() + 0.1, 0.15, 0.3);
    // As high as the line of sight to the target's far top edge where the box stands, and 2 cm
    // more (the robot moves); lower than the 0.5 m beyond which things are no objects.
    const double camera_height = T_world_camera.translation().z() - world.support.height_m;
    const double target_top = target.pose.translation().z() - world.support.height_m + target.dimensions_m.z();
    const double to_far_edge = (camera_xy - at).norm() + target.footprint_radius();
    const double to_box = to_far_edge - 2 * target.footprint_radius() - kGap_m;
    const double height = camera_height - (camera_height - target_top) * to_box / to_far_edge + 0.02;
    if (height > kMaxHeight_m) continue;
    ObjectTruth box;
    box.type = "box";
    box.label = std::uint16_t(kFirstObjectLabel + world.objects.size());
    box.dimensions_m = Vec3d(kThickness_m, width, height);
    const Vec2d xy = at + towards_camera * (target.footprint_radius() + kGap_m + kThickness_m / 2);
    // Room along its width: discs of its thickness every half thickness.
    const Vec2d across(-towards_camera.y(), towards_camera.x());
    bool fits = true;
    for (double t = -width / 2; t <= width / 2 && fits; t += kThickness_m / 2)
      fits = room_at(world, xy + t * across, kThickness_m / 2, target.label) >= 0;
    if (!fits) continue;
    box.pose = planar_pose(xy.x(), xy.y(), world.support.height_m, std::atan2(towards_camera.y(), towards_camera.x()));
    box.parts.push_back(Shape::box(box.pose * planar_pose(0, 0, height / 2, 0), box.dimensions_m / 2, box.label));
    return std::pair{box, int(target.label)};
  }
  return std::nullopt;
}

}  // namespace

std::vector<SequenceFrame> generate_sequence(std::uint64_t seed, const SceneParams& scene_params,
                                             const SequenceParams& params, Family family) {
  params.validate();
  if (family == Family::kEmptyTable || family == Family::kNoTable)
    throw InvalidArgument("a sequence needs objects on a table: family " + family_name(family) + " has none");
  // The world is frame 0's base frame: a table with a few objects, seen from its start pose.
  // (At least three objects: the next scenes of this seed until one has them.)
  Scene world = generate_scene(family, seed, 0, scene_params);
  for (int index = 1; world.objects.size() < 3 && index < 50; ++index)
    world = generate_scene(family, seed, index, scene_params);
  std::mt19937_64 rng(seed ^ 0x5EC0E1CEull);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const double turn = deg_to_rad(params.turn_amplitude_deg);
  const double period = params.frames * params.frame_period_s;
  const int move_at = params.moved_object_shift_m > 0 ? params.frames / 2 : -1;
  const int blank_at = params.blank_frame ? params.frames / 3 : -1;
  int moved_label = -1;  // the last object a hand can lift (nothing stands on it)
  for (const ObjectTruth& o : world.objects)
    if (stands_alone(world, o)) moved_label = o.label;
  const int hide_from = params.hide_frames > 0 ? params.frames / 6 : -1, hide_until = hide_from + params.hide_frames;
  int hidden_label = -1, hiding_box = -1;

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
    if (k == hide_from) {
      if (auto hiding = box_hiding_an_object(world, f.T_world_base * *world.camera.T_base_camera, moved_label)) {
        hiding_box = hiding->first.label;
        hidden_label = hiding->second;
        world.objects.push_back(std::move(hiding->first));
      }
    }
    if (k == hide_until) std::erase_if(world.objects, [&](const ObjectTruth& o) { return o.label == hiding_box; });
    if (k >= hide_from && k < hide_until) f.hidden_label = hidden_label;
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
