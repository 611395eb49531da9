#include "tablegrasp/io/sequence_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/detail/json_util.hpp"

namespace tablegrasp::io {

namespace fs = std::filesystem;

namespace {

std::vector<SequenceEntry> read_sequence_json(const fs::path& dir) {
  const std::string where = (dir / "sequence.json").string();
  const detail::json root = detail::parse_json_file(where);
  if (!root.is_object() || !root.contains("frames") || !root["frames"].is_array())
    throw IoError(where + ": needs a \"frames\" array");
  std::vector<SequenceEntry> entries;
  for (const auto& f : root["frames"]) {
    if (!f.is_object() || !f.contains("depth") || !f.contains("camera") || !f["depth"].is_string() ||
        !f["camera"].is_string())
      throw IoError(where + ": every frame needs \"depth\" and \"camera\" file names");
    SequenceEntry e;
    e.depth = (dir / f["depth"].get<std::string>()).string();
    e.camera = (dir / f["camera"].get<std::string>()).string();
    if (f.contains("truth") && f["truth"].is_string()) e.truth = (dir / f["truth"].get<std::string>()).string();
    if (f.contains("odometry") && !f["odometry"].is_null())
      e.odometry = detail::pose_from_json(f["odometry"], where + ": odometry");
    if (f.contains("true_T_world_base") && !f["true_T_world_base"].is_null())
      e.true_T_world_base = detail::pose_from_json(f["true_T_world_base"], where + ": true_T_world_base");
    if (f.contains("time_s") && f["time_s"].is_number()) e.time_s = f["time_s"].get<double>();
    if (f.contains("moved_label") && f["moved_label"].is_number_integer()) e.moved_label = f["moved_label"].get<int>();
    entries.push_back(e);
  }
  return entries;
}

std::vector<SequenceEntry> read_tum_list(const fs::path& dir) {
  std::ifstream list(dir / "depth.txt");
  if (!list) throw IoError((dir / "depth.txt").string() + ": cannot open");
  std::vector<SequenceEntry> entries;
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

}  // namespace

std::vector<SequenceEntry> read_sequence(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "sequence.json")) return read_sequence_json(dir);
  if (fs::exists(fs::path(dir) / "depth.txt")) return read_tum_list(dir);
  throw IoError(dir + ": no sequence.json and no depth.txt");
}

void write_sequence_json(const std::string& dir, const std::vector<SequenceEntry>& entries) {
  detail::json list = detail::json::array();
  for (const SequenceEntry& e : entries) {
    detail::json entry = {{"depth", e.depth}, {"camera", e.camera}};
    if (!e.truth.empty()) entry["truth"] = e.truth;
    if (!std::isnan(e.time_s)) entry["time_s"] = e.time_s;
    if (e.odometry) entry["odometry"] = detail::pose_to_json(*e.odometry);
    if (e.true_T_world_base) entry["true_T_world_base"] = detail::pose_to_json(*e.true_T_world_base);
    if (e.moved_label >= 0) entry["moved_label"] = e.moved_label;
    list.push_back(entry);
  }
  detail::write_text_file((fs::path(dir) / "sequence.json").string(), detail::json{{"frames", list}}.dump(1) + "\n");
}

}  // namespace tablegrasp::io
