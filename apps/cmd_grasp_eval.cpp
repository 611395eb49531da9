// tablegrasp grasp-eval: the article's grasping protocols on synthetic scenes, every chosen grasp
// checked against the true shapes (eval/grasp_check.hpp).
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "pictures.hpp"
#include "tablegrasp/eval/grasp_check.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp::app {
namespace {

namespace fs = std::filesystem;

struct GraspEvalOptions {
  ParamOptions params;
  std::vector<std::string> families{"article"};
  std::string robot = "cosero";
  int count = 0;  // 0: the protocol's size (article, shelf: 96), else 100
  int first = 0;
  std::uint64_t seed = 2026;
  std::string pictures_dir;
  bool all_pictures = false;
  bool verbose = false;
};

struct Row {
  int trials = 0, detected = 0, side = 0, top = 0, no_grasp = 0, plausible = 0;
  void add(const eval::GraspTrial& t) {
    ++trials;
    detected += t.detected;
    if (!t.has_grasp) {
      no_grasp += t.detected;
      return;
    }
    (t.grasp_type == grasping::GraspType::kSide ? side : top) += 1;
    plausible += t.check.plausible;
  }
  void print(const std::string& name) const {
    std::cout << "  " << std::left << std::setw(12) << name << std::right << std::setw(7) << trials << std::setw(9)
              << detected << std::setw(6) << side << std::setw(6) << top << std::setw(9) << no_grasp << std::setw(11)
              << plausible << "   " << std::fixed << std::setprecision(3)
              << (side + top ? double(plausible) / (side + top) : NAN) << "\n";
  }
};

void run_grasp_eval(const GraspEvalOptions& options) {
  AppParams params;
  params.robot = grasping::RobotParams::preset(options.robot);
  if (resolve_params(options.params, params)) return;
  if (options.count < 0 || options.first < 0) throw InvalidArgument("--count and --first must be >= 0");
  if (!options.pictures_dir.empty()) fs::create_directories(options.pictures_dir);
  Pipeline pipeline(params.pipeline);
  grasping::GraspPlanner planner(params.robot, params.grasping);
  for (const std::string& family_name : options.families) {
    const sim::Family family = sim::family_from_name(family_name);
    const bool protocol = family == sim::Family::kArticle || family == sim::Family::kShelf;
    const int count = options.count ? options.count : (protocol ? 96 : 100);
    std::map<std::string, Row> rows;
    Row all;
    std::vector<double> plan_ms;
    for (int index = options.first; index < options.first + count; ++index) {
      sim::Scene scene = sim::generate_scene(family, options.seed, index, params.synth.scene);
      const sim::Rendering rendering =
          sim::render(scene, params.synth.sensor, options.seed * 7919 + std::uint64_t(index));
      const SegmentationResult& seg = pipeline.segment(rendering.depth, scene.camera);
      planner.set_frame(pipeline.grasp_frame());
      const std::vector<grasping::ObjectGrasps> plans = planner.plan_all(&pipeline.thread_pool());
      plan_ms.push_back(planner.timings().planning_ms);
      const auto trials = eval::grasp_trials(scene, rendering.labels, seg, plans, params.robot);
      bool noteworthy = false;
      for (const auto& t : trials) {
        // Shelf rows: object type and corner (the left corner is +y).
        std::string row = t.object_type;
        if (family == sim::Family::kShelf) row += (index / 12) % 2 == 0 ? " L" : " R";
        rows[row].add(t);
        all.add(t);
        std::ostringstream what;
        if (!t.detected)
          what << "not segmented";
        else if (!t.has_grasp)
          what << "no grasp (" << t.no_grasp_reason << ")";
        else if (!t.check.plausible)
          what << grasping::grasp_type_name(t.grasp_type) << " grasp implausible: " << t.check.failure;
        if (what.str().empty() && options.verbose)
          what << grasping::grasp_type_name(t.grasp_type) << " grasp, " << grasping::arm_name(t.arm)
               << " arm, plausible";
        if (!what.str().empty()) {
          noteworthy = noteworthy || !t.check.plausible;
          std::cout << family_name << " " << index << " " << t.object_type << ": " << what.str() << "\n";
        }
      }
      if (!options.pictures_dir.empty() && (noteworthy || options.all_pictures)) {
        std::ostringstream name;
        name << family_name << "_" << std::setw(4) << std::setfill('0') << index << "_grasps.png";
        io::write_png((fs::path(options.pictures_dir) / name.str()).string(),
                      grasp_picture(pipeline.cloud(), scene.camera.intrinsics, seg, planner, plans));
      }
    }
    std::sort(plan_ms.begin(), plan_ms.end());
    std::cout << "\n"
              << family_name << ": " << count << " scenes (seed " << options.seed << ", robot " << params.robot.name
              << "), planning time per frame median " << std::fixed << std::setprecision(3)
              << plan_ms[plan_ms.size() / 2]
              << " ms\n  object       trials detected  side   top no grasp  plausible   rate\n";
    for (const auto& [name, row] : rows) row.print(name);
    all.print("all");
  }
}

}  // namespace

std::function<int()> add_grasp_eval_command(CLI::App& app) {
  auto options = std::make_shared<GraspEvalOptions>();
  CLI::App* command = app.add_subcommand(
      "grasp-eval", "plan grasps on generated scenes and check each chosen grasp against the true shapes");
  command->add_option("--family", options->families,
                      "scene families (repeatable): article (8 objects x 12 orientations), shelf (4 objects x 12 "
                      "orientations x 2 corners), tabletop, clutter, ...");
  command->add_option("--count", options->count, "scenes per family (default: 96 for article and shelf, else 100)");
  command->add_option("--first", options->first, "index of the first scene");
  command->add_option("--seed", options->seed, "scene seed");
  command->add_option("--robot", options->robot, "robot preset: cosero or single_arm");
  command->add_option("--pictures", options->pictures_dir, "write grasp pictures of scenes with a failure here");
  command->add_flag("--verbose", options->verbose, "print every trial, not only the failures");
  command->add_flag("--all-pictures", options->all_pictures, "with --pictures: a picture of every scene");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("grasp-eval", [&] { run_grasp_eval(*options); });
  };
}

}  // namespace tablegrasp::app
