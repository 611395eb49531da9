#include "tablegrasp/eval/mot_score.hpp"

#include <set>

#include "tablegrasp/tracking/hungarian.hpp"

namespace tablegrasp::eval {

MotTruth mot_truth_of(const sim::Scene& scene) {
  MotTruth truth;
  for (const auto& o : scene.objects) {
    const Vec3d centre = o.pose * Vec3d(0, 0, o.dimensions_m.z() / 2);
    if (o.num_valid_pixels >= kMinTruthPixels)
      truth.positions[o.label] = centre;
    else if (o.num_valid_pixels > 0)
      truth.dont_care.push_back(centre);
  }
  return truth;
}

void MotAccumulator::add_frame(const std::map<int, Vec3d>& truth, const std::map<int, Vec3d>& tracks,
                               const std::vector<Vec3d>& dont_care) {
  std::map<int, int> match;  // truth id -> track id
  std::set<int> used_tracks;
  // Keep last frame's pairs that are still close enough.
  for (const auto& [id, p] : truth) {
    const auto last = last_track_.find(id);
    if (last == last_track_.end()) continue;
    const auto t = tracks.find(last->second);
    if (t != tracks.end() && (t->second - p).norm() <= match_distance_m_ && !used_tracks.count(t->first)) {
      match[id] = t->first;
      used_tracks.insert(t->first);
    }
  }
  // The rest by minimum total distance.
  std::vector<int> truth_ids, track_ids;
  for (const auto& [id, p] : truth)
    if (!match.count(id)) truth_ids.push_back(id);
  for (const auto& [id, p] : tracks)
    if (!used_tracks.count(id)) track_ids.push_back(id);
  std::vector<double> cost(truth_ids.size() * track_ids.size());
  constexpr double kForbidden = 1e18;
  for (std::size_t a = 0; a < truth_ids.size(); ++a)
    for (std::size_t b = 0; b < track_ids.size(); ++b) {
      const double d = (truth.at(truth_ids[a]) - tracks.at(track_ids[b])).norm();
      cost[a * track_ids.size() + b] = d <= match_distance_m_ ? d : kForbidden;
    }
  const std::vector<int> assigned =
      tracking::solve_assignment(cost, int(truth_ids.size()), int(track_ids.size()), kForbidden);
  for (std::size_t a = 0; a < truth_ids.size(); ++a)
    if (assigned[a] >= 0) {
      match[truth_ids[a]] = track_ids[assigned[a]];
      used_tracks.insert(track_ids[assigned[a]]);
    }

  score_.truth_count += int(truth.size());
  score_.matches += int(match.size());
  score_.misses += int(truth.size() - match.size());
  for (const auto& [id, p] : tracks) {
    if (used_tracks.count(id)) continue;
    bool on_dont_care = false;
    for (const Vec3d& q : dont_care) on_dont_care |= (q - p).norm() <= match_distance_m_;
    score_.false_positives += !on_dont_care;
  }
  for (const auto& [id, p] : truth) {
    const auto m = match.find(id);
    const bool now = m != match.end();
    const auto was = tracked_.find(id);
    if (now) {
      score_.distance_sum_m += (tracks.at(m->second) - p).norm();
      const auto last = last_track_.find(id);
      if (last != last_track_.end() && last->second != m->second) ++score_.id_switches, ++switches_[id];
      if (was != tracked_.end() && !was->second) ++score_.fragmentations;
      last_track_[id] = m->second;
    }
    tracked_[id] = now;
  }
}

}  // namespace tablegrasp::eval
