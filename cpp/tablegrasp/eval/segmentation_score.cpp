#include "tablegrasp/eval/segmentation_score.hpp"

#include <map>
#include <utility>

namespace tablegrasp::eval {

SegmentationScore score_segmentation(const std::vector<std::uint32_t>& truth,
                                     const std::vector<std::uint16_t>& predicted,
                                     const std::vector<std::uint8_t>& valid, int min_valid_pixels) {
  std::map<std::uint32_t, int> truth_size;
  std::map<std::uint16_t, int> predicted_size;
  std::map<std::pair<std::uint32_t, std::uint16_t>, int> overlap;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!valid[i]) continue;
    if (truth[i]) ++truth_size[truth[i]];
    if (predicted[i]) ++predicted_size[predicted[i]];
    if (truth[i] && predicted[i]) ++overlap[{truth[i], predicted[i]}];
  }
  SegmentationScore score;
  for (const auto& [id, size] : truth_size) score.true_objects += size >= min_valid_pixels;

  // A prediction lying mostly on a true object too small to count is neither right nor wrong.
  std::map<std::uint16_t, std::pair<std::uint32_t, int>> best_truth;  // prediction -> (truth, overlap)
  for (const auto& [key, count] : overlap) {
    auto& best = best_truth[key.second];
    if (count > best.second) best = {key.first, count};
  }
  for (const auto& [id, size] : predicted_size) {
    const auto it = best_truth.find(id);
    const bool on_small_object =
        it != best_truth.end() && 2 * it->second.second > size && truth_size[it->second.first] < min_valid_pixels;
    score.predicted_objects += !on_small_object;
  }
  // IoU > 0.5 pairs are unique on both sides, since segments are disjoint.
  for (const auto& [key, count] : overlap) {
    const int t = truth_size[key.first];
    if (t < min_valid_pixels) continue;
    const double iou = double(count) / double(t + predicted_size[key.second] - count);
    if (iou >= 0.5) {
      ++score.found_objects;
      score.iou_sum += iou;
    }
  }
  return score;
}

}  // namespace tablegrasp::eval
