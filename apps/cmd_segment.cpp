// tablegrasp segment: support plane and objects for one frame, or for a folder of frames scored
// against their ground truth.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "pictures.hpp"
#include "report.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/eval/segmentation_score.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/io/result_file.hpp"
#include "tablegrasp/io/truth_file.hpp"

namespace tablegrasp::app {
namespace {

namespace fs = std::filesystem;

struct SegmentOptions {
  ParamOptions params;
  InputOptions input;
  std::string json_file, labels_file, picture_file;
  std::string dir, pictures_dir;
};

void write_outputs(const SegmentOptions& options, const Pipeline& pipeline, const Camera& camera,
                   const SegmentationResult& result) {
  if (!options.json_file.empty()) {
    io::write_result_json(options.json_file, result);
  }
  if (!options.labels_file.empty()) {
    Image16 labels(result.width, result.height, 1);
    labels.data = result.labels;
    io::write_png(options.labels_file, labels);
  }
  if (!options.picture_file.empty())
    io::write_png(options.picture_file, segmentation_picture(pipeline.cloud(), camera.intrinsics, result));
}

// ---- folder evaluation ------------------------------------------------------------------------

struct Truth {
  std::string family = "real";
  std::vector<std::uint32_t> objects;  // per pixel object id, 0 none
  bool has_plane = false;
  double plane_height_m = 0;
  Vec2d plane_centre = Vec2d::Zero();
  bool expects_no_objects = false;         // empty table, no table
  std::map<std::uint32_t, double> base_m;  // per object id: its bottom above its surface (> 0: stacked)
};

// Synthetic truth (NAME_truth.json + NAME_label.png: 1 support, 2.. objects) or an OSD label image
// (1-9 table, 20 and up objects: the tens digit is the object).
std::optional<Truth> load_truth(const fs::path& dir, const std::string& name, int width, int height) {
  const fs::path label_file = dir / (name + "_label.png");
  if (!fs::exists(label_file)) return std::nullopt;
  const Image16 labels = io::read_png_labels(label_file.string());
  if (labels.width != width || labels.height != height)
    throw InvalidArgument(label_file.string() + ": label image size differs from the depth image");
  Truth truth;
  truth.objects.resize(labels.data.size());
  const fs::path truth_file = dir / (name + "_truth.json");
  if (fs::exists(truth_file)) {
    const sim::Scene scene = io::read_truth_json(truth_file.string());
    truth.family = scene.family;
    truth.has_plane = scene.support.present;
    truth.plane_height_m = scene.support.height_m;
    for (const Vec2d& p : scene.support.outline) truth.plane_centre += p / double(scene.support.outline.size());
    truth.expects_no_objects = scene.objects.empty();
    for (const sim::ObjectTruth& o : scene.objects) {
      const std::size_t s = std::size_t(o.surface);
      const double surface_m = s == 0 ? scene.support.height_m : scene.more_supports.at(s - 1).height_m;
      truth.base_m[o.label] = o.pose.translation().z() - surface_m;
    }
    for (std::size_t i = 0; i < labels.data.size(); ++i) truth.objects[i] = labels.data[i] >= 2 ? labels.data[i] : 0;
  } else {
    for (std::size_t i = 0; i < labels.data.size(); ++i)
      truth.objects[i] = labels.data[i] >= 20 ? labels.data[i] / 10 : 0;
  }
  return truth;
}

struct Tally {
  int scenes = 0, planes_expected = 0, planes_missed = 0, empty_scenes = 0, objects_in_empty = 0;
  eval::SegmentationScore score;
  eval::OverlapMean overlap;  // the OSD/OCID metric, mean over frames
  std::vector<double> height_errors_mm, normal_errors_deg, times_ms;
  std::vector<double> base_errors_mm;  // of the objects found standing on another (pose known)
  int bases_checked = 0;               // objects found, pose known
  int stacked_wrong = 0;               // of those, stacked (base above 1 cm) where the truth is not, or not where it is
  void add(const Tally& o) {
    scenes += o.scenes, planes_expected += o.planes_expected, planes_missed += o.planes_missed;
    empty_scenes += o.empty_scenes, objects_in_empty += o.objects_in_empty;
    score += o.score;
    overlap += o.overlap;
    height_errors_mm.insert(height_errors_mm.end(), o.height_errors_mm.begin(), o.height_errors_mm.end());
    normal_errors_deg.insert(normal_errors_deg.end(), o.normal_errors_deg.begin(), o.normal_errors_deg.end());
    times_ms.insert(times_ms.end(), o.times_ms.begin(), o.times_ms.end());
    base_errors_mm.insert(base_errors_mm.end(), o.base_errors_mm.begin(), o.base_errors_mm.end());
    bases_checked += o.bases_checked, stacked_wrong += o.stacked_wrong;
  }
  void print(const std::string& name) const {
    const auto& s = score;
    std::cout << std::left << std::setw(12) << name << std::right << std::setw(5) << scenes << "  recall "
              << std::setw(6) << (s.true_objects ? double(s.found_objects) / s.true_objects : NAN) << " ("
              << s.found_objects << "/" << s.true_objects << ")  precision " << std::setw(6)
              << (s.predicted_objects ? double(s.found_objects) / s.predicted_objects : NAN) << "  mean IoU "
              << std::setw(6) << (s.found_objects ? s.iou_sum / s.found_objects : NAN);
    if (planes_expected)
      std::cout << "  plane height err median " << std::setw(5) << median(height_errors_mm) << " mm, normal err median "
                << median(normal_errors_deg) << " max "
                << (normal_errors_deg.empty() ? NAN
                                              : *std::max_element(normal_errors_deg.begin(), normal_errors_deg.end()))
                << " deg, missed " << planes_missed;
    if (empty_scenes) std::cout << "  objects in " << empty_scenes << " empty scenes: " << objects_in_empty;
    const eval::OverlapScore m = overlap.mean();
    std::cout << "  time median " << median(times_ms) << " ms  overlap P/R/F " << m.overlap_precision << " "
              << m.overlap_recall << " " << m.overlap_f << "  boundary P/R/F " << m.boundary_precision << " "
              << m.boundary_recall << " " << m.boundary_f << "  %75 " << m.share_f75;
    if (!base_errors_mm.empty() || stacked_wrong)
      std::cout << "  stacked " << base_errors_mm.size() << " base err median " << median(base_errors_mm)
                << " mm, stacked wrong " << stacked_wrong << " of " << bases_checked;
    std::cout << "\n";
  }
};

// Each object found (matched as score_segmentation matches them) against that object's true base:
// its bottom above its surface, 0 unless it stands on another object. Prints those taken for
// stacked wrongly, or for not stacked.
void check_bases(const std::string& name, const Truth& truth, const SegmentationResult& r,
                 const std::vector<std::uint8_t>& valid, Tally& tally) {
  constexpr double kStacked_m = 0.01;
  for (const eval::ObjectMatch& m : eval::match_objects(truth.objects, r.labels, valid)) {
    const auto base = truth.base_m.find(m.truth_id);
    if (base == truth.base_m.end()) continue;
    const perception::ObjectSegment& o = r.objects.at(std::size_t(m.predicted_id - 1));  // ids 1, 2, ...
    ++tally.bases_checked;
    if (base->second > kStacked_m) tally.base_errors_mm.push_back(1000.0 * std::abs(o.base_m - base->second));
    if ((o.base_m > kStacked_m) == (base->second > kStacked_m)) continue;
    ++tally.stacked_wrong;
    std::cout << name << ": object " << o.id << " has base " << o.base_m << " m, truly " << base->second << " m\n";
  }
}

void run_dir(const SegmentOptions& options, const AppParams& params) {
  if (!fs::is_directory(options.dir)) throw IoError(options.dir + ": not a directory");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(options.dir)) {
    const std::string file = entry.path().filename().string();
    if (file.size() > 10 && file.ends_with("_depth.png")) names.push_back(file.substr(0, file.size() - 10));
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) throw IoError(options.dir + ": no NAME_depth.png files");
  if (!options.pictures_dir.empty()) fs::create_directories(options.pictures_dir);

