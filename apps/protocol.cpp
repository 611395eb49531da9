#include "protocol.hpp"

namespace tablegrasp::app {

int ProtocolOptions::scene_count(sim::Family family) const {
  const bool protocol = family == sim::Family::kArticle || family == sim::Family::kShelf;
  return count ? count : (protocol ? 96 : 100);
}

void add_protocol_options(CLI::App& command, ProtocolOptions& options) {
  command.add_option("--family", options.families,
                     "scene families (repeatable): article (8 objects x 12 orientations), shelf (4 objects x 12 "
                     "orientations x 2 corners), tabletop, clutter, ...");
  command.add_option("--count", options.count, "scenes per family (default: 96 for article and shelf, else 100)")
      ->check(CLI::NonNegativeNumber);
  command.add_option("--first", options.first, "index of the first scene")->check(CLI::NonNegativeNumber);
  command.add_option("--seed", options.seed, "scene seed");
  command.add_option("--robot", options.robot, "robot preset: cosero or single_arm");
}

std::string protocol_row(sim::Family family, int index, const std::string& object_type) {
  if (family != sim::Family::kShelf) return object_type;
  return object_type + ((index / 12) % 2 == 0 ? " L" : " R");
}

PerceivedScene perceive_and_plan(sim::Family family, int index, std::uint64_t seed, const sim::SynthParams& synth,
                                 Pipeline& pipeline, grasping::GraspPlanner& planner) {
  PerceivedScene out;
  out.scene = sim::generate_scene(family, seed, index, synth.scene);
  out.rendering = sim::render(out.scene, synth.sensor, seed * 7919 + std::uint64_t(index));
  out.segmentation = &pipeline.segment(out.rendering.depth, out.scene.camera);
  planner.set_frame(pipeline.grasp_frame(), &pipeline.thread_pool());
  out.plans = planner.plan_all(&pipeline.thread_pool());
  return out;
}

}  // namespace tablegrasp::app
