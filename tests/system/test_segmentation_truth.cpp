// Segmentation scored against the generated scenes' truth (eval::score_segmentation, score_overlap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"

#include "common/scenes.hpp"
#include "tablegrasp/eval/segmentation_score.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/sequence.hpp"

namespace tablegrasp {
namespace {

using test::render_scene;

// A rendered scene's true object labels (0 elsewhere) and valid-depth mask, as score_segmentation takes them.
std::pair<std::vector<std::uint32_t>, std::vector<std::uint8_t>> truth_and_valid(const test::RenderedScene& f) {
  std::vector<std::uint32_t> truth(f.rendering.labels.begin(), f.rendering.labels.end());
  for (auto& t : truth) t = t >= 2 ? t : 0;
  std::vector<std::uint8_t> valid(truth.size());
  for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = std::isfinite(f.rendering.depth.depth_m(int(i)));
  return {truth, valid};
}

// A generated scene as `tablegrasp synth` renders it (its noise seeded with seed * 7919 + index).
test::RenderedScene render_as_synth(sim::Family family, std::uint64_t seed, int index,
                                    const sim::SceneParams& params = {}) {
  test::RenderedScene f{sim::generate_scene(family, seed, index, params), {}};
  f.rendering = sim::render(f.scene, sim::SensorParams{}, seed * 7919 + std::uint64_t(index));
  return f;
}

// Segments the scene with the defaults: every object found, no false one.
void expect_every_object_found(const test::RenderedScene& f, int index) {
  const auto [truth, valid] = truth_and_valid(f);
  Pipeline pipeline;
  const auto s = eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
  ASSERT_GE(s.true_objects, 3) << "scene " << index;
  EXPECT_EQ(s.found_objects, s.true_objects) << "scene " << index;
  EXPECT_EQ(s.false_positives(), 0) << "scene " << index;
}

// A w x h label image with `id` on the columns [first, end) of every row.
std::vector<std::uint32_t> columns(int w, int h, int first, int end, std::uint32_t id,
                                   std::vector<std::uint32_t> labels = {}) {
  labels.resize(std::size_t(w) * h, 0);
  for (int v = 0; v < h; ++v)
    for (int u = first; u < end; ++u) labels[std::size_t(v) * w + u] = id;
  return labels;
}

std::vector<std::uint16_t> as_prediction(const std::vector<std::uint32_t>& labels) {
  return {labels.begin(), labels.end()};
}

TEST(OverlapScore, PerfectSegmentationScoresOneWhateverTheIds) {
  const auto truth = columns(20, 10, 10, 16, 30, columns(20, 10, 2, 7, 20));
  const auto predicted = as_prediction(columns(20, 10, 10, 16, 1, columns(20, 10, 2, 7, 9)));
  const eval::OverlapScore s = eval::score_overlap(truth, predicted, 20, 10, 3);
  EXPECT_EQ(s.true_objects, 2);
  EXPECT_EQ(s.predicted_objects, 2);
  for (double x : {s.overlap_precision, s.overlap_recall, s.overlap_f, s.boundary_precision, s.boundary_recall,
                   s.boundary_f, s.share_f75})
    EXPECT_DOUBLE_EQ(x, 1.0);
}

TEST(OverlapScore, MergedAndSplitObjectsAsHandComputed) {
  // Two true halves of a 10 x 10 image predicted as one segment: the match covers one half, so
  // 50 of 100 predicted and of 100 true pixels; that pair's F is 2/3, below 0.75.
  const auto halves = columns(10, 10, 5, 10, 3, columns(10, 10, 0, 5, 2));
  const auto whole = columns(10, 10, 0, 10, 1);
  const eval::OverlapScore merged = eval::score_overlap(halves, as_prediction(whole), 10, 10, 3);
  EXPECT_DOUBLE_EQ(merged.overlap_precision, 0.5);
  EXPECT_DOUBLE_EQ(merged.overlap_recall, 0.5);
  EXPECT_DOUBLE_EQ(merged.overlap_f, 0.5);
  EXPECT_DOUBLE_EQ(merged.share_f75, 0.0);
  // One true object split in two: the same numbers the other way round.
  const eval::OverlapScore split = eval::score_overlap(whole, as_prediction(halves), 10, 10, 3);
  EXPECT_DOUBLE_EQ(split.overlap_precision, 0.5);
  EXPECT_DOUBLE_EQ(split.overlap_recall, 0.5);
  EXPECT_DOUBLE_EQ(split.share_f75, 0.0);
  // Three of four objects right, one missed: overlap recall 3/4, precision 1, %75 3/4.
  auto four = columns(40, 5, 0, 10, 1);
  four = columns(40, 5, 10, 20, 2, four), four = columns(40, 5, 20, 30, 3, four);
  const auto three = as_prediction(four);
  four = columns(40, 5, 30, 40, 4, four);
  const eval::OverlapScore missed = eval::score_overlap(four, three, 40, 5, 3);
  EXPECT_DOUBLE_EQ(missed.overlap_precision, 1.0);
  EXPECT_DOUBLE_EQ(missed.overlap_recall, 0.75);
  EXPECT_DOUBLE_EQ(missed.share_f75, 0.75);
  EXPECT_DOUBLE_EQ(missed.boundary_precision, 1.0);
  EXPECT_LT(missed.boundary_recall, 1.0);
}

TEST(OverlapScore, BoundaryToleranceAndEdgeCases) {
  // A prediction 2 px to the right of the truth: its boundary is right within 3 px, not within 1.
  const auto truth = columns(40, 30, 10, 25, 5);
  const auto shifted = as_prediction(columns(40, 30, 12, 27, 1));
  EXPECT_DOUBLE_EQ(eval::score_overlap(truth, shifted, 40, 30, 3).boundary_f, 1.0);
  EXPECT_LT(eval::score_overlap(truth, shifted, 40, 30, 1).boundary_f, 0.8);
  EXPECT_EQ(eval::boundary_tolerance_px(640, 480), 3);
  EXPECT_EQ(eval::boundary_tolerance_px(160, 120), 1);

  const std::vector<std::uint32_t> nothing(40 * 30, 0);
  const std::vector<std::uint16_t> no_prediction(40 * 30, 0);
  const eval::OverlapScore empty = eval::score_overlap(nothing, no_prediction, 40, 30, 3);
  EXPECT_DOUBLE_EQ(empty.overlap_f, 1.0);
  EXPECT_DOUBLE_EQ(empty.share_f75, 1.0);
  const eval::OverlapScore missed = eval::score_overlap(truth, no_prediction, 40, 30, 3);
  EXPECT_DOUBLE_EQ(missed.overlap_precision, 1.0);
  EXPECT_DOUBLE_EQ(missed.overlap_recall, 0.0);
  EXPECT_DOUBLE_EQ(missed.overlap_f, 0.0);
  const eval::OverlapScore invented = eval::score_overlap(nothing, shifted, 40, 30, 3);
  EXPECT_DOUBLE_EQ(invented.overlap_precision, 0.0);
  EXPECT_DOUBLE_EQ(invented.overlap_f, 0.0);

  eval::OverlapMean mean;
  mean.add(empty), mean.add(missed);
  EXPECT_DOUBLE_EQ(mean.mean().overlap_f, 0.5);
  EXPECT_DOUBLE_EQ(mean.mean().overlap_recall, 0.5);

  EXPECT_THROW(eval::score_overlap(truth, shifted, 40, 31, 3), InvalidArgument);
  EXPECT_THROW(eval::score_overlap(truth, no_prediction, 0, 0, 3), InvalidArgument);
  EXPECT_THROW(eval::score_overlap(truth, shifted, 40, 30, -1), InvalidArgument);
}

TEST(Clustering, KeepsTwoCentimetreGapsApart) {
  int pairs = 0;
  for (int seed = 0; seed < 6; ++seed) {
    const auto f = render_scene(sim::Family::kClutter, 70 + seed, 0);
    Pipeline pipeline;
    Camera camera = f.scene.camera;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, camera);
    const auto [truth, valid] = truth_and_valid(f);
    const auto score = eval::score_segmentation(truth, r.labels, valid);
    pairs += score.true_objects;
    EXPECT_GE(score.found_objects, score.true_objects - 1) << "seed " << seed;
  }
  EXPECT_GT(pairs, 10);
}

// Recall, precision and IoU on a small fixed set of every family with one support surface, at both
// reference sizes.
TEST(Pipeline, AccuracyOnAFixedSet) {
  eval::SegmentationScore total;
  eval::OverlapMean overlap;
  int objects_in_empty = 0;
  for (int width : {640, 160})
    for (const auto& name : sim::family_names())
      for (int index = 0; index < 3; ++index) {
        const sim::Family family = sim::family_from_name(name);
        // The two-surface families have their own tests (Pipeline.*IsASecondSurface).
        if (family == sim::Family::kSideTable || family == sim::Family::kWallShelf) continue;
        const auto f = render_scene(family, 500 + width, index * 13, false, width);
        Pipeline pipeline;
        const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
        const auto [truth, valid] = truth_and_valid(f);
        const auto s = eval::score_segmentation(truth, r.labels, valid);
        total += s;
        overlap.add(
            eval::score_overlap(truth, r.labels, f.rendering.depth.width(), f.rendering.depth.height(),
                                eval::boundary_tolerance_px(f.rendering.depth.width(), f.rendering.depth.height())));
        if (f.scene.objects.empty()) objects_in_empty += int(r.objects.size());
      }
  ASSERT_GT(total.true_objects, 50);
  EXPECT_GE(double(total.found_objects) / total.true_objects, 0.95);
  EXPECT_GE(double(total.found_objects) / total.predicted_objects, 0.95);
  EXPECT_GE(total.iou_sum / total.found_objects, 0.85);
  EXPECT_EQ(objects_in_empty, 0);
  EXPECT_GE(overlap.mean().overlap_f, 0.9);
  EXPECT_GE(overlap.mean().share_f75, 0.9);
}

// OSD learn frames (real Kinect, pose unknown), scored as `segment --dir` scores them.
class OsdFrames {
 public:
  OsdFrames() : dir_(std::filesystem::path(TABLEGRASP_SHARED_DIR) / "data/real/osd-learn") {}
  bool present() const { return std::filesystem::exists(dir_ / "camera.json"); }
  std::filesystem::path dir() const { return dir_; }
  eval::SegmentationScore score(const std::string& name, const PipelineParams& params = {}) const {
    const Camera camera = io::read_camera_file((dir_ / "camera.json").string());
    const DepthImage depth = io::read_depth_png((dir_ / (name + "_depth.png")).string(), camera);
    const Image16 labels = io::read_png_labels((dir_ / (name + "_label.png")).string());
    std::vector<std::uint32_t> truth(labels.data.size());
    for (std::size_t i = 0; i < truth.size(); ++i) truth[i] = labels.data[i] >= 20 ? labels.data[i] / 10 : 0;
    std::vector<std::uint8_t> valid(truth.size());
    for (int i = 0; i < depth.size(); ++i) valid[std::size_t(i)] = std::isfinite(depth.depth_m(i));
    Pipeline pipeline(params);
    return eval::score_segmentation(truth, pipeline.segment(depth, camera).labels, valid);
  }

