// tablegrasp plan: segmentation plus ranked, collision-free grasps for the objects of one frame.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "pictures.hpp"
#include "report.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/io/result_file.hpp"

namespace tablegrasp::app {
namespace {

struct PlanOptions {
  ParamOptions params;
  InputOptions input;
  std::string robot = "cosero";
  int object_id = 0;  // 0: all objects
  std::string json_file, picture_file;
};

void run_plan(const PlanOptions& options) {
  AppParams params;
  params.robot = grasping::RobotParams::preset(options.robot);
  if (resolve_params(options.params, params)) return;
  const Frame frame = load_frame(options.input);
  Pipeline pipeline(params.pipeline);
  const SegmentationResult& seg =
      frame.depth ? pipeline.segment(*frame.depth, frame.camera)
                  : pipeline.segment_cloud(*frame.cloud, frame.camera.T_base_camera, frame.camera.intrinsics.fx);
  grasping::GraspPlanner planner(params.robot, params.grasping);
  // Every object of the primary surface, or the one asked for on its own surface.
  planner.set_frame(pipeline.grasp_frame(seg.surface_of(options.object_id)), &pipeline.thread_pool());
  std::vector<grasping::ObjectGrasps> plans;
  if (options.object_id == 0) {
    plans = planner.plan_all(&pipeline.thread_pool());
  } else {
    plans.push_back(planner.plan_object(options.object_id));
  }
  print_segmentation_summary(seg, std::cout);
  print_grasp_summary(plans, std::cout);
  std::cout << "grasp planning (one cold frame; see tablegrasp_bench): " << std::setprecision(2)
            << planner.timings().obstacles_ms + planner.timings().planning_ms << " ms (obstacles "
            << planner.timings().obstacles_ms << ", planning " << planner.timings().planning_ms << ")\n";
  if (!options.json_file.empty()) {
    io::write_result_json(options.json_file, seg, planner, plans);
  }
  if (!options.picture_file.empty())
    io::write_png(options.picture_file, grasp_picture(pipeline.cloud(), frame.camera.intrinsics, seg, planner, plans));
}

}  // namespace

std::function<int()> add_plan_command(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* command = app.add_subcommand("plan", "segment a frame and plan grasps for its objects");
  add_input_options(*command, options->input);
  command
      ->add_option("--object", options->object_id,
                   "plan for this object id only, on its own support surface (default: all of the primary surface)")
      ->check(CLI::PositiveNumber);
  command->add_option("--robot", options->robot, "robot preset the parameters start from: cosero or single_arm");
  command->add_option("--json", options->json_file, "write the segmentation and the grasps as JSON (base frame)");
  command->add_option("--picture", options->picture_file,
                      "write a picture: candidates and the chosen grasps in the image and from above");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("plan", [&] { run_plan(*options); });
  };
}

}  // namespace tablegrasp::app