  Pipeline pipeline(params.pipeline);
  std::map<std::string, Tally> tallies;
  const fs::path dir(options.dir);
  for (const std::string& name : names) {
    const fs::path own_camera = dir / (name + "_camera.json");
    const Camera true_camera =
        io::read_camera_file((fs::exists(own_camera) ? own_camera : dir / "camera.json").string());
    Camera camera = true_camera;
    if (options.input.estimate_pose) camera.T_base_camera.reset();
    const DepthImage depth = io::read_depth_png((dir / (name + "_depth.png")).string(), camera);
    const SegmentationResult& r = pipeline.segment(depth, camera);
    if (!options.pictures_dir.empty())
      io::write_png((fs::path(options.pictures_dir) / (name + "_segment.png")).string(),
                    segmentation_picture(pipeline.cloud(), camera.intrinsics, r));
    const auto truth = load_truth(dir, name, depth.width(), depth.height());
    if (!truth) {
      std::cout << name << ": " << r.objects.size() << " objects, plane " << (r.plane.found ? "found" : "not found")
                << "\n";
      continue;
    }
    Tally& tally = tallies[truth->family];
    ++tally.scenes;
    tally.times_ms.push_back(r.timing.total_ms);
    std::vector<std::uint8_t> valid(depth.size());
    for (int i = 0; i < depth.size(); ++i) valid[i] = std::isfinite(depth.depth_m(i));
    const eval::SegmentationScore s = eval::score_segmentation(truth->objects, r.labels, valid);
    tally.score += s;
    tally.overlap.add(eval::score_overlap(truth->objects, r.labels, depth.width(), depth.height(),
                                          eval::boundary_tolerance_px(depth.width(), depth.height())));
    if (truth->expects_no_objects) {
      ++tally.empty_scenes;
      tally.objects_in_empty += int(r.objects.size());
    }
    if (truth->has_plane && true_camera.T_base_camera) {
      ++tally.planes_expected;
      if (!r.plane.found) {
        ++tally.planes_missed;
      } else if (!r.pose_estimated) {
        const Vec3d& n = r.plane.plane.normal;
        const Vec2d& c = truth->plane_centre;
        const double z = -(r.plane.plane.offset + n.x() * c.x() + n.y() * c.y()) / n.z();
        tally.height_errors_mm.push_back(1000.0 * std::abs(z - truth->plane_height_m));
        tally.normal_errors_deg.push_back(rad_to_deg(std::acos(std::clamp(n.z(), -1.0, 1.0))));
      } else {
        // Pose estimated: the plane compared in the camera frame, its normal and the camera's
        // height above it.
        const Pose& T_true = *true_camera.T_base_camera;
        const Vec3d true_normal = T_true.linear().transpose() * Vec3d::UnitZ();
        const double true_height = T_true.translation().z() - truth->plane_height_m;
        const perception::Plane& p = r.plane.plane;
        const Vec3d normal = r.T_base_camera.linear().transpose() * p.normal;
        const double height = p.signed_distance(Vec3d(r.T_base_camera.translation()));
        tally.height_errors_mm.push_back(1000.0 * std::abs(height - true_height));
        tally.normal_errors_deg.push_back(rad_to_deg(std::acos(std::clamp(normal.dot(true_normal), -1.0, 1.0))));
      }
    }
    if (!truth->base_m.empty() && !r.pose_estimated) check_bases(name, *truth, r, valid, tally);
    if (s.found_objects < s.true_objects || s.predicted_objects > s.found_objects)
      std::cout << name << ": found " << s.found_objects << " of " << s.true_objects << " objects, "
                << s.predicted_objects - s.found_objects << " false\n";
  }
  if (tallies.empty()) return;
  std::cout << std::fixed << std::setprecision(3) << "\nfamily      scenes\n";
  Tally all;
  for (const auto& [family, tally] : tallies) {
    tally.print(family);
    all.add(tally);
  }
  all.print("all");
}

void run_segment(const SegmentOptions& options) {
  AppParams params;
  if (resolve_params(options.params, params)) return;
  if (!options.dir.empty()) {
    run_dir(options, params);
    return;
  }
  const Frame frame = load_frame(options.input);
  Pipeline pipeline(params.pipeline);
  const SegmentationResult& result =
      frame.depth ? pipeline.segment(*frame.depth, frame.camera)
                  : pipeline.segment_cloud(*frame.cloud, frame.camera.T_base_camera, frame.camera.intrinsics.fx);
  print_segmentation_summary(result, std::cout);
  write_outputs(options, pipeline, frame.camera, result);
}

}  // namespace

std::function<int()> add_segment_command(CLI::App& app) {
  auto options = std::make_shared<SegmentOptions>();
  CLI::App* command = app.add_subcommand("segment", "find the support plane and the objects on it");
  add_input_options(*command, options->input);
  command->add_option("--json", options->json_file, "write the result as JSON (base frame, metres)");
  command->add_option("--labels", options->labels_file, "write a 16-bit label PNG: 0 no object, i object i");
  command->add_option("--picture", options->picture_file, "write a picture: depth, plane, objects, boxes and ids");
  command->add_option("--dir", options->dir,
                      "segment every NAME_depth.png in a folder (camera NAME_camera.json or camera.json) and score "
                      "against NAME_label.png where present");
  command->add_option("--pictures", options->pictures_dir, "with --dir: write NAME_segment.png pictures here");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("segment", [&] { run_segment(*options); });
  };
}

}  // namespace tablegrasp::app
