#pragma once
// CLEAR-MOT scores (Bernardin and Stiefelhagen 2008) of a tracker against ground truth: per frame
// the true objects and the reported tracks are matched one to one within a distance, keeping last
// frame's matches while they hold.
#include <map>
#include <vector>

#include "tablegrasp/core/types.hpp"
#include "tablegrasp/sim/scene.hpp"

namespace tablegrasp::eval {

struct MotScore {
  int truth_count = 0, matches = 0, misses = 0, false_positives = 0, id_switches = 0, fragmentations = 0;
  double distance_sum_m = 0.0;
  double mota() const { return truth_count ? 1.0 - double(misses + false_positives + id_switches) / truth_count : 1.0; }
  double motp_m() const { return matches ? distance_sum_m / matches : 0.0; }
  MotScore& operator+=(const MotScore& o) {
    truth_count += o.truth_count, matches += o.matches, misses += o.misses, false_positives += o.false_positives;
    id_switches += o.id_switches, fragmentations += o.fragmentations, distance_sum_m += o.distance_sum_m;
    return *this;
  }
};

// The true objects of a generated frame as the scores take them, at their box centres: those
// with at least kMinTruthPixels valid pixels must be tracked; those with fewer but some (at the
// image border, mostly hidden) are "don't care": a track on one is neither a match nor a false
// positive.
constexpr int kMinTruthPixels = 100;
struct MotTruth {
  std::map<int, Vec3d> positions;  // label -> box centre
  std::vector<Vec3d> dont_care;
};
MotTruth mot_truth_of(const sim::Scene& scene);

class MotAccumulator {
 public:
  explicit MotAccumulator(double match_distance_m = 0.1) : match_distance_m_(match_distance_m) {}
  // `truth`: object id -> true position; `tracks`: track id -> reported position (same frame).
  // `dont_care`: positions of objects too little in view to be required (a few pixels at the
  // image border): a track on one is neither a match nor a false positive.
  void add_frame(const std::map<int, Vec3d>& truth, const std::map<int, Vec3d>& tracks,
                 const std::vector<Vec3d>& dont_care = {});
  const MotScore& score() const { return score_; }
  // The track a true object was last matched to, or -1.
  int last_track_of(int truth_id) const {
    const auto it = last_track_.find(truth_id);
    return it == last_track_.end() ? -1 : it->second;
  }
  // ID switches of one true object.
  int id_switches_of(int truth_id) const {
    const auto it = switches_.find(truth_id);
    return it == switches_.end() ? 0 : it->second;
  }

 private:
  double match_distance_m_;
  MotScore score_;
  std::map<int, int> last_track_;  // truth id -> track id it was last matched to
  std::map<int, bool> tracked_;    // truth id -> matched in its last frame in view
  std::map<int, int> switches_;    // truth id -> its ID switches
};

}  // namespace tablegrasp::eval
