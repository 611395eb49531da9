// Segmentation scored against the generated scenes' truth (eval::score_segmentation).
#include <gtest/gtest.h>

#include <cmath>

#include "common/scenes.hpp"
#include "tablegrasp/eval/segmentation_score.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp {
namespace {

using test::render_scene;

TEST(Clustering, KeepsTwoCentimetreGapsApart) {
  int pairs = 0;
  for (int seed = 0; seed < 6; ++seed) {
    const auto f = render_scene(sim::Family::kClutter, 70 + seed, 0);
    Pipeline pipeline;
    Camera camera = f.scene.camera;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, camera);
    std::vector<std::uint32_t> truth(f.rendering.labels.begin(), f.rendering.labels.end());
    for (auto& t : truth) t = t >= 2 ? t : 0;
    std::vector<std::uint8_t> valid(truth.size());
    for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = std::isfinite(f.rendering.depth.depth_m(int(i)));
    const auto score = eval::score_segmentation(truth, r.labels, valid);
    pairs += score.true_objects;
    EXPECT_GE(score.found_objects, score.true_objects - 1) << "seed " << seed;
  }
  EXPECT_GT(pairs, 10);
}

// Recall, precision and IoU on a small fixed set of every family, at both reference sizes.
TEST(Pipeline, AccuracyOnAFixedSet) {
  eval::SegmentationScore total;
  int objects_in_empty = 0;
  for (int width : {640, 160})
    for (const auto& name : sim::family_names())
      for (int index = 0; index < 3; ++index) {
        const sim::Family family = sim::family_from_name(name);
        const auto f = render_scene(family, 500 + width, index * 13, false, width);
        Pipeline pipeline;
        const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
        std::vector<std::uint32_t> truth(f.rendering.labels.begin(), f.rendering.labels.end());
        for (auto& t : truth) t = t >= 2 ? t : 0;
        std::vector<std::uint8_t> valid(truth.size());
        for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = std::isfinite(f.rendering.depth.depth_m(int(i)));
        const auto s = eval::score_segmentation(truth, r.labels, valid);
        total += s;
        if (f.scene.objects.empty()) objects_in_empty += int(r.objects.size());
      }
  ASSERT_GT(total.true_objects, 50);
  EXPECT_GE(double(total.found_objects) / total.true_objects, 0.95);
  EXPECT_GE(double(total.found_objects) / total.predicted_objects, 0.95);
  EXPECT_GE(total.iou_sum / total.found_objects, 0.85);
  EXPECT_EQ(objects_in_empty, 0);
}

}  // namespace
}  // namespace tablegrasp
