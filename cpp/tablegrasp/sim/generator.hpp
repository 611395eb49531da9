#pragma once
// Deterministic generator of synthetic scenes: a robot head camera looking at a table, a shelf or
// the floor, with objects standing on the surface. The same (family, seed, index) gives the same scene.
#include <cstdint>
#include <string>
#include <vector>

#include "tablegrasp/core/params.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/sim/scene.hpp"

namespace tablegrasp::sim {

enum class Family {
  kSingle,       // one object of any type on a table
  kTabletop,     // 1-10 objects, apart
  kClutter,      // 2-6 objects with 2-5 cm gaps
  kShelf,        // shelf board with side and back walls, objects in its corners
  kFarTable,     // a table about 2.5 m away
  kEmptyTable,   // a table with nothing on it
  kNoTable,      // floor and walls only
  kArticle,      // the article's eight objects at 12 orientations, 30 degrees apart (index = 12 * object + step)
  kStacked,      // 1-2 stacks (a box or cup standing on a flat box) and boxes side by side 0-5 mm apart
  kAgainstWall,  // a desk against a wall (0-1 cm behind it), maybe a cupboard beside it; objects, some at the wall
  kCrowded,      // the robot at a table crowded with up to 30 objects 0.5-2 cm apart, one or two large flat boxes
                 // among them: most of the table is hidden
  kSideTable,    // a table and a smaller side table beside it, 12-30 cm higher or lower, objects on both
  kWallShelf,    // a desk against a wall with a board on the wall 30-40 cm above its back, objects on both
};

const std::vector<std::string>& family_names();
Family family_from_name(const std::string& name);  // throws InvalidArgument naming the choices
std::string family_name(Family family);

// The article's eight household objects, in its order.
const std::vector<std::string>& article_object_types();

struct SceneParams {
  int image_width_px = 640;
  int image_height_px = 480;
  double focal_px_at_640 = 525;  // fx = fy, scaled with the image width
  double min_camera_height_m = 1.2;
  double max_camera_height_m = 1.6;
  double min_pitch_deg = 30;  // camera pitched down
  double max_pitch_deg = 60;
  int max_objects = 10;     // tabletop family: 1..max_objects
  double min_gap_m = 0.05;  // tabletop family: gap between object footprints
  double clutter_min_gap_m = 0.02;
  double clutter_max_gap_m = 0.05;
  bool robot_at_table = false;  // table families: the robot stands at the table, its head 0.6-0.8 m
                                // above it, the objects within arm's reach (article and shelf always)

  void visit(ParamVisitor& v);
  void validate() const;
};

Scene generate_scene(Family family, std::uint64_t seed, int index, const SceneParams& params);

}  // namespace tablegrasp::sim
