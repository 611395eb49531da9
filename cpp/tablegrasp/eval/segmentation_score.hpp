#pragma once
// Scores a segmentation against ground-truth labels, two ways:
// - object recall/precision: objects matched one to one by IoU >= 0.5 over valid-depth pixels,
//   counting only true objects with enough valid pixels (score_segmentation);
// - the unseen-object segmentation metric of the OSD/OCID evaluations (UOIS-Net, UCN): true and
//   predicted objects matched one to one by the Hungarian method on their F-measure, then overlap
//   and boundary precision/recall/F and the share of true objects matched with F >= 0.75
//   (score_overlap). Per frame; the literature reports the mean over frames.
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

// The true objects found, as score_segmentation counts them: each true object of at least
// min_valid_pixels valid pixels with the predicted segment it overlaps at IoU >= 0.5 (one at most:
// segments are disjoint), in ascending true id.
struct ObjectMatch {
  std::uint32_t truth_id = 0;
  std::uint16_t predicted_id = 0;
  double iou = 0.0;
};
std::vector<ObjectMatch> match_objects(const std::vector<std::uint32_t>& truth,
                                       const std::vector<std::uint16_t>& predicted,
                                       const std::vector<std::uint8_t>& valid, int min_valid_pixels = 30);

// One frame's overlap and boundary measures, each in [0, 1]. Frames without true or without
// predicted objects score as the literature's evaluation does (nothing and nothing: 1 everywhere;
// no prediction: precision 1, recall 0, F 0; no true object: precision 0, recall 1, F 0).
struct OverlapScore {
  double overlap_precision = 0, overlap_recall = 0, overlap_f = 0;
  double boundary_precision = 0, boundary_recall = 0, boundary_f = 0;
  double share_f75 = 0;  // share of the true objects whose matched prediction has overlap F > 0.75
  int true_objects = 0, predicted_objects = 0;
};

// All pixels count, as in the literature (a depth-only method loses the invalid-depth ones).
// An object's boundary is drawn as in the DAVIS/UOIS evaluations (pixels whose mask value differs
// from the right, lower or lower-right neighbour's); a matched pair's boundary pixel is right
// when the other's boundary passes within `boundary_tolerance_px` (3 at 640 x 480: 0.003 of the
// image diagonal, see boundary_tolerance_px()). The precisions divide by every predicted object's
// pixels (boundary pixels), the recalls by every true object's. Throws InvalidArgument when the
// images' sizes differ from width x height.
OverlapScore score_overlap(const std::vector<std::uint32_t>& truth, const std::vector<std::uint16_t>& predicted,
                           int width, int height, int boundary_tolerance_px);

// The literature's tolerance, 0.003 of the image diagonal rounded up: 3 px at 640 x 480.
int boundary_tolerance_px(int width, int height);

// The mean over frames of every measure; the object counts are summed.
struct OverlapMean {
  OverlapScore sum;
  int frames = 0;
  void add(const OverlapScore& s);
  OverlapMean& operator+=(const OverlapMean& o);
  OverlapScore mean() const;
};

}  // namespace tablegrasp::eval
