// tablegrasp track: segmentation and multi-object tracking over a sequence; CLEAR-MOT scores when
// the sequence has ground truth.
#include <cmath>
#include <filesystem>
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
#include "tablegrasp/io/result_file.hpp"
#include "tablegrasp/io/sequence_file.hpp"
#include "tablegrasp/io/truth_file.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::app {
namespace {

namespace fs = std::filesystem;

struct TrackOptions {
  ParamOptions params;
  std::string dir, out_dir;
};

void run_track(const TrackOptions& options) {
  AppParams params;
  if (resolve_params(options.params, params)) return;
  if (options.dir.empty()) throw InvalidArgument("--dir is required");
  const std::vector<io::SequenceEntry> entries = io::read_sequence(options.dir);
  if (entries.empty()) throw IoError(options.dir + ": the sequence has no frames");
  if (!options.out_dir.empty()) fs::create_directories(options.out_dir);

  Pipeline pipeline(params.pipeline);
  tracking::Tracker tracker(params.tracker);
  eval::MotAccumulator mot(0.1);
  std::set<int> moved;
  double detection_error_sum = 0;
  int detection_matches = 0, with_truth = 0;
  double previous_time = NAN;
  bool tracked = false;                // a frame went to the tracker already
  std::optional<Pose> odometry_since;  // the base's motion since the last tracked frame
  std::vector<tracking::Detection> detections;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const io::SequenceEntry& e = entries[k];
    const Camera camera = io::read_camera_file(e.camera);
    const DepthImage depth = io::read_depth_png(e.depth, camera);
    if (tracked && e.odometry) odometry_since = odometry_since ? *odometry_since * *e.odometry : *e.odometry;
    const SegmentationResult& r = pipeline.segment(depth, camera);
    if (r.num_valid == 0) {  // the sensor returned nothing: no evidence for or against any track
      std::cout << "frame " << k << ": no valid depth, skipped\n";
      continue;
    }
    tracking::detections_of(r.objects, detections);
    const double dt = std::isnan(e.time_s) || std::isnan(previous_time) ? NAN : e.time_s - previous_time;
    if (!std::isnan(e.time_s)) previous_time = e.time_s;
    Camera view = camera;
    view.T_base_camera = r.T_base_camera;  // as given, or as estimated
    const auto& tracks = tracker.update(detections, odometry_since, dt, &view);
    tracked = true;
    odometry_since.reset();

    if (!options.out_dir.empty()) {
      std::ostringstream name;
      name << "frame_" << std::setw(3) << std::setfill('0') << k << ".json";
      io::write_tracks_json((fs::path(options.out_dir) / name.str()).string(), int(k), tracks, r.objects);
    }
    if (e.truth.empty()) continue;
    ++with_truth;
    if (e.moved_label >= 0) moved.insert(e.moved_label);
    const eval::MotTruth truth = eval::mot_truth_of(io::read_truth_json(e.truth));
    const std::map<int, Vec3d>& truth_positions = truth.positions;
    std::map<int, Vec3d> reported;
    for (const auto& t : tracks)
      if (t.status == tracking::TrackStatus::kConfirmed) reported[t.id] = t.position;
    std::map<int, std::pair<int, int>> before;  // truth label -> (switches, last track)
    for (const auto& [label, p] : truth_positions)
      before[label] = {mot.id_switches_of(label), mot.last_track_of(label)};
    mot.add_frame(truth_positions, reported, truth.dont_care);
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
            << s.fragmentations << "\nmisses " << s.misses << "\nfalse_positives " << s.false_positives << "\nmatches "
            << s.matches << "\ntruth_objects " << s.truth_count << "\n";
}

}  // namespace

std::function<int()> add_track_command(CLI::App& app) {
  auto options = std::make_shared<TrackOptions>();
  CLI::App* command =
      app.add_subcommand("track", "segment and track objects over a sequence (sequence.json or TUM depth.txt)");
  command->add_option("--dir", options->dir, "the sequence folder")->required();
  command->add_option("--out", options->out_dir, "write OUT/frame_NNN.json with the tracks of every frame");
  add_param_options(*command, options->params);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("track", [&] { run_track(*options); });
  };
}

}  // namespace tablegrasp::app
