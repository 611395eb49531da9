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
#include "tablegrasp/io/sequence_file.hpp"
#include "tablegrasp/io/truth_file.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/sim/sequence.hpp"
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
  bool sequence = false;
};

// Depth, labels, camera, truth (and a picture) of one rendered scene, as BASE_*.
void write_scene(const std::string& base, const sim::Scene& scene, const sim::Rendering& rendering, bool picture) {
  io::write_depth_png(base + "_depth.png", rendering.depth);
  Image16 labels(scene.camera.intrinsics.width, scene.camera.intrinsics.height, 1);
  labels.data = rendering.labels;
  io::write_png(base + "_label.png", labels);
  io::write_camera_json(base + "_camera.json", scene.camera);
  io::write_truth_json(base + "_truth.json", scene);
  if (picture) {
    Image8 image = viz::depth_picture(rendering.depth);
    viz::overlay_labels(image, rendering.labels);
    io::write_png(base + "_truth.png", image);
  }
}

// A tracking sequence: frame_NNN_* files and sequence.json listing them with their odometry.
void write_sequence(const SynthOptions& options, sim::Family family, const AppParams& params,
                    const std::filesystem::path& dir) {
  std::vector<sim::SequenceFrame> frames =
      sim::generate_sequence(options.seed, params.synth.scene, params.synth.sequence, family);
  std::vector<io::SequenceEntry> entries;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    sim::SequenceFrame& f = frames[k];
    sim::Rendering rendering = sim::render(f.scene, params.synth.sensor, options.seed * 7919 + k);
    if (f.blank) {
      rendering.depth = DepthImage::from_uint16(rendering.depth.width(), rendering.depth.height(),
                                                std::vector<std::uint16_t>(rendering.depth.size(), 0),
                                                rendering.depth.depth_scale_m());
      for (auto& o : f.scene.objects) o.num_valid_pixels = 0;
    }
    std::ostringstream name;
    name << "frame_" << std::setw(3) << std::setfill('0') << k;
    write_scene((dir / name.str()).string(), f.scene, rendering, options.pictures);
    io::SequenceEntry entry;
    entry.depth = name.str() + "_depth.png";
    entry.camera = name.str() + "_camera.json";
    entry.truth = name.str() + "_truth.json";
    entry.time_s = f.time_s;
    entry.odometry = f.odometry_T_prev_curr;
    entry.true_T_world_base = f.T_world_base;
    entry.moved_label = f.moved_label;
    entries.push_back(entry);
  }
  io::write_sequence_json(dir.string(), entries);
  std::cout << dir.string() << ": " << frames.size() << " frames, " << frames[0].scene.objects.size() << " objects\n";
}

void run_synth(const SynthOptions& options) {
  AppParams params;
  if (!options.size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream in(options.size);
    if (!(in >> w >> x >> h) || x != 'x' || !in.eof())
      throw InvalidArgument("--size '" + options.size + "' must look like 640x480");
    params.synth.scene.image_width_px = w;
    params.synth.scene.image_height_px = h;
  }
  if (options.noise_free) params.synth.sensor.noise_free = true;
  if (resolve_params(options.params, params)) return;
  const sim::Family family = sim::family_from_name(options.family);
  if (options.count < 1 || options.count > 100000)
    throw InvalidArgument("--count " + std::to_string(options.count) + " must be in [1, 100000]");
  if (options.first < 0) throw InvalidArgument("--first must be >= 0");
  if (options.out_dir.empty()) throw InvalidArgument("--out is required");
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) throw IoError(options.out_dir + ": cannot create directory (" + ec.message() + ")");

  if (options.sequence) {
    for (int k = 0; k < options.count; ++k) {
      std::ostringstream name;
      name << "sequence_" << std::setw(3) << std::setfill('0') << options.first + k;
      const std::filesystem::path dir = std::filesystem::path(options.out_dir) / name.str();
      std::filesystem::create_directories(dir, ec);
      if (ec) throw IoError(dir.string() + ": cannot create directory (" + ec.message() + ")");
      SynthOptions one = options;
      one.seed = options.seed * 1000003 + std::uint64_t(options.first + k);
      write_sequence(one, family, params, dir);
    }
    return;
  }
  for (int k = 0; k < options.count; ++k) {
    const int index = options.first + k;
    sim::Scene scene = sim::generate_scene(family, options.seed, index, params.synth.scene);
    const sim::Rendering rendering =
        sim::render(scene, params.synth.sensor, options.seed * 7919 + std::uint64_t(index));
    std::ostringstream name;
    name << options.family << "_" << std::setw(4) << std::setfill('0') << index;
    write_scene((std::filesystem::path(options.out_dir) / name.str()).string(), scene, rendering, options.pictures);
    std::cout << name.str() << ": " << scene.objects.size() << " objects";
    for (const auto& o : scene.objects) std::cout << " " << o.type << "(" << o.num_valid_pixels << "px)";
    std::cout << "\n";
  }
}

}  // namespace

std::function<int()> add_synth_command(CLI::App& app) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* command = app.add_subcommand(
      "synth", "write synthetic depth scenes with ground truth (depth PNG, label PNG, camera JSON, truth JSON)");
  std::string families;
  for (const auto& f : sim::family_names()) families += (families.empty() ? "" : ", ") + f;
  command->add_option("--family", options->family, "scene family: " + families)->capture_default_str();
  command->add_option("--seed", options->seed, "random seed; the same seed gives the same scenes")
      ->capture_default_str();
  command->add_option("--count", options->count, "number of scenes")->capture_default_str();
  command
      ->add_option("--first", options->first,
                   "index of the first scene (article family: 12 * object + orientation step)")
      ->capture_default_str();
  command->add_option("--out", options->out_dir, "output directory (created)")->required();
  command->add_option("--size", options->size,
                      "image size in pixels, WIDTHxHEIGHT (default from the parameters: 640x480)");
  command->add_flag("--noise-free", options->noise_free,
                    "exact depth: no sensor noise, quantization, dropouts or shadows");
  command->add_flag("--pictures", options->pictures,
                    "also write NAME_truth.png: depth in false colour with the true labels");
  command->add_flag(
      "--sequence", options->sequence,
      "write --count tracking sequences at tables of --family (folders sequence_NNN with sequence.json; see the "
      "sequence parameters)");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("synth", [&] { run_synth(*options); });
  };
}

}  // namespace tablegrasp::app
