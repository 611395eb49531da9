// tablegrasp synth: writes synthetic scenes with ground truth.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/io/truth_file.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/viz/picture.hpp"

namespace tablegrasp::app {
namespace {

struct SynthOptions {
  ParamOptions params;
  std::string family = "tabletop";
  std::uint64_t seed = 0;
  int count = 1;
  int first = 0;
  std::string out_dir;
  std::string size;
  bool noise_free = false;
  bool pictures = false;
};

void run_synth(const SynthOptions& options) {
  AppParams params;
  if (!options.size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream in(options.size);
    if (!(in >> w >> x >> h) || x != 'x' || !in.eof()) throw InvalidArgument("--size '" + options.size + "' must look like 640x480");
    params.synth.scene.image_width_px = w;
    params.synth.scene.image_height_px = h;
  }
  if (options.noise_free) params.synth.sensor.noise_free = true;
  if (resolve_params(options.params, params)) return;
  const sim::Family family = sim::family_from_name(options.family);
  if (options.count < 1 || options.count > 100000) throw InvalidArgument("--count " + std::to_string(options.count) + " must be in [1, 100000]");
  if (options.first < 0) throw InvalidArgument("--first must be >= 0");
  if (options.out_dir.empty()) throw InvalidArgument("--out is required");
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) throw IoError(options.out_dir + ": cannot create directory (" + ec.message() + ")");

  for (int k = 0; k < options.count; ++k) {
    const int index = options.first + k;
    sim::Scene scene = sim::generate_scene(family, options.seed, index, params.synth.scene);
    const sim::Rendering rendering = sim::render(scene, params.synth.sensor, options.seed * 7919 + std::uint64_t(index));
    std::ostringstream name;
    name << options.family << "_" << std::setw(4) << std::setfill('0') << index;
    const std::string base = (std::filesystem::path(options.out_dir) / name.str()).string();
    io::write_depth_png(base + "_depth.png", rendering.depth);
    Image16 labels(scene.camera.intrinsics.width, scene.camera.intrinsics.height, 1);
    labels.data = rendering.labels;
    io::write_png(base + "_label.png", labels);
    io::write_camera_json(base + "_camera.json", scene.camera);
    io::write_truth_json(base + "_truth.json", scene);
    if (options.pictures) {
      Image8 picture = viz::depth_picture(rendering.depth);
      viz::overlay_labels(picture, rendering.labels);
      io::write_png(base + "_truth.png", picture);
    }
    std::cout << name.str() << ": " << scene.objects.size() << " objects";
    for (const auto& o : scene.objects) std::cout << " " << o.type << "(" << o.num_valid_pixels << "px)";
    std::cout << "\n";
  }
}

}  // namespace

std::function<int()> add_synth_command(CLI::App& app) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* command = app.add_subcommand("synth", "write synthetic depth scenes with ground truth (depth PNG, label PNG, camera JSON, truth JSON)");
  std::string families;
  for (const auto& f : sim::family_names()) families += (families.empty() ? "" : ", ") + f;
  command->add_option("--family", options->family, "scene family: " + families)->capture_default_str();
  command->add_option("--seed", options->seed, "random seed; the same seed gives the same scenes")->capture_default_str();
  command->add_option("--count", options->count, "number of scenes")->capture_default_str();
  command->add_option("--first", options->first, "index of the first scene (article family: 12 * object + orientation step)")->capture_default_str();
  command->add_option("--out", options->out_dir, "output directory (created)")->required();
  command->add_option("--size", options->size, "image size in pixels, WIDTHxHEIGHT (default from the parameters: 640x480)");
  command->add_flag("--noise-free", options->noise_free, "exact depth: no sensor noise, quantization, dropouts or shadows");
  command->add_flag("--pictures", options->pictures, "also write NAME_truth.png: depth in false colour with the true labels");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("synth", [&] { run_synth(*options); });
  };
}

}  // namespace tablegrasp::app
