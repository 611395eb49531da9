// tablegrasp track: segmentation and multi-object tracking over a sequence; CLEAR-MOT scores when
// the sequence has ground truth.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/eval/mot_score.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/json_file.hpp"
#include "tablegrasp/io/truth_file.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::app {
namespace {

namespace fs = std::filesystem;

struct TrackOptions {
  ParamOptions params;
  std::string dir, out_dir;
};

struct SequenceEntry {
  std::string depth, camera, truth;  // paths; truth may be empty
  std::optional<Pose> odometry;      // T_prev_curr
  double time_s = NAN;
  int moved_label = -1;
};

// sequence.json, or a TUM RGB-D folder (depth.txt: "timestamp file" lines, camera.json beside it).
std::vector<SequenceEntry> read_sequence(const fs::path& dir) {
  std::vector<SequenceEntry> entries;
  if (fs::exists(dir / "sequence.json")) {
    const std::string where = (dir / "sequence.json").string();
    const nlohmann::json root = io::read_json_file(where);
    if (!root.contains("frames") || !root["frames"].is_array()) throw IoError(where + ": needs a \"frames\" array");
    for (const auto& f : root["frames"]) {
      if (!f.is_object() || !f.contains("depth") || !f.contains("camera") || !f["depth"].is_string() || !f["camera"].is_string())
        throw IoError(where + ": every frame needs \"depth\" and \"camera\" file names");
      SequenceEntry e;
      e.depth = (dir / f["depth"].get<std::string>()).string();
      e.camera = (dir / f["camera"].get<std::string>()).string();
      if (f.contains("truth") && f["truth"].is_string()) e.truth = (dir / f["truth"].get<std::string>()).string();
      if (f.contains("odometry") && !f["odometry"].is_null()) e.odometry = io::pose_from_json(f["odometry"], where + ": odometry");
      if (f.contains("time_s") && f["time_s"].is_number()) e.time_s = f["time_s"].get<double>();
      if (f.contains("moved_label") && f["moved_label"].is_number_integer()) e.moved_label = f["moved_label"].get<int>();
      entries.push_back(e);
    }
    return entries;
  }
  if (fs::exists(dir / "depth.txt")) {
    std::ifstream list(dir / "depth.txt");
    std::string line;
    while (std::getline(list, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream words(line);
      SequenceEntry e;
      std::string file;
      if (!(words >> e.time_s >> file)) throw IoError((dir / "depth.txt").string() + ": bad line '" + line + "'");
      e.depth = (dir / file).string();
      e.camera = (dir / "camera.json").string();
      entries.push_back(e);
    }
    return entries;
  }
  throw IoError(dir.string() + ": no sequence.json and no depth.txt");
}

// A true object counts when this many of its pixels have depth; with fewer (at the image border,
// hidden behind another) it is neither required nor a false positive when tracked.
constexpr int kMinTruthPixels = 100;

nlohmann::json vec(const Vec3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

void run_track(const TrackOptions& options) {
  AppParams params;
  if (resolve_params(options.params, params)) return;
  if (options.dir.empty()) throw InvalidArgument("--dir is required");
  const std::vector<SequenceEntry> entries = read_sequence(options.dir);
  if (entries.empty()) throw IoError(options.dir + ": the sequence has no frames");
  if (!options.out_dir.empty()) fs::create_directories(options.out_dir);

  Pipeline pipeline(params.pipeline);
  tracking::Tracker tracker(params.tracker);
  eval::MotAccumulator mot(0.1);
  std::set<int> moved;
  double detection_error_sum = 0;
  int detection_matches = 0, with_truth = 0;
  double previous_time = NAN;
  std::vector<tracking::Detection> detections;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const SequenceEntry& e = entries[k];
    const Camera camera = io::read_camera_file(e.camera);
    const DepthImage depth = io::read_depth_png(e.depth, camera);
    const SegmentationResult& r = pipeline.segment(depth, camera);
    detections.clear();
    for (const auto& o : r.objects) detections.push_back(tracking::detection_of_box(o.box_pose, o.extent_m));
    const double dt = std::isnan(e.time_s) || std::isnan(previous_time) ? NAN : e.time_s - previous_time;
    if (!std::isnan(e.time_s)) previous_time = e.time_s;
    Camera view = camera;
    view.T_base_camera = r.T_base_camera;  // as given, or as estimated
    const auto& tracks = tracker.update(detections, k == 0 ? std::nullopt : e.odometry, dt, &view);

    if (!options.out_dir.empty()) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& t : tracks) {
        if (t.status == tracking::TrackStatus::kTentative) continue;
        list.push_back({{"id", t.id}, {"status", tracking::track_status_name(t.status)}, {"position", vec(t.position)},
                        {"velocity", vec(t.velocity)}, {"extent_m", vec(t.extent_m)},
                        {"object", t.detection >= 0 ? nlohmann::json(r.objects[t.detection].id) : nlohmann::json(nullptr)}});
      }
      std::ostringstream name;
      name << "frame_" << std::setw(3) << std::setfill('0') << k << ".json";
      io::write_json_file((fs::path(options.out_dir) / name.str()).string(), {{"frame", k}, {"tracks", list}});
    }
    if (e.truth.empty()) continue;
    ++with_truth;
    if (e.moved_label >= 0) moved.insert(e.moved_label);
    // The true objects in view (enough valid pixels), at their box centres.
    const sim::Scene truth = io::read_truth_json(e.truth);
    std::map<int, Vec3d> truth_positions, reported;
    std::vector<Vec3d> barely_in_view;
    for (const auto& o : truth.objects) {
      const Vec3d centre = o.pose * Vec3d(0, 0, o.dimensions_m.z() / 2);
      if (o.num_valid_pixels >= kMinTruthPixels) truth_positions[o.label] = centre;
      else if (o.num_valid_pixels > 0) barely_in_view.push_back(centre);
    }
    for (const auto& t : tracks)
      if (t.status == tracking::TrackStatus::kConfirmed) reported[t.id] = t.position;
    std::map<int, std::pair<int, int>> before;  // truth label -> (switches, last track)
    for (const auto& [label, p] : truth_positions) before[label] = {mot.id_switches_of(label), mot.last_track_of(label)};
    mot.add_frame(truth_positions, reported, barely_in_view);
    for (const auto& [label, b] : before)
      if (mot.id_switches_of(label) > b.first)
        std::cout << "frame " << k << ": identity switch of object " << label << ", track " << b.second << " -> "
                  << mot.last_track_of(label) << "\n";
    for (const auto& [label, p] : truth_positions) {
      double best = 0.1;
      for (const auto& d : detections) best = std::min(best, (d.position - p).norm());
      if (best < 0.1) detection_error_sum += best, ++detection_matches;
    }
  }
  std::cout << entries.size() << " frames, " << tracker.tracks().size() << " tracks at the end\n";
  if (!with_truth) return;
  const eval::MotScore& s = mot.score();
  int static_switches = 0;
  for (int label = 0; label < 64; ++label)
    if (!moved.count(label)) static_switches += mot.id_switches_of(label);
  std::cout << std::fixed << std::setprecision(4) << "MOTA " << s.mota() << "\nMOTP_m " << s.motp_m()
            << "\ndetection_error_m " << (detection_matches ? detection_error_sum / detection_matches : NAN)
            << "\nid_switches " << s.id_switches << "\nid_switches_static " << static_switches << "\nfragmentations "
            << s.fragmentations << "\nmisses " << s.misses << "\nfalse_positives " << s.false_positives
            << "\nmatches " << s.matches << "\ntruth_objects " << s.truth_count << "\n";
}

}  // namespace

std::function<int()> add_track_command(CLI::App& app) {
  auto options = std::make_shared<TrackOptions>();
  CLI::App* command = app.add_subcommand("track", "segment and track objects over a sequence (sequence.json or TUM depth.txt)");
  command->add_option("--dir", options->dir, "the sequence folder")->required();
  command->add_option("--out", options->out_dir, "write OUT/frame_NNN.json with the tracks of every frame");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("track", [&] { run_track(*options); });
  };
}

}  // namespace tablegrasp::app
