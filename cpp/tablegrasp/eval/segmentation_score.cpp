#include "tablegrasp/eval/segmentation_score.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/tracking/hungarian.hpp"

namespace tablegrasp::eval {

namespace {

// Valid pixels per true object, per predicted segment, and per pair of them.
struct Overlaps {
  std::map<std::uint32_t, int> truth_size;
  std::map<std::uint16_t, int> predicted_size;
  std::map<std::pair<std::uint32_t, std::uint16_t>, int> shared;
};

Overlaps count_overlaps(const std::vector<std::uint32_t>& truth, const std::vector<std::uint16_t>& predicted,
                        const std::vector<std::uint8_t>& valid) {
  Overlaps o;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!valid[i]) continue;
    if (truth[i]) ++o.truth_size[truth[i]];
    if (predicted[i]) ++o.predicted_size[predicted[i]];
    if (truth[i] && predicted[i]) ++o.shared[{truth[i], predicted[i]}];
  }
  return o;
}

// IoU > 0.5 pairs are unique on both sides, since segments are disjoint.
std::vector<ObjectMatch> matches_of(Overlaps& o, int min_valid_pixels) {
  std::vector<ObjectMatch> matches;
  for (const auto& [key, count] : o.shared) {
    const int t = o.truth_size[key.first];
    if (t < min_valid_pixels) continue;
    const double iou = double(count) / double(t + o.predicted_size[key.second] - count);
    if (iou >= 0.5) matches.push_back({key.first, key.second, iou});
  }
  return matches;
}

}  // namespace

std::vector<ObjectMatch> match_objects(const std::vector<std::uint32_t>& truth,
                                       const std::vector<std::uint16_t>& predicted,
                                       const std::vector<std::uint8_t>& valid, int min_valid_pixels) {
  Overlaps o = count_overlaps(truth, predicted, valid);
  return matches_of(o, min_valid_pixels);
}

SegmentationScore score_segmentation(const std::vector<std::uint32_t>& truth,
                                     const std::vector<std::uint16_t>& predicted,
                                     const std::vector<std::uint8_t>& valid, int min_valid_pixels) {
  Overlaps o = count_overlaps(truth, predicted, valid);
  SegmentationScore score;
  for (const auto& [id, size] : o.truth_size) score.true_objects += size >= min_valid_pixels;

  // A prediction lying mostly on a true object too small to count is neither right nor wrong.
  std::map<std::uint16_t, std::pair<std::uint32_t, int>> best_truth;  // prediction -> (truth, overlap)
  for (const auto& [key, count] : o.shared) {
    auto& best = best_truth[key.second];
    if (count > best.second) best = {key.first, count};
  }
  for (const auto& [id, size] : o.predicted_size) {
    const auto it = best_truth.find(id);
    const bool on_small_object =
        it != best_truth.end() && 2 * it->second.second > size && o.truth_size[it->second.first] < min_valid_pixels;
    score.predicted_objects += !on_small_object;
  }
  for (const ObjectMatch& m : matches_of(o, min_valid_pixels)) {
    ++score.found_objects;
    score.iou_sum += m.iou;
  }
  return score;
}

}  // namespace tablegrasp::eval

namespace tablegrasp::eval {

namespace {

// Dense 1..N indices for sparse ids (0 stays 0), and the number N.
template <typename Id>
int dense_ids(const std::vector<Id>& ids, std::vector<int>& dense) {
  std::map<Id, int> index;
  dense.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!ids[i]) {
      dense[i] = 0;
      continue;
    }
    const auto [it, added] = index.emplace(ids[i], int(index.size()) + 1);
    dense[i] = it->second;
  }
  return int(index.size());
}

// One object's boundary pixels, as the DAVIS/UOIS evaluations draw them: a pixel whose mask value
// differs from its right, lower or lower-right neighbour's (inside the image).
void boundary_of(const std::vector<int>& label, int object, int width, int height, std::vector<int>& boundary) {
  boundary.clear();
  const auto in = [&](int u, int v) { return label[std::size_t(v) * width + u] == object; };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const bool m = in(u, v);
      const bool right = u + 1 < width && in(u + 1, v) != m, down = v + 1 < height && in(u, v + 1) != m;
      const bool diagonal = u + 1 < width && v + 1 < height && in(u + 1, v + 1) != m;
      if (right || down || diagonal) boundary.push_back(v * width + u);
    }
}

// How many of `pixels` lie within `r` pixels (a disc) of a pixel marked in `marks`.
int count_near(const std::vector<int>& pixels, const std::vector<std::uint8_t>& marks, int width, int height, int r) {
  int hits = 0;
  for (int i : pixels) {
    const int v = i / width, u = i - v * width;
    bool hit = false;
    for (int dv = std::max(-r, -v); dv <= r && v + dv < height && !hit; ++dv)
      for (int du = std::max(-r, -u); du <= r && u + du < width; ++du)
        if (du * du + dv * dv <= r * r && marks[std::size_t(i + dv * width + du)]) {
          hit = true;
          break;
        }
    hits += hit;
  }
  return hits;
}

double f_measure(double precision, double recall) {
  return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
}

}  // namespace

int boundary_tolerance_px(int width, int height) {
  return std::max(1, int(std::ceil(0.003 * std::hypot(double(width), double(height)))));
}

