#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/core/math.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <random>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::sim {

// ---------------------------------------------------------------------------------------------
// Parameters

void SceneParams::visit(ParamVisitor& v) {
  v.field("image_width_px", image_width_px, "rendered image width (640 and 160 are the reference sizes)");
  v.field("image_height_px", image_height_px, "rendered image height");
  v.field("focal_px_at_640", focal_px_at_640, "focal length fx = fy at 640 px width, scaled with the width");
  v.field("min_camera_height_m", min_camera_height_m, "lowest camera height above the floor");
  v.field("max_camera_height_m", max_camera_height_m, "highest camera height above the floor");
  v.field("min_pitch_deg", min_pitch_deg, "least downward pitch of the camera");
  v.field("max_pitch_deg", max_pitch_deg, "largest downward pitch of the camera");
  v.field("max_objects", max_objects, "tabletop family: up to this many objects");
  v.field("min_gap_m", min_gap_m, "tabletop family: least gap between object footprints");
  v.field("clutter_min_gap_m", clutter_min_gap_m, "clutter family: least gap between neighbours");
  v.field("clutter_max_gap_m", clutter_max_gap_m, "clutter family: largest gap between neighbours");
  v.field("robot_at_table", robot_at_table,
          "table families: the robot stands at the table (head 0.6-0.8 m above it), objects within arm's reach");
}

