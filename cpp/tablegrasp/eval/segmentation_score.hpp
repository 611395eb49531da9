#pragma once
// Scores a segmentation against ground-truth labels: objects matched one to one by IoU >= 0.5 over
// valid-depth pixels, counting only true objects with enough valid pixels.
#include <cstdint>
#include <vector>

namespace tablegrasp::eval {

struct SegmentationScore {
  int true_objects = 0;       // ground-truth objects with >= min_valid_pixels valid pixels
  int found_objects = 0;      // of those, matched with IoU >= 0.5
  int predicted_objects = 0;  // predicted segments, less those on ignored (too small) true objects
  double iou_sum = 0.0;       // over matched objects
  int false_positives() const { return predicted_objects - found_objects; }
  SegmentationScore& operator+=(const SegmentationScore& o) {
    true_objects += o.true_objects, found_objects += o.found_objects;
    predicted_objects += o.predicted_objects, iou_sum += o.iou_sum;
    return *this;
  }
};

// `truth[i]`: object id of pixel i (0 = no object); `predicted[i]`: segment id (0 = none);
// `valid[i]` != 0 where the depth is valid. Ids may be sparse.
SegmentationScore score_segmentation(const std::vector<std::uint32_t>& truth,
                                     const std::vector<std::uint16_t>& predicted,
                                     const std::vector<std::uint8_t>& valid, int min_valid_pixels = 30);

}  // namespace tablegrasp::eval