OverlapScore score_overlap(const std::vector<std::uint32_t>& truth, const std::vector<std::uint16_t>& predicted,
                           int width, int height, int boundary_tolerance_px) {
  const std::size_t n = std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0));
  if (width <= 0 || height <= 0 || truth.size() != n || predicted.size() != n)
    throw InvalidArgument("score_overlap: the truth (" + std::to_string(truth.size()) +
                          " pixels) and the prediction (" + std::to_string(predicted.size()) + ") must both be " +
                          std::to_string(width) + "x" + std::to_string(height));
  if (boundary_tolerance_px < 0) throw InvalidArgument("score_overlap: the boundary tolerance must be >= 0 pixels");
  std::vector<int> t_label, p_label;
  const int T = dense_ids(truth, t_label), P = dense_ids(predicted, p_label);
  OverlapScore s;
  s.true_objects = T, s.predicted_objects = P;
  // The edge cases as the literature's evaluation scores them.
  if (T == 0 || P == 0) {
    const double none_true = T == 0, none_predicted = P == 0;
    s.overlap_precision = s.boundary_precision = none_predicted;
    s.overlap_recall = s.boundary_recall = none_true;
    s.overlap_f = s.boundary_f = s.share_f75 = none_true && none_predicted;
    return s;
  }
  // Sizes and intersections (index 0: background).
  std::vector<double> t_size(T + 1, 0), p_size(P + 1, 0), both(std::size_t(T + 1) * (P + 1), 0);
  for (std::size_t i = 0; i < n; ++i) {
    ++t_size[t_label[i]], ++p_size[p_label[i]];
    ++both[std::size_t(t_label[i]) * (P + 1) + p_label[i]];
  }
  // Matched one to one on F (cost 1 - F), min(T, P) pairs.
  std::vector<double> cost(std::size_t(T) * P), f(std::size_t(T) * P);
  for (int t = 1; t <= T; ++t)
    for (int p = 1; p <= P; ++p) {
      const double common = both[std::size_t(t) * (P + 1) + p];
      const double value = f_measure(common / p_size[p], common / t_size[t]);
      f[std::size_t(t - 1) * P + (p - 1)] = value;
      cost[std::size_t(t - 1) * P + (p - 1)] = 1.0 - value;
    }
  const std::vector<int> match = tracking::solve_assignment(cost, T, P, 2.0);

  // Boundaries: a matched pair's boundary pixels within the tolerance of the other's.
  std::vector<std::vector<int>> t_boundary(T + 1), p_boundary(P + 1);
  double t_boundary_total = 0, p_boundary_total = 0;
  for (int t = 1; t <= T; ++t) {
    boundary_of(t_label, t, width, height, t_boundary[t]);
    t_boundary_total += double(t_boundary[t].size());
  }
  for (int p = 1; p <= P; ++p) {
    boundary_of(p_label, p, width, height, p_boundary[p]);
    p_boundary_total += double(p_boundary[p].size());
  }
  std::vector<std::uint8_t> marks(n, 0);
  const auto mark = [&](const std::vector<int>& pixels, std::uint8_t value) {
    for (int i : pixels) marks[std::size_t(i)] = value;
  };
  double common = 0, t_boundary_hit = 0, p_boundary_hit = 0;
  int above_75 = 0;
  for (int t = 1; t <= T; ++t) {
    const int p = match[std::size_t(t - 1)] + 1;
    if (p == 0) continue;
    common += both[std::size_t(t) * (P + 1) + p];
    above_75 += f[std::size_t(t - 1) * P + (p - 1)] > 0.75;
    mark(t_boundary[t], 1);
    p_boundary_hit += count_near(p_boundary[p], marks, width, height, boundary_tolerance_px);
    mark(t_boundary[t], 0);
    mark(p_boundary[p], 1);
    t_boundary_hit += count_near(t_boundary[t], marks, width, height, boundary_tolerance_px);
    mark(p_boundary[p], 0);
  }
  double t_total = 0, p_total = 0;
  for (int t = 1; t <= T; ++t) t_total += t_size[t];
  for (int p = 1; p <= P; ++p) p_total += p_size[p];
  s.overlap_precision = common / p_total;
  s.overlap_recall = common / t_total;
  s.overlap_f = f_measure(s.overlap_precision, s.overlap_recall);
  s.boundary_precision = p_boundary_total > 0 ? p_boundary_hit / p_boundary_total : 0.0;
  s.boundary_recall = t_boundary_total > 0 ? t_boundary_hit / t_boundary_total : 0.0;
  s.boundary_f = f_measure(s.boundary_precision, s.boundary_recall);
  s.share_f75 = double(above_75) / T;
  return s;
}

void OverlapMean::add(const OverlapScore& s) {
  OverlapScore& m = sum;
  m.overlap_precision += s.overlap_precision, m.overlap_recall += s.overlap_recall, m.overlap_f += s.overlap_f;
  m.boundary_precision += s.boundary_precision, m.boundary_recall += s.boundary_recall;
  m.boundary_f += s.boundary_f, m.share_f75 += s.share_f75;
  m.true_objects += s.true_objects, m.predicted_objects += s.predicted_objects;
  ++frames;
}

OverlapMean& OverlapMean::operator+=(const OverlapMean& o) {
  add(o.sum);
  frames += o.frames - 1;  // add() counted o's sums as one frame
  return *this;
}

OverlapScore OverlapMean::mean() const {
  OverlapScore m = sum;
  const double k = frames ? 1.0 / frames : 0.0;
  for (double* x : {&m.overlap_precision, &m.overlap_recall, &m.overlap_f, &m.boundary_precision, &m.boundary_recall,
                    &m.boundary_f, &m.share_f75})
    *x *= k;
  return m;
}

}  // namespace tablegrasp::eval
