// tablegrasp sim-grasp: the article's grasping trials executed in physics. Each generated frame is
// rendered, segmented and planned as a robot would; the chosen grasp of every visible object is
// then executed in MuJoCo on the scene's true shapes (physics/grasp_sim.hpp), and so is the naive
// baseline's top-down grasp, in the same run.
#include "commands.hpp"
#include "common.hpp"
#include "protocol.hpp"
#include "tablegrasp/core/errors.hpp"

#ifdef TABLEGRASP_WITH_MUJOCO
#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "tablegrasp/eval/grasp_check.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/physics/grasp_sim.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/viz/picture.hpp"
#endif

namespace tablegrasp::app {
namespace {

struct SimGraspOptions {
  ParamOptions params;
  ProtocolOptions scenes;
  int scene = -1;  // >= 0: this scene alone
  std::string json_file, pictures_dir;
  int max_pictures = 12;
  bool verbose = false;
};

#ifdef TABLEGRASP_WITH_MUJOCO
namespace fs = std::filesystem;
using physics::GraspOutcome;

// One table row: trials, grasps planned and their outcomes.
struct ExecutionTally {
  int trials = 0, planned = 0;
  std::array<int, physics::kNumGraspOutcomes> outcomes{};
  void add(const std::optional<physics::GraspExecution>& execution) {
    ++trials;
    if (!execution) return;
    ++planned;
    ++outcomes[int(execution->outcome)];
  }
  int successes() const { return outcomes[int(GraspOutcome::kSuccess)]; }
  double rate() const { return planned ? double(successes()) / planned : NAN; }
};

struct ExecutionRow {
  ExecutionTally planner, baseline;
};

void print_table(const std::map<std::string, ExecutionRow>& rows, const ExecutionRow& all) {
  std::cout << "  object        trials planned success missed slipped collided toppled   rate | baseline: planned "
               "success   rate\n";
  auto line = [](const std::string& name, const ExecutionRow& r) {
    const ExecutionTally& p = r.planner;
    std::cout << "  " << std::left << std::setw(12) << name << std::right << std::setw(8) << p.trials << std::setw(8)
              << p.planned;
    for (GraspOutcome o : {GraspOutcome::kSuccess, GraspOutcome::kMissed, GraspOutcome::kSlipped,
                           GraspOutcome::kCollided, GraspOutcome::kToppled})
      std::cout << std::setw(o == GraspOutcome::kSuccess    ? 8
                             : o == GraspOutcome::kCollided ? 9
                                                            : 7)
                << p.outcomes[int(o)];
    std::cout << std::fixed << std::setprecision(3) << std::setw(7) << p.rate() << " | " << std::setw(17)
              << r.baseline.planned << std::setw(8) << r.baseline.successes() << std::setw(7) << r.baseline.rate()
              << "\n";
  };
  for (const auto& [name, row] : rows) line(name, row);
  line("all", all);
}

nlohmann::json execution_json(const physics::GraspExecution& e) {
  return {{"outcome", physics::grasp_outcome_name(e.outcome)},
          {"detail", e.detail},
          {"target_lift_m", e.target_lift_m},
          {"target_moved_before_close_m", e.target_moved_before_close_m},
          {"neighbour_moved_m", e.neighbour_moved_m},
          {"closed_opening_m", e.closed_opening_m},
          {"sim_time_s", e.sim_time_s},
          {"unstable", e.unstable}};
}

// The execution's phases side by side, each drawn by our own ray caster (no GL context needed):
// depth in false colour, the objects' and the gripper's solids tinted.
Image8 execution_strip(const sim::Scene& scene, const std::vector<physics::SimSnapshot>& snapshots) {
  sim::SensorParams exact;
  exact.noise_free = true;
  std::vector<Image8> frames;
  for (const physics::SimSnapshot& snapshot : snapshots) {
    sim::Scene view;
    view.camera = scene.camera;
    view.environment = snapshot.shapes;
    view.objects.resize(snapshot.gripper_label - sim::kFirstObjectLabel + 1);  // the renderer counts their pixels
    for (std::size_t i = 0; i < view.objects.size(); ++i)
      view.objects[i].label = std::uint16_t(sim::kFirstObjectLabel + i);
    const sim::Rendering r = sim::render(view, exact, 0);
    Image8 picture = viz::depth_picture(r.depth);
    viz::overlay_labels(picture, r.labels);
    viz::draw_text(picture, Vec2d(6, 6), snapshot.phase, {255, 255, 255}, 2);
    frames.push_back(std::move(picture));
  }
  if (frames.empty()) return {};
  const int w = frames[0].width, h = frames[0].height;
  Image8 strip(w * int(frames.size()), h, 3);
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (int y = 0; y < h; ++y) std::copy(frames[f].at(0, y), frames[f].at(0, y) + 3 * w, strip.at(int(f) * w, y));
  return strip;
}

void run_sim_grasp(const SimGraspOptions& options) {
  AppParams params;
  const ProtocolOptions& scenes = options.scenes;
  params.robot = grasping::RobotParams::preset(scenes.robot);
  if (resolve_params(options.params, params)) return;
  if (!options.pictures_dir.empty()) fs::create_directories(options.pictures_dir);
  params.synth.scene.robot_at_table = true;  // the robot stands at the surface in every family
  Pipeline pipeline(params.pipeline);
  grasping::GraspPlanner planner(params.robot, params.grasping);
  nlohmann::json report = {{"seed", scenes.seed}, {"robot", params.robot.name}, {"families", nlohmann::json::array()}};
  int pictures = 0;
  for (const std::string& family_name : scenes.families) {
    const sim::Family family = sim::family_from_name(family_name);
    const int first = options.scene >= 0 ? options.scene : scenes.first;
    const int count = options.scene >= 0 ? 1 : scenes.scene_count(family);
    const auto started = std::chrono::steady_clock::now();
    std::map<std::string, ExecutionRow> rows;
    ExecutionRow all;
    int wall_collisions = 0;
    nlohmann::json trials_json = nlohmann::json::array();
    for (int index = first; index < first + count; ++index) {
      const PerceivedScene perceived = perceive_and_plan(family, index, scenes.seed, params.synth, pipeline, planner);
      const sim::Scene& scene = perceived.scene;
      const SegmentationResult& seg = *perceived.segmentation;
      const std::vector<grasping::ObjectGrasps>& plans = perceived.plans;
      physics::GraspSimulation simulation(scene, params.robot, params.physics);
      for (const eval::GraspTrial& t :
           eval::grasp_trials(scene, perceived.rendering.labels, seg, plans, params.robot)) {
        std::optional<physics::GraspExecution> planned, baseline;
        std::vector<physics::SimSnapshot> snapshots;
        const bool picture = !options.pictures_dir.empty() && pictures < options.max_pictures;
        for (const auto& plan : plans)
          if (t.has_grasp && plan.object_id == t.segment_id)
            planned = simulation.execute(t.truth_index, plan.waypoints, picture ? &snapshots : nullptr);
        for (const auto& segment : seg.objects)
          if (t.detected && segment.id == t.segment_id)
            baseline = simulation.execute(t.truth_index, physics::naive_top_grasp(segment, planner.surface_height_m(),
                                                                                  params.robot, params.grasping));
        const std::string row = protocol_row(family, index, t.object_type);
        rows[row].planner.add(planned);
        rows[row].baseline.add(baseline);
        all.planner.add(planned);
        all.baseline.add(baseline);
        if (planned && planned->detail.find("a wall") != std::string::npos) ++wall_collisions;

        const bool failed = planned && planned->outcome != GraspOutcome::kSuccess;
        if (failed || options.verbose) {
          std::cout << family_name << " " << index << " " << t.object_type << ": "
                    << (planned ? std::string(physics::grasp_outcome_name(planned->outcome)) +
                                      (planned->detail.empty() ? "" : " (" + planned->detail + ")")
                        : !t.detected ? "not segmented"
                                      : "no grasp (" + t.no_grasp_reason + ")")
                    << (baseline ? std::string("; baseline ") + physics::grasp_outcome_name(baseline->outcome) : "")
                    << "\n";
        }
        if (picture && planned && (failed || pictures == 0)) {
          std::ostringstream name;
          name << family_name << "_" << std::setw(4) << std::setfill('0') << index << "_" << t.object_type << "_"
               << physics::grasp_outcome_name(planned->outcome) << ".png";
          io::write_png((fs::path(options.pictures_dir) / name.str()).string(), execution_strip(scene, snapshots));
          ++pictures;
        }
        nlohmann::json trial = {{"scene", index},
                                {"object", t.truth_index},
                                {"type", t.object_type},
                                {"detected", t.detected},
                                {"planned", bool(planned)}};
        if (planned) {
          trial["grasp_type"] = grasping::grasp_type_name(t.grasp_type);
          trial["arm"] = grasping::arm_name(t.arm);
          trial["execution"] = execution_json(*planned);
        } else if (t.detected) {
          trial["no_grasp_reason"] = t.no_grasp_reason;
        }
        if (baseline) trial["baseline"] = execution_json(*baseline);
        trials_json.push_back(std::move(trial));
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::cout << "\n"
              << family_name << ": " << count << " scenes (seed " << scenes.seed << ", robot " << params.robot.name
              << ") in " << std::fixed << std::setprecision(1) << seconds << " s; collisions with walls "
              << wall_collisions << "\n";
    print_table(rows, all);
    auto summary = [](const char* who, const ExecutionTally& tally) {
      std::cout << who << ": planned " << tally.planned << " of " << tally.trials << " trials\n"
                << who << ": success " << tally.successes() << " of " << tally.planned << " (rate " << std::fixed
                << std::setprecision(3) << tally.rate() << ")\n";
    };
    summary("sim-grasp", all.planner);
    summary("baseline", all.baseline);
    auto tally_json = [](const ExecutionTally& tally) {
      nlohmann::json outcomes;
      for (int o = 0; o < physics::kNumGraspOutcomes; ++o)
        outcomes[physics::grasp_outcome_name(GraspOutcome(o))] = tally.outcomes[o];
      return nlohmann::json{{"trials", tally.trials}, {"planned", tally.planned}, {"outcomes", outcomes}};
    };
    report["families"].push_back({{"family", family_name},
                                  {"first_scene", first},
                                  {"scenes", count},
                                  {"seconds", seconds},
                                  {"wall_collisions", wall_collisions},
                                  {"planner", tally_json(all.planner)},
                                  {"baseline", tally_json(all.baseline)},
                                  {"trials", trials_json}});
  }
  if (!options.json_file.empty()) {
    std::ofstream out(options.json_file);
    out << report.dump(1) << "\n";
    if (!out) throw IoError("cannot write '" + options.json_file + "'");
  }
}
#else
void run_sim_grasp(const SimGraspOptions&) {
  throw InvalidArgument(
      "this tablegrasp was built without MuJoCo (scripts/setup installs libmujoco-dev; then rebuild)");
}
#endif

}  // namespace

std::function<int()> add_sim_grasp_command(CLI::App& app) {
  auto options = std::make_shared<SimGraspOptions>();
  CLI::App* command = app.add_subcommand(
      "sim-grasp", "perceive generated scenes, plan, and execute every chosen grasp in physics (MuJoCo)");
  add_protocol_options(*command, options->scenes);
  command->add_option("--scene", options->scene, "replay this scene alone")->check(CLI::NonNegativeNumber);
  command->add_option("--json", options->json_file, "write every trial and the totals as JSON");
  command->add_option("--pictures", options->pictures_dir,
                      "write pictures of the executions here: the first one and failures");
  command->add_option("--max-pictures", options->max_pictures, "at most this many pictures")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--verbose", options->verbose, "print every trial, not only the failures");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("sim-grasp", [&] { run_sim_grasp(*options); });
  };
}

}  // namespace tablegrasp::app
