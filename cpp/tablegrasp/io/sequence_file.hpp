#pragma once
// Sequences of depth frames: a folder with sequence.json (written by `tablegrasp synth --sequence`,
// schema in docs/formats.md) or a TUM RGB-D folder (depth.txt: "timestamp file" lines, camera.json
// beside it).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp::io {

struct SequenceEntry {
  std::string depth, camera, truth;       // file paths (truth may be empty)
  double time_s = NAN;                    // NaN: the frame carries no time
  std::optional<Pose> odometry;           // T_prev_curr: the base's motion since the previous frame
  std::optional<Pose> true_T_world_base;  // generated sequences: the true base pose
  int moved_label = -1;                   // generated sequences: the object a hand moves, or -1
};

// Reads `dir`/sequence.json or `dir`/depth.txt; the paths come back joined to `dir`. Throws IoError
// naming the file for a missing or malformed list.
std::vector<SequenceEntry> read_sequence(const std::string& dir);

// Writes `dir`/sequence.json listing the entries; their paths are written as given (relative to
// `dir`, as read_sequence expects).
void write_sequence_json(const std::string& dir, const std::vector<SequenceEntry>& entries);

}  // namespace tablegrasp::io