void SceneParams::validate() const {
  if (image_width_px < 8 || image_width_px > 4096)
    check::fail("scene.image_width_px", image_width_px, "must be in [8, 4096]");
  if (image_height_px < 8 || image_height_px > 4096)
    check::fail("scene.image_height_px", image_height_px, "must be in [8, 4096]");
  check::positive("scene.focal_px_at_640", focal_px_at_640);
  check::in_range("scene.min_camera_height_m", min_camera_height_m, 0.3, 3.0);
  check::in_range("scene.max_camera_height_m", max_camera_height_m, min_camera_height_m, 3.0);
  check::in_range("scene.min_pitch_deg", min_pitch_deg, 5.0, 85.0);
  check::in_range("scene.max_pitch_deg", max_pitch_deg, min_pitch_deg, 85.0);
  if (max_objects < 1 || max_objects > 30) check::fail("scene.max_objects", max_objects, "must be in [1, 30]");
  check::in_range("scene.min_gap_m", min_gap_m, 0.0, 1.0);
  check::in_range("scene.clutter_min_gap_m", clutter_min_gap_m, 0.0, 1.0);
  check::in_range("scene.clutter_max_gap_m", clutter_max_gap_m, clutter_min_gap_m, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Names

namespace {

const std::vector<std::string> kFamilyNames = {"single",      "tabletop",   "clutter",   "shelf",   "far_table",
                                               "empty_table", "no_table",   "article",   "stacked", "against_wall",
                                               "crowded",     "side_table", "wall_shelf"};
const std::vector<std::string> kArticleObjects = {"banana", "filter_box", "tea_box", "cup",
                                                  "glue",   "bowl",       "cloth",   "pen"};
const std::vector<std::string> kRandomObjects = {"box", "cylinder", "sphere", "banana", "filter_box", "tea_box",
                                                 "cup", "glue",     "bowl",   "cloth",  "pen"};
const std::vector<std::string> kShelfObjects = {"tea_box", "cup", "bowl", "pen"};

}  // namespace

const std::vector<std::string>& family_names() { return kFamilyNames; }
const std::vector<std::string>& article_object_types() { return kArticleObjects; }

Family family_from_name(const std::string& name) {
  for (std::size_t i = 0; i < kFamilyNames.size(); ++i)
    if (kFamilyNames[i] == name) return Family(i);
  std::string choices;
  for (const auto& f : kFamilyNames) choices += (choices.empty() ? "" : ", ") + f;
  throw InvalidArgument("unknown scene family '" + name + "' (choose one of: " + choices + ")");
}

std::string family_name(Family family) { return kFamilyNames[int(family)]; }

// ---------------------------------------------------------------------------------------------
// Generation

namespace {

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() = Vec3d(x, y, z);
  return T;
}

// An axis-aligned (in its own yaw frame) horizontal rectangle: a table top or a shelf board.
struct Surface {
  Pose T_base_surface = Pose::Identity();  // centre of the top face, z up
  double depth_m = 0, width_m = 0;         // along the surface's x and y
  double height_m() const { return T_base_surface.translation().z(); }
  Vec2d to_local(const Vec2d& p) const {
    const Vec3d q = T_base_surface.inverse() * Vec3d(p.x(), p.y(), height_m());
    return q.head<2>();
  }
};

class Generator {
 public:
  Generator(Family family, std::uint64_t seed, int index, const SceneParams& params)
      : family_(family),
        params_(params),
        rng_(seed * 0x9E3779B97F4A7C15ull + std::uint64_t(index) * 0xBF58476D1CE4E5B9ull +
             std::uint64_t(family) * 0x94D049BB133111EBull + 1) {
    scene_.family = family_name(family);
    scene_.seed = seed;
    scene_.index = index;
  }

  Scene build() {
    setup_camera_intrinsics();
    const double camera_height = uniform(params_.min_camera_height_m, params_.max_camera_height_m);
    add_floor();
    switch (family_) {
      case Family::kNoTable: {
        const double pitch = deg_to_rad(uniform(params_.min_pitch_deg, params_.max_pitch_deg));
        place_camera(camera_height, pitch);
        if (coin(0.6)) add_wall(uniform(2.5, 4.0), camera_yaw_);
        scene_.support.kind = "floor";
        break;
      }
      case Family::kShelf: {
        build_shelf(camera_height);
        break;
      }
      case Family::kSideTable: {
        build_side_tables();
        break;
      }
      default: {
        build_table(camera_height);
        populate_table();
        break;
      }
    }
    return std::move(scene_);
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int uniform_int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool coin(double p) { return uniform(0.0, 1.0) < p; }

  void setup_camera_intrinsics() {
    CameraIntrinsics& k = scene_.camera.intrinsics;
    k.width = params_.image_width_px;
    k.height = params_.image_height_px;
    k.fx = k.fy = params_.focal_px_at_640 * k.width / 640.0;
    k.cx = (k.width - 1) / 2.0;
    k.cy = (k.height - 1) / 2.0;
    scene_.camera.depth_scale_m = 0.001;
  }

  // Camera on the robot's head above the base origin, looking forward, pitched down.
  // `look_yaw`: where the head turns (a pan-tilt head looking at the object), else straight ahead.
  void place_camera(double height, double pitch, double look_yaw = 0.0) {
    camera_yaw_ = look_yaw + uniform(-0.12, 0.12);
    const Mat3d yaw = Eigen::AngleAxisd(camera_yaw_, Vec3d::UnitZ()).toRotationMatrix();
    const Vec3d forward = yaw * Vec3d(std::cos(pitch), 0, -std::sin(pitch));  // optical z
    const Vec3d right = yaw * Vec3d(0, -1, 0);                                // optical x
    const Vec3d down = forward.cross(right);                                  // optical y
    Pose T = Pose::Identity();
    T.linear().col(0) = right;
    T.linear().col(1) = down;
    T.linear().col(2) = forward;
    T.translation() = Vec3d(0.05, 0.0, height);
    scene_.camera.T_base_camera = T;
  }

  // A pitch for which the optical axis meets a surface `drop` below the camera between 0.45 m and
  // 1.6 m ahead, within the allowed range.
  double pitch_for(double drop) {
    const double lo = std::max(deg_to_rad(params_.min_pitch_deg), std::atan2(drop, 1.6));
    const double hi = std::min(deg_to_rad(params_.max_pitch_deg), std::atan2(drop, 0.45));
    return lo <= hi ? uniform(lo, hi) : deg_to_rad(params_.min_pitch_deg);
  }

  // The pitch that looks at a point `drop` below the camera and `ahead` in front, within the allowed range.
  double look_at_pitch(double drop, double ahead) const {
    return std::clamp(std::atan2(drop, ahead), deg_to_rad(params_.min_pitch_deg), deg_to_rad(params_.max_pitch_deg));
  }

  void add_floor() { scene_.environment.push_back(Shape::box(translation(0, 0, -0.01), Vec3d(30, 30, 0.01), 0)); }

  void add_wall(double distance, double yaw) {
    scene_.environment.push_back(Shape::box(planar_pose(distance * std::cos(yaw), distance * std::sin(yaw), 1.0, yaw),
                                            Vec3d(0.02, 4.0, 1.0), 0));
  }

  // A board as a box of some thickness, its top face labelled as support surface: the scene's
  // support, or `truth`.
  void add_surface(const Surface& s, double thickness, SupportTruth* truth = nullptr) {
    Pose T = s.T_base_surface * translation(0, 0, -thickness / 2);
    scene_.environment.push_back(Shape::box(T, Vec3d(s.depth_m / 2, s.width_m / 2, thickness / 2), kLabelSupport));
    SupportTruth& support = truth ? *truth : scene_.support;
    support.present = true;
    support.height_m = s.height_m();
    support.outline.clear();
    for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Vec3d corner = s.T_base_surface * Vec3d(a * s.depth_m / 2, b * s.width_m / 2, 0);
      support.outline.push_back(corner.head<2>());
    }
  }

  void add_legs(const Surface& s, double thickness) {
    const double height = s.height_m();
    for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Vec3d leg = s.T_base_surface * Vec3d(a * (s.depth_m / 2 - 0.05), b * (s.width_m / 2 - 0.05), 0);
      scene_.environment.push_back(Shape::box(translation(leg.x(), leg.y(), (height - thickness) / 2),
                                              Vec3d(0.02, 0.02, (height - thickness) / 2), 0));
    }
  }

  void build_table(double camera_height) {
    const bool far = family_ == Family::kFarTable;
    const bool article = family_ == Family::kArticle;
    // A desk with a shelf board above it: low enough for the board to be in the search space (1 m).
    const double height = family_ == Family::kWallShelf ? uniform(0.45, 0.6) : uniform(0.45, 0.9);
    const double depth = far ? uniform(0.5, 0.7) : uniform(0.6, 1.0);
    const double width = uniform(0.8, 1.6);
    // The robot at the table (the article's trials: the object 0.2 m in, within arm's reach). Its
    // torso height follows the table, so the head is 0.6-0.8 m above the surface.
    const bool at_table =
        !far && (article || family_ == Family::kCrowded || family_ == Family::kWallShelf || params_.robot_at_table);
    const double close_edge = article ? uniform(0.25, 0.35) : uniform(0.15, 0.3);
    if (at_table) camera_height = height + uniform(0.6, 0.8);
    // At a desk with a shelf board above its back the robot looks at the board's front edge.
    const double pitch =
        far                             ? deg_to_rad(params_.min_pitch_deg)
        : family_ == Family::kWallShelf ? look_at_pitch(camera_height - height - 0.35, close_edge + depth - 0.25)
        : at_table ? look_at_pitch(camera_height - height, close_edge + (article ? 0.2 : uniform(0.2, 0.3)))
                   : pitch_for(camera_height - height);
    place_camera(camera_height, pitch);
    const double near_edge =
        far        ? uniform(2.3, 2.6)
        : at_table ? close_edge
                   : std::max(0.3, (camera_height - height) / std::tan(pitch) - depth * uniform(0.3, 0.6));
    const double yaw = uniform(-0.17, 0.17);
    const Vec2d centre = Eigen::Rotation2Dd(camera_yaw_) * Vec2d(near_edge + depth / 2, uniform(-0.15, 0.15));
    table_.T_base_surface = planar_pose(centre.x(), centre.y(), height, camera_yaw_ + yaw);
    table_.depth_m = depth;
    table_.width_m = width;
    add_surface(table_, 0.03);
    scene_.support.kind = "table";
    add_legs(table_, 0.03);
    if (family_ == Family::kAgainstWall || family_ == Family::kWallShelf) {
      // The wall right behind the far edge, and in some scenes a cupboard (1.8 m) beside the desk.
      const Pose at_far_edge = table_.T_base_surface * translation(depth / 2 + uniform(0.0, 0.01) + 0.02, 0, 0);
      const Vec3d wall = at_far_edge.translation();
      scene_.environment.push_back(
          Shape::box(planar_pose(wall.x(), wall.y(), 1.0, camera_yaw_ + yaw), Vec3d(0.02, 4.0, 1.0), 0));
      if (coin(0.5)) {
        const double side = coin(0.5) ? 1 : -1, cupboard_depth = uniform(0.4, 0.6), cupboard_width = uniform(0.4, 0.8);
        const Vec3d c = table_.T_base_surface * Vec3d(depth / 2 - cupboard_depth / 2,
                                                      side * (width / 2 + cupboard_width / 2 + uniform(0.0, 0.02)), 0);
        scene_.environment.push_back(Shape::box(planar_pose(c.x(), c.y(), 0.9, camera_yaw_ + yaw),
                                                Vec3d(cupboard_depth / 2, cupboard_width / 2, 0.9), 0));
      }
    } else if (coin(0.5)) {
      add_wall(near_edge + depth + uniform(0.2, 1.5), camera_yaw_ + yaw);
    }
  }

  // A table and a smaller side table beside it (a lower coffee table, a higher counter), both in
  // view: the camera looks at the pair's middle (at the lower one's height) from 0.6-0.8 m above
  // the higher one.
  void build_side_tables() {
    const double height = uniform(0.55, 0.8);
    const double side_height = std::clamp(height + (coin(0.5) ? 1 : -1) * uniform(0.12, 0.3), 0.35, 0.95);
    Surface side;
    table_.depth_m = uniform(0.6, 0.8), table_.width_m = uniform(0.6, 0.9);
    side.depth_m = uniform(0.45, 0.6), side.width_m = uniform(0.45, 0.6);
    const double gap = uniform(0.05, 0.25), span = table_.width_m + gap + side.width_m;
    const double near_edge = uniform(0.45, 0.65), yaw = uniform(-0.12, 0.12), left = coin(0.5) ? 1 : -1;
    const double camera_height = std::max(height, side_height) + uniform(0.6, 0.8);
    place_camera(camera_height, look_at_pitch(camera_height - std::min(height, side_height),
                                              near_edge + std::min(table_.depth_m, side.depth_m) / 2));
    const Eigen::Rotation2Dd R(camera_yaw_ + yaw);
    const auto place_surface = [&](Surface& s, double z, double side_sign) {
      const Vec2d c = R * Vec2d(near_edge + s.depth_m / 2, side_sign * (span / 2 - s.width_m / 2));
      s.T_base_surface = planar_pose(c.x(), c.y(), z, camera_yaw_ + yaw);
    };
    place_surface(table_, height, left);
    place_surface(side, side_height, -left);
    add_surface(table_, 0.03);
    scene_.support.kind = "table";
    add_legs(table_, 0.03);
    scene_.more_supports.emplace_back();
    add_surface(side, 0.03, &scene_.more_supports.back());
    scene_.more_supports.back().kind = "side_table";
    add_legs(side, 0.03);
    place_random_objects(uniform_int(1, 4));
    place_random_objects_on(side, 1, uniform_int(1, 3));
  }

  // `count` objects of any type on the table, apart.
  void place_random_objects(int count) {
    for (int k = 0; k < count; ++k) {
      ObjectTruth o = make_object(random_type(), next_label(), true);
      place_randomly(o, params_.min_gap_m, uniform(0, 2 * kPi));
    }
  }

  // The same on another surface, number `surface` (ObjectTruth::surface). The placement helpers
  // work on table_ and the support's height: they are swapped for the time.
  void place_random_objects_on(Surface other, int surface, int count) {
    std::swap(table_, other);
    const double height = scene_.support.height_m;
    scene_.support.height_m = table_.height_m();
    surface_ = surface;
    place_random_objects(count);
    std::swap(table_, other);
    scene_.support.height_m = height;
    surface_ = 0;
  }

  // A board on the wall behind the desk, 30-40 cm above it over its back (clear of the desk's
  // objects, which are at most 25 cm tall), with things on both.
  void populate_wall_shelf() {
    Surface board;
    board.depth_m = uniform(0.2, 0.3);
    board.width_m = std::max(0.65, table_.width_m * uniform(0.6, 1.0));
    const double rise = uniform(0.3, 0.4), room = std::max(0.0, (table_.width_m - board.width_m) / 2);
    board.T_base_surface =
        table_.T_base_surface * translation(table_.depth_m / 2 - board.depth_m / 2, uniform(-room, room), rise);
    scene_.more_supports.emplace_back();
    add_surface(board, 0.02, &scene_.more_supports.back());
    scene_.more_supports.back().kind = "wall_shelf";
    place_random_objects(uniform_int(1, 5));
    place_random_objects_on(board, 1, uniform_int(1, 3));
  }

  void build_shelf(double camera_height) {
    const double height = uniform(0.5, 1.0);
    const double depth = uniform(0.35, 0.45), width = uniform(0.8, 1.0);
    // The article's protocol: object centre 0.2 m from a side wall, 0.15 m from the back wall. The
    // robot stands in front of the shelf's middle, looks at the corner and reaches into it.
    const std::string type = kShelfObjects[(scene_.index / 24) % kShelfObjects.size()];
    const int side = (scene_.index / 12) % 2 == 0 ? 1 : -1;  // +1: left corner (+y)
    const double near_edge = uniform(0.15, 0.25), shelf_yaw = uniform(-0.1, 0.1);
    camera_height = height + uniform(0.6, 0.8);  // the torso height follows the board
    const Vec2d centre = Eigen::Rotation2Dd(shelf_yaw) * Vec2d(near_edge + depth / 2, uniform(-0.05, 0.05));
    const Vec2d object_xy = centre + Eigen::Rotation2Dd(shelf_yaw) * Vec2d(depth / 2 - 0.15, side * (width / 2 - 0.2));
    const Vec2d to_object = object_xy - Vec2d(0.05, 0.0);  // from the camera
    place_camera(camera_height, look_at_pitch(camera_height - height, to_object.norm()),
                 std::atan2(to_object.y(), to_object.x()));
    table_.T_base_surface = planar_pose(centre.x(), centre.y(), height, shelf_yaw);
    table_.depth_m = depth;
    table_.width_m = width;
    add_surface(table_, 0.02);
    scene_.support.kind = "shelf";
    // Side walls and the back wall, 0.4 m tall, standing on the board's edges.
    const double wall_h = 0.4, t = 0.01;
    for (int wall_side : {-1, 1})
      scene_.environment.push_back(
          Shape::box(table_.T_base_surface * translation(0, wall_side * (width / 2 + t), wall_h / 2 - 0.02),
                     Vec3d(depth / 2, t, wall_h / 2 + 0.02), 0));
    scene_.environment.push_back(Shape::box(table_.T_base_surface * translation(depth / 2 + t, 0, wall_h / 2 - 0.02),
                                            Vec3d(t, width / 2 + 2 * t, wall_h / 2 + 0.02), 0));
    // Legs down to the floor under the board.
    scene_.environment.push_back(Shape::box(table_.T_base_surface * translation(0, 0, -(height + 0.02) / 2 - 0.02),
                                            Vec3d(depth / 2, width / 2, (height - 0.02) / 2), 0));

    const double yaw = deg_to_rad(30.0 * (scene_.index % 12));
    ObjectTruth object = make_object(type, kFirstObjectLabel, false);
    place(object, object_xy.x(), object_xy.y(), shelf_yaw + yaw);
  }

  // ---- objects ----------------------------------------------------------------------------

  // An object in its own frame (origin on the surface under its centre, z up).
  ObjectTruth make_object(const std::string& type, std::uint16_t label, bool jitter) {
    ObjectTruth o;
    o.type = type;
    o.label = label;
    auto j = [&](double value) { return jitter ? value * uniform(0.85, 1.15) : value; };
    auto box = [&](double l, double w, double h) {
      o.parts.push_back(Shape::box(translation(0, 0, h / 2), Vec3d(l / 2, w / 2, h / 2), label));
      o.dimensions_m = Vec3d(l, w, h);
    };
    auto cylinder = [&](double r, double h) {
      o.parts.push_back(Shape::cylinder(translation(0, 0, h / 2), r, h / 2, label));
      o.dimensions_m = Vec3d(2 * r, 2 * r, h);
    };
    if (type == "box") {
      box(uniform(0.04, 0.2), uniform(0.04, 0.12), uniform(0.04, 0.25));
    } else if (type == "filter_box") {
      box(j(0.14), j(0.065), j(0.13));
    } else if (type == "tea_box") {
      box(j(0.15), j(0.075), j(0.07));
    } else if (type == "cylinder") {
      cylinder(uniform(0.02, 0.06), uniform(0.04, 0.25));
    } else if (type == "glue") {
      cylinder(j(0.016), j(0.11));
    } else if (type == "cup") {
      const double r = j(0.04), h = j(0.095);
      cylinder(r, h);
      o.parts.push_back(Shape::box(translation(r + 0.012, 0, 0.55 * h), Vec3d(0.013, 0.005, 0.025), label));
      o.parts[0].T_world_shape.translation().x() -= 0.0125;  // centre the footprint with the handle
      o.parts[1].T_world_shape.translation().x() -= 0.0125;
      o.dimensions_m = Vec3d(2 * r + 0.025, 2 * r, h);
    } else if (type == "sphere") {
      const double r = uniform(0.03, 0.06);
      o.parts.push_back(Shape::sphere(Vec3d(0, 0, r), r, label));
      o.dimensions_m = Vec3d::Constant(2 * r);
    } else if (type == "bowl") {
      const double r = j(0.075);
      o.parts.push_back(Shape::bowl(translation(0, 0, r), r, 0.006, label));
      o.dimensions_m = Vec3d(2 * r, 2 * r, r);
    } else if (type == "banana") {
      // Capsules along a circular arc in the horizontal plane: a curved ridge.
      const double bend = j(0.11), r = j(0.018), half_angle = deg_to_rad(55);
      const int segments = 4;
      const double sagitta = bend * (1 - std::cos(half_angle));
      std::vector<Vec3d> points;
      for (int k = 0; k <= segments; ++k) {
        const double a = -half_angle + 2 * half_angle * k / segments;
        points.emplace_back(bend * std::cos(a) - bend + sagitta / 2, bend * std::sin(a), r);
      }
      for (int k = 0; k < segments; ++k) o.parts.push_back(Shape::capsule(points[k], points[k + 1], r, label));
      o.dimensions_m = Vec3d(sagitta + 2 * r, 2 * bend * std::sin(half_angle) + 2 * r, 2 * r);
    } else if (type == "pen") {
      const double r = 0.005, half_length = j(0.07);
      o.parts.push_back(Shape::capsule(Vec3d(-half_length, 0, r), Vec3d(half_length, 0, r), r, label));
      o.dimensions_m = Vec3d(2 * (half_length + r), 2 * r, 2 * r);
    } else if (type == "cloth") {
      // A folded cloth (a towel) lies as a long soft pile: flat discs of different sizes and
      // heights overlapping along one direction, an irregular ridge.
      Eigen::AlignedBox2d footprint;
      double top = 0;
      const int discs = uniform_int(4, 6);
      for (int k = 0; k < discs; ++k) {
        const double r = uniform(0.03, 0.045), h = uniform(0.015, 0.035);
        const Vec2d c = k == 0 ? Vec2d::Zero() : Vec2d(uniform(-0.06, 0.06), uniform(-0.01, 0.01));
        o.parts.push_back(Shape::cylinder(translation(c.x(), c.y(), h / 2), r, h / 2, label));
        footprint.extend(c - Vec2d(r, r));
        footprint.extend(c + Vec2d(r, r));
        top = std::max(top, h);
      }
      const Vec2d centre = footprint.center();
      for (auto& part : o.parts) part.T_world_shape.translation().head<2>() -= centre;
      o.dimensions_m = Vec3d(footprint.sizes().x(), footprint.sizes().y(), top);
    } else {
      throw InvalidArgument("unknown object type '" + type + "'");
    }
    return o;
  }

  // Moves the object to (x, y) on the support surface with yaw and adds it to the scene.
  // `z`: its base's height, the support surface's unless it stands on another object.
  void place(ObjectTruth& o, double x, double y, double yaw, std::optional<double> z = std::nullopt) {
    o.pose = planar_pose(x, y, z.value_or(scene_.support.height_m), yaw);
    o.surface = surface_;
    for (auto& part : o.parts) part.T_world_shape = o.pose * part.T_world_shape;
    scene_.objects.push_back(std::move(o));
  }

  // In the image, with a margin, and far enough for the sensor to see it.
  bool visible(const Vec3d& p) const {
    const Vec3d c = scene_.camera.T_base_camera->inverse() * p;
    const auto& k = scene_.camera.intrinsics;
    if (c.z() < 0.65) return false;
    const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
    const double margin = 0.03 * k.width;
    return u >= margin && u <= k.width - margin && v >= margin && v <= k.height - margin;
  }

  // Can `o` (footprint radius r) stand at (x, y): on the table, in view, `gap` clear of the others?
  bool fits(const ObjectTruth& o, const Vec2d& xy, double gap) const {
    return on_table_and_in_view(o, xy) && clear_of_others(o, xy, gap, scene_.objects.size());
  }

  bool on_table_and_in_view(const ObjectTruth& o, const Vec2d& xy) const {
    const double r = o.footprint_radius();
    const Vec2d local = table_.to_local(xy);
    if (std::abs(local.x()) > table_.depth_m / 2 - r - 0.02 || std::abs(local.y()) > table_.width_m / 2 - r - 0.02)
      return false;
    if (family_ == Family::kFarTable && xy.norm() > 2.9) return false;  // inside the 3 m search space
    const double z = scene_.support.height_m;
    for (const auto& [a, b] : {std::pair{0.0, 0.0}, {r, 0.0}, {-r, 0.0}, {0.0, r}, {0.0, -r}})
      if (!visible(Vec3d(xy.x() + a, xy.y() + b, z + (a == 0 && b == 0 ? o.dimensions_m.z() : 0.0)))) return false;
    return true;
  }

  // `gap` clear of the first `count` objects placed.
  bool clear_of_others(const ObjectTruth& o, const Vec2d& xy, double gap, std::size_t count) const {
    for (std::size_t k = 0; k < count; ++k) {
      const ObjectTruth& other = scene_.objects[k];
      if ((other.pose.translation().head<2>() - xy).norm() < o.footprint_radius() + other.footprint_radius() + gap)
        return false;
    }
    return true;
  }

  Vec2d random_table_point() {
    const Vec3d p = table_.T_base_surface * Vec3d(uniform(-table_.depth_m / 2, table_.depth_m / 2),
                                                  uniform(-table_.width_m / 2, table_.width_m / 2), 0);
    return p.head<2>();
  }

  // Places `o` at a random free spot; false when none was found in a few hundred tries.
  bool place_randomly(ObjectTruth& o, double gap, double yaw) {
    for (int attempt = 0; attempt < 400; ++attempt) {
      const Vec2d xy = random_table_point();
      if (fits(o, xy, gap)) {
        place(o, xy.x(), xy.y(), yaw);
        return true;
      }
    }
    return false;
  }

  void populate_table() {
    switch (family_) {
      case Family::kEmptyTable: return;
      case Family::kArticle: {
        const std::string& type = kArticleObjects[(scene_.index / 12) % kArticleObjects.size()];
        const double yaw = deg_to_rad(30.0 * (scene_.index % 12));
        ObjectTruth o = make_object(type, kFirstObjectLabel, false);
        // In front of the robot, a little to the right (the right arm's side), 0.2 m into the table.
        const Vec3d nominal = table_.T_base_surface * Vec3d(-table_.depth_m / 2 + 0.2, 0, 0);
        const Vec2d xy(nominal.x(), std::clamp(-0.1, -table_.width_m / 2 + 0.15, table_.width_m / 2 - 0.15));
        if (fits(o, xy, 0.0))
          place(o, xy.x(), xy.y(), yaw);
        else
          place_randomly(o, 0.0, yaw);
        return;
      }
      case Family::kClutter: {
        const int count = uniform_int(2, 6);
        for (int k = 0; k < count; ++k) {
          ObjectTruth o = make_object(random_type(), std::uint16_t(kFirstObjectLabel + scene_.objects.size()), true);
          const double yaw = uniform(0, 2 * kPi);
          if (scene_.objects.empty()) {
            place_randomly(o, params_.clutter_min_gap_m, yaw);
            continue;
          }
          // Next to an object already there, at a gap between the clutter bounds.
          for (int attempt = 0; attempt < 200; ++attempt) {
            const ObjectTruth& neighbour = scene_.objects[uniform_int(0, int(scene_.objects.size()) - 1)];
            const double gap = uniform(params_.clutter_min_gap_m, params_.clutter_max_gap_m);
            const double distance = neighbour.footprint_radius() + o.footprint_radius() + gap, a = uniform(0, 2 * kPi);
            const Vec2d xy = neighbour.pose.translation().head<2>() + distance * Vec2d(std::cos(a), std::sin(a));
            if (fits(o, xy, params_.clutter_min_gap_m)) {
              place(o, xy.x(), xy.y(), yaw);
              break;
            }
          }
        }
        return;
      }
      case Family::kStacked: {
        populate_stacked();
        return;
      }
      case Family::kCrowded: {
        populate_crowded();
        return;
      }
      case Family::kWallShelf: {
        populate_wall_shelf();
        return;
      }
      case Family::kAgainstWall: {
        // One or two at the wall (0-1 cm in front of it), a few more anywhere.
        const int at_wall = uniform_int(1, 2), others = uniform_int(0, 4);
        for (int k = 0; k < at_wall; ++k) {
          const std::string type = std::array{"box", "tea_box", "filter_box", "cylinder", "cup"}[uniform_int(0, 4)];
          ObjectTruth o = make_object(type, next_label(), true);
          const double yaw = coin(0.5) ? 0.0 : kPi / 2;  // faces parallel to the wall
          const double half_depth = 0.5 * (yaw == 0.0 ? o.dimensions_m.x() : o.dimensions_m.y());
          const double x = table_.depth_m / 2 - half_depth - uniform(0.0, 0.01);
          for (int attempt = 0; attempt < 50; ++attempt) {
            const Vec3d xy =
                table_.T_base_surface * Vec3d(x, uniform(-table_.width_m / 2 + 0.15, table_.width_m / 2 - 0.15), 0);
            if (!clear_of_others(o, xy.head<2>(), params_.min_gap_m, scene_.objects.size())) continue;
            place(o, xy.x(), xy.y(), std::atan2(table_.T_base_surface(1, 0), table_.T_base_surface(0, 0)) + yaw);
            break;
          }
        }
        for (int k = 0; k < others; ++k) {
          ObjectTruth o = make_object(random_type(), next_label(), true);
          place_randomly(o, params_.min_gap_m, uniform(0, 2 * kPi));
        }
        return;
      }
      default: {
        const int count = family_ == Family::kSingle ? 1 : uniform_int(1, params_.max_objects);
        for (int k = 0; k < count; ++k) {
          ObjectTruth o = make_object(random_type(), std::uint16_t(kFirstObjectLabel + scene_.objects.size()), true);
          place_randomly(o, params_.min_gap_m, uniform(0, 2 * kPi));
        }
      }
    }
  }

  std::uint16_t next_label() const { return std::uint16_t(kFirstObjectLabel + scene_.objects.size()); }

  // A box, the next object, its length, width and height drawn between `smallest` and `largest`.
  // (make_object's own random box is drawn first and replaced: the scenes stay as they were.)
  ObjectTruth random_box(const Vec3d& smallest, const Vec3d& largest) {
    ObjectTruth o = make_object("box", next_label(), false);
    o.parts.clear();
    const double l = uniform(smallest.x(), largest.x()), w = uniform(smallest.y(), largest.y()),
                 h = uniform(smallest.z(), largest.z());
    o.parts.push_back(Shape::box(translation(0, 0, h / 2), Vec3d(l / 2, w / 2, h / 2), o.label));
    o.dimensions_m = Vec3d(l, w, h);
    return o;
  }

  // What real tables have and clustering alone cannot take apart: one or two stacks (a box, a cup
  // or a can standing on a flat box lying on the table, inside its top) and one or two pairs of
  // boxes side by side, face to face 0-5 mm apart, of different heights.
  void populate_stacked() {
    const int stacks = uniform_int(1, 2), pairs = uniform_int(1, 2);
    for (int k = 0; k < stacks; ++k) {
      ObjectTruth lower = random_box(Vec3d(0.14, 0.1, 0.04), Vec3d(0.26, 0.18, 0.1));
      const double l = lower.dimensions_m.x(), w = lower.dimensions_m.y(), h = lower.dimensions_m.z();
      const double yaw = uniform(0, 2 * kPi);
      if (!place_randomly(lower, params_.min_gap_m, yaw)) continue;
      const ObjectTruth& base = scene_.objects.back();
      const std::string type = std::array{"box", "cup", "cylinder", "tea_box", "filter_box"}[uniform_int(0, 4)];
      ObjectTruth upper = make_object(type, next_label(), true);
      // Inside the lower top with a centimetre to spare (a box's footprint turned with it).
      const Vec2d half(upper.dimensions_m.x() / 2 + 0.01, upper.dimensions_m.y() / 2 + 0.01);
      const Vec2d room = Vec2d(l / 2, w / 2) - half;
      if (room.x() < 0 || room.y() < 0) continue;  // too large to stand on it: no stack this time
      const Vec2d offset(uniform(-room.x(), room.x()), uniform(-room.y(), room.y()));
      const Vec3d xy = base.pose * Vec3d(offset.x(), offset.y(), 0);
      place(upper, xy.x(), xy.y(), yaw, base.pose.translation().z() + h);
    }
    for (int k = 0; k < pairs; ++k) {
      const std::string first = std::array{"box", "tea_box", "filter_box"}[uniform_int(0, 2)];
      ObjectTruth a = make_object(first, next_label(), true);
      const double yaw = uniform(0, 2 * kPi);
      if (!place_randomly(a, params_.min_gap_m + 0.1, yaw)) continue;
      const ObjectTruth& placed = scene_.objects.back();
      const std::string second = std::array{"box", "tea_box", "filter_box"}[uniform_int(0, 2)];
      ObjectTruth b = make_object(second, next_label(), true);
      // Face to face along the first one's width, its height at least 2 cm different.
      if (std::abs(b.dimensions_m.z() - placed.dimensions_m.z()) < 0.02) continue;
      const double gap = uniform(0.0, 0.005);
      const double side = coin(0.5) ? 1 : -1;
      const double distance = (placed.dimensions_m.y() + b.dimensions_m.y()) / 2 + gap;
      const Vec3d xy = placed.pose * Vec3d(uniform(-0.02, 0.02), side * distance, 0);
      const std::size_t others = scene_.objects.size() - 1;  // all but the one it touches
      if (!on_table_and_in_view(b, xy.head<2>()) || !clear_of_others(b, xy.head<2>(), params_.min_gap_m, others))
        continue;
      place(b, xy.x(), xy.y(), yaw);
    }
  }

  // A table crowded as real ones are, so that little of it shows: one or two large flat boxes (a
  // shoe box, a tray, a laptop bag; their tops are larger flat patches than the table's visible
  // parts) and as many other objects as fit, 0.5-2 cm apart.
  void populate_crowded() {
    const int large = uniform_int(1, 2);
    for (int k = 0; k < large; ++k) {
      ObjectTruth o = random_box(Vec3d(0.28, 0.2, 0.04), Vec3d(0.45, 0.32, 0.15));
      place_randomly(o, 0.01, uniform(0, 2 * kPi));
    }
    // Compact things (a banana's or a pen's footprint circle would keep the others away).
    const int others = uniform_int(16, 30);
    for (int k = 0; k < others; ++k) {
      const char* type =
          std::array{"box", "cylinder", "cup", "glue", "tea_box", "filter_box", "sphere"}[uniform_int(0, 6)];
      ObjectTruth o = make_object(type, next_label(), true);
      place_randomly(o, uniform(0.005, 0.02), uniform(0, 2 * kPi));
    }
  }

  // Any type; on the far table none lower than 3 cm: a 1 cm pen at 2.5 m is below the sensor's
  // noise (sigma 1 cm there), so it is no fair test of the perception.
  const std::string& random_type() {
    for (;;) {
      const std::string& type = kRandomObjects[uniform_int(0, int(kRandomObjects.size()) - 1)];
      if (family_ != Family::kFarTable || (type != "pen" && type != "cloth")) return type;
    }
  }

  Family family_;
  SceneParams params_;
  std::mt19937_64 rng_;
  Scene scene_;
  Surface table_;
  int surface_ = 0;  // the support surface objects are placed on (ObjectTruth::surface)
  double camera_yaw_ = 0.0;
};

}  // namespace

Scene generate_scene(Family family, std::uint64_t seed, int index, const SceneParams& params) {
  params.validate();
  if (index < 0) throw InvalidArgument("scene index " + std::to_string(index) + " must be >= 0");
  return Generator(family, seed, index, params).build();
}

}  // namespace tablegrasp::sim