 private:
  std::filesystem::path dir_;
};

// Bowls, pots and mugs seen from above: the near wall and the inner far wall meet only along the
// rim, and each container is still one object.
TEST(Pipeline, RealContainersSeenIntoAreOneObjectEach) {
  const OsdFrames osd;
  if (!osd.present()) GTEST_SKIP() << osd.dir() << " is not here";
  PipelineParams unmerged;
  unmerged.objects.merge_container_pieces = false;
  int objects = 0, false_without = 0;
  for (const char* name : {"learn33", "learn34", "learn35", "learn37", "learn39"}) {
    const auto s = osd.score(name);
    EXPECT_EQ(s.found_objects, s.true_objects) << name;
    EXPECT_EQ(s.false_positives(), 0) << name;
    objects += s.true_objects;
    false_without += osd.score(name, unmerged).false_positives();
  }
  EXPECT_GE(objects, 15);
  EXPECT_GE(false_without, 5);  // the pieces, without the merge
}

// A box on a box, a pot on a tin, a box standing in front of another one (seen left and right
// of it): each object is one segment.
TEST(Pipeline, RealStackedAndHiddenObjectsAreSeparated) {
  const OsdFrames osd;
  if (!osd.present()) GTEST_SKIP() << osd.dir() << " is not here";
  PipelineParams unsplit;
  unsplit.objects.min_stack_step_m = 0;
  int found_without = 0, objects = 0;
  for (const char* name :
       {"learn17", "learn20", "learn21", "learn23", "learn25", "learn28", "learn29", "learn41", "learn42"}) {
    const auto s = osd.score(name);
    EXPECT_EQ(s.found_objects, s.true_objects) << name;
    EXPECT_EQ(s.false_positives(), 0) << name;
    objects += s.true_objects;
    found_without += osd.score(name, unsplit).found_objects;
  }
  EXPECT_GE(objects, 12);
  EXPECT_LE(found_without, objects - 5);
}

// The generated stacks and boxes side by side (family "stacked"): most are told apart, and far
// fewer without the split.
TEST(Pipeline, GeneratedStacksAreSeparated) {
  eval::SegmentationScore with, without;
  PipelineParams unsplit;
  unsplit.objects.min_stack_step_m = 0;
  for (int index = 0; index < 8; ++index) {
    const auto f = render_scene(sim::Family::kStacked, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline split_pipeline, plain_pipeline(unsplit);
    with += eval::score_segmentation(truth, split_pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
    without += eval::score_segmentation(truth, plain_pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
  }
  ASSERT_GT(with.true_objects, 25);
  const double recall = double(with.found_objects) / with.true_objects;
  EXPECT_GE(recall, 0.85);
  EXPECT_GE(double(with.found_objects) / with.predicted_objects, 0.97);
  EXPECT_LE(double(without.found_objects) / without.true_objects, recall - 0.15);
}

// Stacks seen at a grazing angle (a box's front face spans a few rows per centimetre of height) or
// with most of the lower top covered (a cup on a box, a small box at a large box's end): each
// object is one segment. Scenes 3, 4 and 22 came out with a stack merged while the drop below the
// lower top was sought three pixels out only and the top had to show 4 x 4 cm.
TEST(Pipeline, StacksSeenAtAGrazingAngleAreSeparated) {
  for (const int index : {3, 4, 11, 19, 22})
    expect_every_object_found(render_scene(sim::Family::kStacked, 2026, index, false, 640), index);
}

// A lower box's top about 1 m away, a strip of it showing beside what stands on it: its points'
// noise (2.3 mm) is as large as a 20 degree slope over the few pixels each flatness test spans, and
// most of the strip failed that test (`synth --family stacked --seed 2026`, scenes 7, 10 and 25 as
// the CLI renders them: one stack each came out as one object).
TEST(Pipeline, LowerTopsFlatWithinTheNoiseSplitTheStack) {
  for (const int index : {7, 10, 25})
    expect_every_object_found(render_as_synth(sim::Family::kStacked, 2026, index), index);
}

// At 160 x 120 a lower box's top about 1.4 m away may show as 9-11 pixels (held-out scenes:
// `synth --family stacked --size 160x120`, seed 7 scenes 9 and 20, seed 99 scene 18: one stack or
// pair each came out as one object while a top needed 12).
TEST(Pipeline, SmallLowerTopsAtALowResolutionSplitTheStack) {
  sim::SceneParams params;
  params.image_width_px = 160;
  params.image_height_px = 120;
  for (const auto& [seed, index] : {std::pair{7, 9}, std::pair{7, 20}, std::pair{99, 18}})
    expect_every_object_found(render_as_synth(sim::Family::kStacked, std::uint64_t(seed), index, params), index);
}

// A bowl's inner bottom at 160 x 120 is as flat and as few pixels as such a top, with the bowl's
// walls rising round it. Most of it lies under the walls' footprint, and it is no stack (tabletop
// scene 9 as `scripts/evaluate` renders it: the bowl came out as two objects without that test).
TEST(Pipeline, ABowlsInnerBottomIsNoTop) {
  sim::SceneParams params;
  params.image_width_px = 160;
  params.image_height_px = 120;
  expect_every_object_found(render_as_synth(sim::Family::kTabletop, 2026, 9, params), 9);
}

// Each true object found (as score_segmentation matches them, small ones too), with its true base:
// its bottom above the table (0 on it; the top under it when stacked).
struct FoundObject {
  const sim::ObjectTruth& truth;
  const perception::ObjectSegment& object;
  double true_base_m;
};
std::vector<FoundObject> objects_found(const test::RenderedScene& f, const SegmentationResult& r) {
  const auto [truth, valid] = truth_and_valid(f);
  std::vector<FoundObject> found;
  for (const eval::ObjectMatch& m : eval::match_objects(truth, r.labels, valid, 1)) {
    const auto t = std::find_if(f.scene.objects.begin(), f.scene.objects.end(),
                                [&](const sim::ObjectTruth& o) { return o.label == m.truth_id; });
    if (t != f.scene.objects.end())
      found.push_back(
          {*t, r.objects.at(std::size_t(m.predicted_id - 1)), t->pose.translation().z() - f.scene.support.height_m});
  }
  return found;
}

// An object standing on another one has its own box: from the top under it (base_m) to its own
// top, centred between them. Objects on the table stand on it (base_m 0). Its box reached down to
// the table before, so that it looked like the whole stack.
TEST(Pipeline, AStackedObjectsBoxStandsOnTheTopUnderIt) {
  int stacked = 0, on_table = 0, on_table_raised = 0;
  for (int index = 0; index < 8; ++index) {
    const auto f = render_scene(sim::Family::kStacked, 2026, index, false, 640);
    Pipeline pipeline;
    for (const auto& [truth, o, true_base] : objects_found(f, pipeline.segment(f.rendering.depth, f.scene.camera))) {
      if (true_base < 0.01) {
        ++on_table;
        on_table_raised += o.base_m > 0.0;
        continue;
      }
      ++stacked;
      EXPECT_NEAR(o.base_m, true_base, 0.005) << "scene " << index << ", object " << o.id;
      EXPECT_NEAR(o.extent_m.z(), o.height_m - o.base_m, 1e-9);
      EXPECT_NEAR(o.extent_m.z(), truth.dimensions_m.z(), 0.015) << "scene " << index << ", object " << o.id;
      EXPECT_NEAR(o.box_pose.translation().z(), f.scene.support.height_m + true_base + truth.dimensions_m.z() / 2, 0.01)
          << "scene " << index << ", object " << o.id;
    }
  }
  EXPECT_GE(stacked, 8);
  EXPECT_GE(on_table, 20);
  EXPECT_EQ(on_table_raised, 0);
}

// At 160 x 120 the crease between an upper object and the top under it is often lost, and the two
// are clusters of their own from the start (`scripts/evaluate`'s stacked scenes 14, 21, 24 and 38:
// each upper object stood on the table, base 0, before its lowest points were matched to the top
// beside them).
TEST(Pipeline, AnUpperObjectClusteredApartStandsOnTheTopUnderIt) {
  sim::SceneParams params;
  params.image_width_px = 160;
  params.image_height_px = 120;
  for (const int index : {14, 21, 24, 38}) {
    const auto f = render_as_synth(sim::Family::kStacked, 2026, index, params);
    Pipeline pipeline;
    int stacked = 0;
    for (const auto& [truth, o, true_base] : objects_found(f, pipeline.segment(f.rendering.depth, f.scene.camera))) {
      if (true_base < 0.01) continue;
      ++stacked;
      EXPECT_NEAR(o.base_m, true_base, 0.01) << "scene " << index << ", object " << o.id;
    }
    EXPECT_GE(stacked, 1) << "scene " << index;
  }
}

// A real cereal box leaning on another one (OSD learn26): bands of its face, 22-26 degrees from
// level, pass each point's flatness test within the noise; their fitted planes are not level, and
// the box stays one object.
TEST(Pipeline, ALeaningFaceIsNoTop) {
  const OsdFrames osd;
  if (!osd.present()) GTEST_SKIP() << osd.dir() << " is not here";
  const auto s = osd.score("learn26");
  EXPECT_EQ(s.found_objects, s.true_objects);
  EXPECT_EQ(s.false_positives(), 0);
}

// Stacks whose lower top shows only in pieces, cut by what stands on it, its shadow and the
// sensor's holes (scenes 24, 35); taller boxes beside lower ones, which keep their walls down to
// the table (3, 13, 19, 30, 33: their front faces went half to the lower ones, mean IoU 0.89), also
// when the lower one stands behind, showing a strip of its top only (23, 33: it was lost);
// two objects of one height that the camera sees a third one between (5: they were taken for one
// object hidden by it).
TEST(Pipeline, TopsInPiecesBoxesBesideAndObjectsSeenBetweenAreSeparated) {
  eval::SegmentationScore total;
  for (const int index : {3, 5, 13, 19, 23, 24, 30, 33, 35}) {
    const auto f = render_scene(sim::Family::kStacked, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    const auto s = eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
    // Scenes 23 and 33 have a low box behind a taller one it touches, showing a strip of its top.
    EXPECT_GE(s.found_objects, s.true_objects) << "scene " << index;
    EXPECT_EQ(s.false_positives(), 0) << "scene " << index;
    total += s;
  }
  EXPECT_GE(total.iou_sum / total.found_objects, 0.93);
}

// Two objects of one height far apart are not the pieces of one object hidden by what stands
// between them in the image (here a cylinder on a flat box in front of a box of the flat box's
// height, 0.45 m behind it, seen from a generated sequence's viewpoints).
TEST(Pipeline, ObjectsOfOneHeightFarApartStaySeparate) {
  const std::uint64_t seed = 2026 * 1000003ull + 8;  // `synth --sequence --family stacked --seed 2026`, the 9th
  const std::vector<sim::SequenceFrame> frames =
      sim::generate_sequence(seed, sim::SceneParams{}, sim::SequenceParams{}, sim::Family::kStacked);
  eval::SegmentationScore total;
  for (const int k : {10, 12, 14}) {
    test::RenderedScene f{frames[std::size_t(k)].scene, {}};
    f.rendering = sim::render(f.scene, sim::SensorParams{}, seed * 7919 + std::uint64_t(k));
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    total += eval::score_segmentation(truth, r.labels, valid);
    for (const auto& o : r.objects) EXPECT_LT(o.extent_m.head<2>().maxCoeff(), 0.3) << "frame " << k;
  }
  ASSERT_GE(total.true_objects, 12);
  EXPECT_GE(double(total.found_objects) / total.true_objects, 0.9);
}

// A desk against a wall, some with a cupboard beside it (family "against_wall"): neither is an
// object, each is reported with its reason, and the objects standing against them are found.
TEST(Pipeline, WallsAndCupboardsAreNoObjects) {
  eval::SegmentationScore total;
  int scenes_with_rejected = 0;
  for (int index = 0; index < 8; ++index) {
    const auto f = render_scene(sim::Family::kAgainstWall, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    total += eval::score_segmentation(truth, r.labels, valid);
    for (const auto& o : r.objects) EXPECT_LT(o.extent_m.head<2>().maxCoeff(), 0.4) << "scene " << index;
    scenes_with_rejected += !r.rejected.empty();
    for (const auto& s : r.rejected) {
      EXPECT_NE(std::string(s.reason).find("objects.max_height_m"), std::string::npos);
      EXPECT_GT(s.num_points, 100);
    }
  }
  ASSERT_GT(total.true_objects, 15);
  EXPECT_GE(double(total.found_objects) / total.true_objects, 0.95);
  EXPECT_GE(double(total.found_objects) / total.predicted_objects, 0.95);
  EXPECT_GE(scenes_with_rejected, 6);
}

// The wall behind the desk seen only as a strip up to the image's top border (a generated
// sequence's frames 40 and 77). In frame 40 it neither rises beyond max_height_m in view nor goes
// on 0.5 m beyond the desk's edge, and it took the tea box standing against it into one object
// 0.54 m long, 20 cm off the box's place: cut by the top border, half that length beyond the edge
// (here 0.41 m) makes it a structure. In frame 77 a filter box stands against it, wholly inside
// the desk's region; its points off the structure's footprint grid were taken for points over the
// grid's border cells, and half the box went with the wall, the rest in two pieces.
TEST(Pipeline, AWallCutByTheImageTopIsNoObject) {
  const std::uint64_t seed = 2026 * 1000003ull + 6;  // `synth --sequence --family against_wall --seed 2026`, the 7th
  const std::vector<sim::SequenceFrame> frames =
      sim::generate_sequence(seed, sim::SceneParams{}, sim::SequenceParams{}, sim::Family::kAgainstWall);
  for (const auto& [k, objects] : {std::pair{40, 5}, std::pair{77, 6}}) {
    test::RenderedScene f{frames[std::size_t(k)].scene, {}};
    f.rendering = sim::render(f.scene, sim::SensorParams{}, seed * 7919 + std::uint64_t(k));
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    const eval::SegmentationScore s = eval::score_segmentation(truth, r.labels, valid);
    ASSERT_EQ(s.true_objects, objects) << "frame " << k;
    EXPECT_EQ(s.found_objects, s.true_objects) << "frame " << k;
    EXPECT_EQ(s.false_positives(), 0) << "frame " << k;
    for (const auto& o : r.objects) EXPECT_LT(o.extent_m.head<2>().maxCoeff(), 0.3) << "frame " << k;
    EXPECT_TRUE(std::any_of(r.rejected.begin(), r.rejected.end(),
                            [](const auto& structure) {
                              return std::string(structure.reason).find("up out of the image") != std::string::npos;
                            }))
        << "frame " << k;
  }
}

// Pens (1 cm thick) at 160 x 120, one or two pixels wide: the 3 x 3 mean height halves theirs, and
// most were lost. Along the pen the mean of three pixels keeps it (a thin ridge on the table), and
// the pen's pixels above the minimum height that no line fits join the pieces found.
TEST(Pipeline, PensAtALowResolutionAreFound) {
  eval::SegmentationScore pens;
  for (const sim::Family family : {sim::Family::kClutter, sim::Family::kTabletop, sim::Family::kAgainstWall})
    for (int index = 0; index < 40; ++index) {
      const auto f = render_scene(family, 2026, index, false, 160);
      auto [truth, valid] = truth_and_valid(f);
      // Only the pens count as true objects.
      std::vector<std::uint32_t> pen_labels;
      for (const sim::ObjectTruth& o : f.scene.objects)
        if (o.type == "pen") pen_labels.push_back(o.label);
      if (pen_labels.empty()) continue;
      for (auto& t : truth)
        if (std::find(pen_labels.begin(), pen_labels.end(), t) == pen_labels.end()) t = 0;
      // Pens of 20 valid pixels on (a pen 1.2 m away is some 25 pixels long here).
      pens += eval::score_segmentation(truth, Pipeline().segment(f.rendering.depth, f.scene.camera).labels, valid, 20);
    }
  ASSERT_GE(pens.true_objects, 12);
  EXPECT_GE(pens.found_objects, pens.true_objects - 1) << pens.found_objects << " of " << pens.true_objects;
}

// Real Kinect tables are not flat to the millimetre: at OSD's far table edges bands of pixels lie
// 5-7 mm above the fitted plane, some lines of three above the minimum height. They are no
// ridges (their sides are as high), and these frames keep their objects and no false ones (the
// line test without the ridge condition made one false object in each).
TEST(Pipeline, RealTablesWarpedByMillimetresMakeNoThinObjects) {
  const OsdFrames osd;
  if (!osd.present()) GTEST_SKIP() << osd.dir() << " is not here";
  for (const char* name : {"learn2", "learn3", "learn7", "learn9", "learn10", "learn12", "learn14", "learn38"}) {
    const auto s = osd.score(name);
    EXPECT_EQ(s.found_objects, s.true_objects) << name;
    EXPECT_EQ(s.false_positives(), 0) << name;
  }
}

// Real Kinect frames of a kitchen (7-Scenes, hand-held, pose unknown). The dominant plane facing up
// is the floor with the table or a counter above it in some frames, and the near kitchen table in
// others, with a counter seen beyond it 0.24-0.47 m higher. A plane above the dominant one was taken
// for the table over the floor, and the counter's strip was reported with the kitchen's things on
// it instead of the table and its mugs. Below the upper plane's edge in the image the floor lies
// farther (under the table), the near table 1 m nearer (its far edge hides the counter's front).
TEST(Pipeline, ANearTableIsTheSupportNotACounterSeenBeyondIt) {
  const std::filesystem::path dir = std::filesystem::path(TABLEGRASP_SHARED_DIR) / "data/real/kitchen-7scenes";
  if (!std::filesystem::exists(dir / "camera.json")) GTEST_SKIP() << dir << " is not here";
  const Camera camera = io::read_camera_file((dir / "camera.json").string());
  ASSERT_FALSE(camera.T_base_camera.has_value());
  Pipeline pipeline;
  const auto segment = [&](const char* frame) -> const SegmentationResult& {
    return pipeline.segment(io::read_depth_png((dir / (std::string(frame) + "_depth.png")).string(), camera), camera);
  };
  for (const char* frame : {"frame_000250", "frame_000350", "frame_000450", "frame_000550", "frame_000950"}) {
    const SegmentationResult& r = segment(frame);
    ASSERT_TRUE(r.plane.found) << frame;
    EXPECT_LT(std::abs(r.plane.height_m), 0.01) << frame;  // the dominant plane: the near table
    EXPECT_GT(r.plane.num_inliers, 50000) << frame;
  }
  for (const char* frame : {"frame_000050", "frame_000150"}) {  // a table and a counter over the floor
    const SegmentationResult& r = segment(frame);
    ASSERT_TRUE(r.plane.found) << frame;
    EXPECT_GT(r.plane.height_m, 0.5) << frame;
    // The wall at the counter's back is no object (AStructureLongerThanAnyObjectIsNoObject).
    for (const perception::ObjectSegment& object : r.objects)
      EXPECT_LE(object.extent_m.head<2>().maxCoeff(), 1.0) << frame;
  }
}

// A partition 1.15 m long and 0.3 m high standing across a table, inside its hull: it
// rises no higher than objects.max_height_m and goes on nowhere beyond the support region, but it
// is longer than any object (objects.max_length_m). Kitchen frame 150 of 7-Scenes shows such a wall
// at a counter's back, 1.23 m long and 0.44 m up to the cupboards, reported as an object before.
TEST(Pipeline, AStructureLongerThanAnyObjectIsNoObject) {
  for (const int index : {3, 4}) {
    sim::Scene scene = sim::generate_scene(sim::Family::kEmptyTable, 2026, index, sim::SceneParams{});
    Eigen::AlignedBox2d table;
    for (const Vec2d& corner : scene.support.outline) table.extend(corner);
    ASSERT_GT(table.sizes().y(), 1.3) << "scene " << index;
    const Vec3d centre(table.center().x(), table.center().y(), scene.support.height_m + 0.15);
    scene.environment.push_back(
        sim::Shape::box(Pose(Eigen::Translation3d(centre)), Vec3d(0.02, 0.575, 0.15), 0));  // background
    const sim::Rendering r = sim::render(scene, sim::SensorParams{}, 2026 * 31 + std::uint64_t(index));
    Pipeline pipeline;
    const SegmentationResult& result = pipeline.segment(r.depth, scene.camera);
    ASSERT_TRUE(result.plane.found) << "scene " << index;
    EXPECT_TRUE(result.objects.empty()) << "scene " << index << ": " << result.objects.size() << " objects";
    EXPECT_TRUE(std::any_of(
        result.rejected.begin(), result.rejected.end(),
        [](const auto& structure) { return std::string(structure.reason) == "longer than objects.max_length_m"; }))
        << "scene " << index;
  }
}

// A real Kinect table bulges by some millimetres in fixed places of the image: in OSD, smooth bumps
// of 7-9 mm at 1.1-1.5 m were small false objects in six frames. A thing on a table stands up from
// it in a step; a bump's surroundings rise with it. Here a smooth bump of 9 mm (a Gaussian, 6
// pixels wide) raises a generated table's depth image; the same frames of OSD come clean.
TEST(Pipeline, ASmoothBumpOfTheTableIsNoObject) {
  const auto f = render_scene(sim::Family::kEmptyTable, 2026, 0, false, 640);
  const Camera& camera = f.scene.camera;
  const CameraIntrinsics& k = camera.intrinsics;
  const Vec3d up = camera.T_base_camera->linear().transpose() * Vec3d::UnitZ();  // in the camera frame
  std::vector<std::uint16_t> raw(f.rendering.depth.uint16_data().begin(), f.rendering.depth.uint16_data().end());
  const int W = k.width, H = k.height;
  // The bump's centre: the table pixel nearest the image centre.
  int centre = -1;
  for (int r = 0; r < W / 2 && centre < 0; ++r)
    for (int i : {(H / 2 + r) * W + W / 2, (H / 2 - r) * W + W / 2})
      if (centre < 0 && f.rendering.labels[std::size_t(i)] == 1) centre = i;
  ASSERT_GE(centre, 0);
  constexpr double kPeak_m = 0.009, kSigma_px = 6.0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double d2 = std::pow(u - centre % W, 2) + std::pow(v - centre / W, 2);
      std::uint16_t& z = raw[std::size_t(v) * W + u];
      if (z == 0 || d2 > 36 * kSigma_px * kSigma_px) continue;
      // The ray meets the table raised by dh where n . p = c + dh: its depth changes by dh / (ray . n).
      const Vec3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double dh = kPeak_m * std::exp(-d2 / (2 * kSigma_px * kSigma_px));
      z = std::uint16_t(std::lround(z + dh / ray.dot(up) / camera.depth_scale_m));
    }
  const DepthImage bumped = DepthImage::from_uint16(W, H, raw, camera.depth_scale_m);
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(bumped, camera);
  ASSERT_TRUE(r.plane.found);
  EXPECT_TRUE(r.objects.empty()) << r.objects.size() << " objects, the first " << r.objects[0].height_m << " m high";

  const OsdFrames osd;
  if (!osd.present()) GTEST_SKIP() << osd.dir() << " is not here";
  for (const char* name : {"learn11", "learn13", "learn16", "learn36", "learn43", "learn44"}) {
    const auto s = osd.score(name);
    EXPECT_EQ(s.found_objects, s.true_objects) << name;
    EXPECT_EQ(s.false_positives(), 0) << name;
  }
}

// A far table (family "far_table", 2.3-3 m) seen over an object's top: its disparity steps lift
// rows of table pixels by 4-7 mm, and the 3 x 3 mean of those just behind an object took the
// object's height too. A pixel's mean now leaves out the neighbours in front of it (nearer by more
// than the cluster tolerance); each of these frames had one false object of such pixels, with the
// pose known or estimated.
TEST(Pipeline, TablePixelsBehindAnObjectBorrowNoHeight) {
  for (int index : {0, 8, 25, 30}) {
    const auto f = render_scene(sim::Family::kFarTable, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    const eval::SegmentationScore known =
        eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
    EXPECT_EQ(known.found_objects, known.true_objects) << "scene " << index;
    EXPECT_EQ(known.false_positives(), 0) << "scene " << index;
    Camera unknown = f.scene.camera;
    unknown.T_base_camera.reset();
    const eval::SegmentationScore estimated =
        eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, unknown).labels, valid);
    EXPECT_EQ(estimated.false_positives(), 0) << "scene " << index << ", pose estimated";
  }
}

// A far table at 160 x 120 (scene 6) shows 44 horizontal pixels: too few for the 60 that
// support_plane.min_inliers asks at 640 x 480, but 16 times as many as those, for its size.
TEST(Pipeline, FarTableAtALowResolutionHasItsPlane) {
  const auto f = render_scene(sim::Family::kFarTable, 2026, 6, false, 160);
  const auto [truth, valid] = truth_and_valid(f);
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
  ASSERT_TRUE(r.plane.found) << r.plane.reason;
  EXPECT_NEAR(r.plane.height_m, f.scene.support.height_m, 0.01);
  const eval::SegmentationScore s = eval::score_segmentation(truth, r.labels, valid);
  EXPECT_EQ(s.found_objects, s.true_objects);
  EXPECT_GE(s.true_objects, 1);
}

// Bowls 1.7-2.3 m away at 160 x 120 (held-out scenes: `synth --seed 99 --size 160x120`, against_wall
// 0 and far_table 11): a pixel spans 1.3-1.8 cm there, and the rim's sides, seen edge-on, are lost,
// so the near wall's and the far inner wall's rims end 4.7-6.8 cm apart, beyond three quarters of
// the ring's radius. Within six pixel footprints they are one object; three bowls were two each.
TEST(Pipeline, BowlsFarAwayAtALowResolutionAreOneObjectEach) {
  for (const auto& [family, index] : {std::pair{sim::Family::kAgainstWall, 0}, std::pair{sim::Family::kFarTable, 11}}) {
    sim::SceneParams params;
    params.image_width_px = 160;
    params.image_height_px = 120;
    expect_every_object_found(render_as_synth(family, 99, index, params), index);
  }
}

// Two boxes of one height side by side look to merge_container_pieces like a bowl's two walls
// when their tops (all in the "rim") surround the joint centre. A top's points lie near that
// centre too (3.7-4.5 % of the rim here), a bowl's pieces' hardly (none, or 1.9 % on OSD). These
// crowded frames lost a box to such a merge with 5 % allowed (scenes 6 and 9 as rendered here,
// 5 and 9 read from their 16-bit PNGs, and 6 again when the mean height gave its boxes' edges).
TEST(Pipeline, BoxesOfOneHeightAreNoBowl) {
  for (int index : {5, 6, 9}) {
    const auto f = render_scene(sim::Family::kCrowded, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    const eval::SegmentationScore s =
        eval::score_segmentation(truth, Pipeline().segment(f.rendering.depth, f.scene.camera).labels, valid);
    EXPECT_EQ(s.found_objects, s.true_objects) << "scene " << index;
  }
}

// Objects standing where the table around them is hidden (family "crowded": behind a large box,
// at the table's far edge): the table is seen only in strips between the objects, whose normals'
// windows all reach an object's edge. Those strips shape the hull too (inliers without a normal
// behind a thing nearer), so the objects standing there are inside it. Each scene here lost one or
// two objects to the hull when only horizontal inliers shaped it.
TEST(Pipeline, ObjectsWhereTheTableAroundThemIsHiddenAreFound) {
  eval::SegmentationScore total;
  for (int index : {10, 11, 14, 20, 22, 26, 27, 29}) {
    const auto f = render_scene(sim::Family::kCrowded, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    const eval::SegmentationScore s =
        eval::score_segmentation(truth, Pipeline().segment(f.rendering.depth, f.scene.camera).labels, valid);
    total += s;
  }
  EXPECT_GE(total.found_objects, total.true_objects - 1);
  EXPECT_GE(double(total.found_objects) / total.predicted_objects, 0.98);
}

// A crowded table (family "crowded") with the camera pose unknown: the support found is the table
// under the objects, not the floor (with the old rule, the largest plane unless the one above the
// floor held 20 % of its points, scene 29 took the floor here, and scenes 2 and 36 too in the CLI's
// renderings), nor a large box's top; and the objects come out as with the pose known.
TEST(Pipeline, CrowdedTableIsTheSupportWithThePoseUnknown) {
  eval::SegmentationScore known, estimated;
  for (int index : {0, 1, 2, 3, 4, 29, 36}) {
    const auto f = render_scene(sim::Family::kCrowded, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    known += eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
    Camera unknown = f.scene.camera;
    unknown.T_base_camera.reset();
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, unknown);
    estimated += eval::score_segmentation(truth, r.labels, valid);
    ASSERT_TRUE(r.pose_estimated && r.plane.found) << "scene " << index;
    // The plane in the camera frame: the camera's height above it and its normal, against the truth.
    const Pose& T_true = *f.scene.camera.T_base_camera;
    const double true_height = T_true.translation().z() - f.scene.support.height_m;
    const double height = r.plane.plane.signed_distance(Vec3d(r.T_base_camera.translation()));
    EXPECT_NEAR(height, true_height, 0.01) << "scene " << index;
    const Vec3d normal = r.T_base_camera.linear().transpose() * r.plane.plane.normal;
    EXPECT_GT(normal.dot(T_true.linear().transpose() * Vec3d::UnitZ()), std::cos(deg_to_rad(1.0))) << "scene " << index;
  }
  ASSERT_GT(known.true_objects, 60);
  EXPECT_GE(estimated.found_objects, known.found_objects - 2);
  EXPECT_GE(double(estimated.found_objects) / estimated.true_objects, 0.88);
}

// A camera looking 60 degrees down (the generator's steepest; crowded scene 36 with the sensor
// noise `tablegrasp synth` gives it): the table's normals lie 60 degrees from the image's up, and
// with max_up_angle_deg at 60 an oblique plane through boxes' tops was taken for the dominant one,
// and no object was found. 70 degrees leave room for the camera's roll; the objects come out as
// with the pose known.
TEST(Pipeline, CameraLookingSteeplyDownFindsTheTableWithThePoseUnknown) {
  test::RenderedScene f;
  f.scene = sim::generate_scene(sim::Family::kCrowded, 2026, 36, sim::SceneParams{});
  f.rendering = sim::render(f.scene, sim::SensorParams{}, 2026 * 7919 + 36);  // as cmd_synth.cpp
  const auto [truth, valid] = truth_and_valid(f);
  const DepthImage& depth = f.rendering.depth;
  Pipeline pipeline;
  const eval::SegmentationScore known =
      eval::score_segmentation(truth, pipeline.segment(depth, f.scene.camera).labels, valid);
  Camera unknown = f.scene.camera;
  unknown.T_base_camera.reset();
  const SegmentationResult& r = pipeline.segment(depth, unknown);
  ASSERT_TRUE(r.pose_estimated && r.plane.found);
  const Vec3d normal = r.T_base_camera.linear().transpose() * r.plane.plane.normal;
  EXPECT_GT(normal.dot(f.scene.camera.T_base_camera->linear().transpose() * Vec3d::UnitZ()), std::cos(deg_to_rad(1.0)));
  const eval::SegmentationScore estimated = eval::score_segmentation(truth, r.labels, valid);
  ASSERT_GT(known.true_objects, 10);
  EXPECT_EQ(estimated.found_objects, known.found_objects);
}

// A cup's handle seen beside the body across the sensor's shadow, centimetres behind its silhouette
// (family "single", scene 33, rendered as `tablegrasp synth` does): too far from the body's points
// for the fragment merge's distance, it came out as an object of its own. It floats above the
// table within the cup's height, so it is a part of the cup.
TEST(Pipeline, CupHandleAcrossTheShadowStaysWithTheCup) {
  test::RenderedScene f;
  f.scene = sim::generate_scene(sim::Family::kSingle, 2026, 33, sim::SceneParams{});
  f.rendering = sim::render(f.scene, sim::SensorParams{}, 2026 * 7919 + 33);  // as cmd_synth.cpp
  const auto [truth, valid] = truth_and_valid(f);
  Pipeline pipeline;  // the result lives in it
  const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
  const eval::SegmentationScore s = eval::score_segmentation(truth, r.labels, valid);
  ASSERT_EQ(s.true_objects, 1);
  EXPECT_EQ(s.found_objects, 1);
  EXPECT_EQ(r.objects.size(), 1u);
}

// Two support surfaces: a table and a side table beside it at another height (family
// "side_table"), a desk and a shelf board on the wall above its back ("wall_shelf"). With
// support_plane.max_surfaces 2 both are surfaces, each object stands on the one under it, and
// nearly all are found (no board or wall as an object); with one surface (the article's), those on
// the side table are lost and the board comes out as an object of the desk.
void expect_two_surfaces(sim::Family family, int min_on_second, double min_gain) {
  PipelineParams two;
  two.support_plane.max_surfaces = 2;
  eval::SegmentationScore one_surface, two_surfaces;
  int on_second = 0;
  for (int index = 0; index < 8; ++index) {
    const auto f = render_scene(family, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    one_surface += eval::score_segmentation(truth, Pipeline().segment(f.rendering.depth, f.scene.camera).labels, valid);
    Pipeline pipeline(two);
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    two_surfaces += eval::score_segmentation(truth, r.labels, valid);
    ASSERT_EQ(r.planes.size(), 2u) << "scene " << index;
    // The surfaces' heights are the true ones; planes[0] is the primary.
    const auto surface_at = [&](double height) {
      for (std::size_t k = 0; k < r.planes.size(); ++k)
        if (std::abs(r.planes[k].height_m - height) < 0.01) return int(k);
      return -1;
    };
    const int first = surface_at(f.scene.support.height_m), second = surface_at(f.scene.more_supports.at(0).height_m);
    ASSERT_GE(first, 0) << "scene " << index;
    ASSERT_GE(second, 0) << "scene " << index;
    EXPECT_EQ(r.plane.height_m, r.planes[0].height_m);
    // Each true object's largest predicted segment stands on the surface under the object.
    for (const sim::ObjectTruth& o : f.scene.objects) {
      std::map<int, int> votes;
      for (std::size_t i = 0; i < truth.size(); ++i)
        if (truth[i] == o.label && valid[i] && r.labels[i]) ++votes[r.labels[i]];
      if (votes.empty()) continue;
      const int id =
          std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
      on_second += o.surface == 1;
      EXPECT_EQ(r.surface_of(id), o.surface == 1 ? second : first) << "scene " << index << " " << o.type;
    }
    // A grasp frame per surface: that surface's plane and its objects only.
    for (int k = 0; k < 2; ++k) {
      const grasping::Frame frame = pipeline.grasp_frame(k);
      EXPECT_EQ(frame.plane.height_m, r.planes[std::size_t(k)].height_m);
      for (const perception::ObjectSegment& object : frame.objects) EXPECT_EQ(object.surface, k);
    }
    EXPECT_THROW(pipeline.grasp_frame(2), InvalidArgument);
  }
  ASSERT_GT(two_surfaces.true_objects, 25);
  EXPECT_GE(on_second, min_on_second);
  EXPECT_GE(double(two_surfaces.found_objects) / two_surfaces.true_objects, 0.97);
  EXPECT_GE(double(two_surfaces.found_objects) / two_surfaces.predicted_objects, 0.95);
  const auto f_measure = [](const eval::SegmentationScore& s) {
    return 2.0 * s.found_objects / (s.true_objects + s.predicted_objects);
  };
  EXPECT_GE(f_measure(two_surfaces), f_measure(one_surface) + min_gain);
}

TEST(Pipeline, SideTableIsASecondSurface) { expect_two_surfaces(sim::Family::kSideTable, 8, 0.2); }

// One pipeline on a stream: after a frame with two surfaces, a frame with one has every object on
// surface 0 (the objects' buffers go round between the surfaces).
TEST(Pipeline, SurfacesOfAStreamOfFrames) {
  PipelineParams two;
  two.support_plane.max_surfaces = 2;
  Pipeline pipeline(two);
  const auto side = render_scene(sim::Family::kSideTable, 2026, 0, false, 640);
  const auto table = render_scene(sim::Family::kTabletop, 2026, 1, false, 640);
  for (int round = 0; round < 2; ++round) {
    const SegmentationResult& r = pipeline.segment(side.rendering.depth, side.scene.camera);
    ASSERT_EQ(r.planes.size(), 2u);
    EXPECT_TRUE(std::any_of(r.objects.begin(), r.objects.end(), [](const auto& o) { return o.surface == 1; }));
    for (std::size_t i = 0; i < r.objects.size(); ++i) EXPECT_EQ(r.objects[i].id, int(i) + 1);
    const SegmentationResult& s = pipeline.segment(table.rendering.depth, table.scene.camera);
    ASSERT_EQ(s.planes.size(), 1u);
    ASSERT_FALSE(s.objects.empty());
    for (const auto& o : s.objects) EXPECT_EQ(o.surface, 0);
  }
}

TEST(Pipeline, WallShelfIsASecondSurface) { expect_two_surfaces(sim::Family::kWallShelf, 6, 0.05); }

// A desk against a wall with objects of one height on it: their tops and the wall between them
// (the wall stands on their plane, and its band at that height lies in it) are one region wider
// than any object's top. No second surface: by their horizontal points alone the tops are small.
TEST(Pipeline, ObjectTopsBesideAWallAreNoSecondSurface) {
  PipelineParams two;
  two.support_plane.max_surfaces = 2;
  Pipeline pipeline(two);
  int surfaces = 0;
  for (int index = 0; index < 8; ++index) {  // scene 1 had a second surface before
    const auto f = render_scene(sim::Family::kAgainstWall, 2026, index, false, 640);
    surfaces += int(pipeline.segment(f.rendering.depth, f.scene.camera).planes.size());
  }
  EXPECT_EQ(surfaces, 8);
}

// A crowded table is seen in pieces between its objects (a strip behind a row of boxes): the
// pieces are one support surface, and the objects standing on the far ones are found. With the
// largest piece alone as the support (before), these scenes gave 53 of 70 objects, now 64.
TEST(Pipeline, CrowdedTableSeenInPiecesIsOneSurface) {
  eval::SegmentationScore total;
  for (int index : {2, 15, 17, 23, 29}) {
    const auto f = render_scene(sim::Family::kCrowded, 2026, index, false, 640);
    const auto [truth, valid] = truth_and_valid(f);
    Pipeline pipeline;
    total += eval::score_segmentation(truth, pipeline.segment(f.rendering.depth, f.scene.camera).labels, valid);
  }
  ASSERT_EQ(total.true_objects, 70);
  EXPECT_GE(total.found_objects, 61);
  EXPECT_GE(double(total.found_objects) / total.predicted_objects, 0.97);
}

// No table, the pose unknown: the floor is the support, seen up to 3 m away, where the depth noise
// (1 cm at 2.5 m) makes blobs 1-3 cm high. They are no objects once the least height grows with
// the noise (objects.min_height_noise_sigmas); without that, these scenes give some twenty.
TEST(Pipeline, FloorNoiseFarAwayIsNoObjectWithThePoseUnknown) {
  PipelineParams fixed_height;
  fixed_height.objects.min_height_noise_sigmas = 0;
  int objects = 0, objects_fixed_height = 0;
  Pipeline pipeline, pipeline_fixed_height(fixed_height);
  for (int index = 0; index < 12; ++index) {
    const auto f = render_scene(sim::Family::kNoTable, 2026, index, false, 640);
    Camera unknown = f.scene.camera;
    unknown.T_base_camera.reset();
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, unknown);
    ASSERT_TRUE(r.pose_estimated && r.plane.found) << "scene " << index;
    objects += int(r.objects.size());
    objects_fixed_height += int(pipeline_fixed_height.segment(f.rendering.depth, unknown).objects.size());
  }
  EXPECT_LE(objects, 1);
  EXPECT_GE(objects_fixed_height, 5);
}

// No table, the pose unknown, a wall 2.8 m away beyond the floor. Normals on every third pixel
// (normals.stride_px 3) reach the floor's hull into the wall's foot, where the depth noise (1.2 cm
// there) scatters the wall's lowest points by centimetres across the hull's edge: those inside it,
// off the wall's footprint by a cell or more, came out as 30 slivers of 8-24 points. A part lying
// within the noise's reach of the footprint is the wall's.
TEST(Pipeline, AFarWallsFootScatteredByNoiseIsNoObjects) {
  sim::Scene scene = sim::generate_scene(sim::Family::kNoTable, 2026, 37, sim::SceneParams{});
  // As `synth --family no_table --seed 2026` renders its 38th scene.
  const sim::Rendering rendering = sim::render(scene, sim::SensorParams{}, 2026 * 7919 + 37);
  Camera unknown = scene.camera;
  unknown.T_base_camera.reset();
  PipelineParams params;
  params.normals.stride_px = 3;
  Pipeline pipeline(params);
  const SegmentationResult& r = pipeline.segment(rendering.depth, unknown);
  ASSERT_TRUE(r.pose_estimated && r.plane.found);
  EXPECT_LE(r.objects.size(), 1u);
  ASSERT_FALSE(r.rejected.empty());
  EXPECT_GT(r.rejected.front().num_points, 10000);
}

// A narrow view of a crowded table: a large flat box's top fills more of the image than the table
// around it, so it is the dominant plane. With the pose unknown the table under it is still the
// support (the box's top is no larger than an object's and stands on it) and the box is an object.
TEST(Pipeline, LargeBoxTopIsNoSupportWithThePoseUnknown) {
  sim::SceneParams params;
  params.robot_at_table = true;
  int tested = 0;
  for (int index = 0; index < 6; ++index) {
    sim::Scene scene = sim::generate_scene(sim::Family::kEmptyTable, 2026, index, params);
    // The box where the optical axis meets the table, turned with the camera.
    const Pose& T = *scene.camera.T_base_camera;
    const Vec3d eye = T.translation(), axis = T.linear().col(2);
    const Vec3d at = eye + axis * ((scene.support.height_m - eye.z()) / axis.z());
    sim::ObjectTruth box;
    box.type = "box";
    box.dimensions_m = Vec3d(0.3, 0.4, 0.1);
    box.pose = planar_pose(at.x(), at.y(), scene.support.height_m, std::atan2(axis.y(), axis.x()));
    Pose centre = box.pose;
    centre.translation().z() += 0.05;
    box.parts.push_back(sim::Shape::box(centre, box.dimensions_m / 2, box.label));
    scene.objects.push_back(box);
    sim::Rendering rendering = sim::render(scene, sim::SensorParams{}, 7 + index);
    // Only the box and a band of the table around it have depth.
    const int W = rendering.depth.width(), H = rendering.depth.height();
    Eigen::AlignedBox2i box_pixels;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (rendering.labels[std::size_t(v) * W + u] == box.label) box_pixels.extend(Eigen::Vector2i(u, v));
    ASSERT_FALSE(box_pixels.isEmpty());
    const Eigen::Vector2i band = (box_pixels.sizes().cast<double>() * 0.1).cast<int>();
    std::vector<std::uint16_t> raw(rendering.depth.uint16_data().begin(), rendering.depth.uint16_data().end());
    std::vector<std::uint32_t> truth(raw.size(), 0);
    std::vector<std::uint8_t> valid(raw.size(), 0);
    int box_count = 0, table_count = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t i = std::size_t(v) * W + u;
        const bool kept = u >= box_pixels.min().x() - band.x() && u <= box_pixels.max().x() + band.x() &&
                          v >= box_pixels.min().y() - band.y() && v <= box_pixels.max().y() + band.y();
        if (!kept) raw[i] = 0;
        valid[i] = raw[i] != 0;
        truth[i] = valid[i] && rendering.labels[i] == box.label ? box.label : 0;
        box_count += truth[i] != 0;
        table_count += valid[i] && rendering.labels[i] == sim::kLabelSupport;
      }
    if (box_count < table_count) continue;  // the table shows more: no test of this rule
    ++tested;
    const DepthImage depth = DepthImage::from_uint16(W, H, raw, rendering.depth.depth_scale_m());
    Camera unknown = scene.camera;
    unknown.T_base_camera.reset();
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(depth, unknown);
    ASSERT_TRUE(r.pose_estimated && r.plane.found) << "scene " << index;
    const double true_height = eye.z() - scene.support.height_m;
    EXPECT_NEAR(r.plane.plane.signed_distance(Vec3d(r.T_base_camera.translation())), true_height, 0.01)
        << "scene " << index;
    const eval::SegmentationScore score = eval::score_segmentation(truth, r.labels, valid);
    EXPECT_EQ(score.found_objects, 1) << "scene " << index;
    EXPECT_EQ(score.predicted_objects, 1) << "scene " << index;
  }
  EXPECT_GE(tested, 3);
}

}  // namespace
}  // namespace tablegrasp
