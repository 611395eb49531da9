// CLEAR-MOT scoring, and segmentation plus tracking over generated sequences scored with it.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "tablegrasp/eval/mot_score.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/sim/sequence.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::tracking {
namespace {

TEST(MotScore, CountsMissesFalsePositivesAndSwitches) {
  eval::MotAccumulator mot(0.1);
  mot.add_frame({{1, Vec3d(0, 0, 0)}, {2, Vec3d(1, 0, 0)}}, {{10, Vec3d(0.01, 0, 0)}, {11, Vec3d(1, 0.02, 0)}});
  mot.add_frame({{1, Vec3d(0, 0, 0)}, {2, Vec3d(1, 0, 0)}},
                {{10, Vec3d(0.0, 0, 0)}, {12, Vec3d(1, 0, 0)}});   // 2: switch
  mot.add_frame({{1, Vec3d(0, 0, 0)}}, {{10, Vec3d(0.5, 0, 0)}});  // miss + false positive
  const auto& s = mot.score();
  EXPECT_EQ(s.truth_count, 5);
  EXPECT_EQ(s.matches, 4);
  EXPECT_EQ(s.misses, 1);
  EXPECT_EQ(s.false_positives, 1);
  EXPECT_EQ(s.id_switches, 1);
  EXPECT_EQ(mot.id_switches_of(2), 1);
  EXPECT_NEAR(s.mota(), 1.0 - 3.0 / 5.0, 1e-12);
  EXPECT_NEAR(s.motp_m(), (0.01 + 0.02) / 4, 1e-12);
  // A track on an object barely in view (don't care) is neither a match nor a false positive; a
  // track elsewhere still is one.
  mot.add_frame({{1, Vec3d(0, 0, 0)}}, {{10, Vec3d(0, 0, 0)}, {13, Vec3d(2, 0, 0)}}, {Vec3d(2.05, 0, 0)});
  mot.add_frame({{1, Vec3d(0, 0, 0)}}, {{10, Vec3d(0, 0, 0)}, {13, Vec3d(3, 0, 0)}}, {Vec3d(2.05, 0, 0)});
  EXPECT_EQ(s.matches, 6);
  EXPECT_EQ(s.false_positives, 2);
}

// Segmentation and tracking on short generated sequences (the robot drives and turns, odometry
// drifts, a box hides one object for 30 frames, one object is moved, one frame is blank): objects
// that stand still keep their ids.
TEST(Tracker, GeneratedSequencesEndToEnd) {
  sim::SceneParams scene;
  scene.image_width_px = 320;
  scene.image_height_px = 240;
  sim::SequenceParams sequence;
  sequence.frames = 40;
  eval::MotScore total;
  int static_switches = 0, hidden_frames = 0;
  for (std::uint64_t seed : {11, 12, 13}) {
    std::vector<sim::SequenceFrame> frames = sim::generate_sequence(seed, scene, sequence);
    Pipeline pipeline;
    Tracker tracker;
    eval::MotAccumulator mot(0.1);
    std::set<int> moved;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      sim::SequenceFrame& f = frames[k];
      sim::Rendering r = sim::render(f.scene, sim::SensorParams{}, seed + k);
      if (f.blank)
        r.depth = DepthImage::from_uint16(r.depth.width(), r.depth.height(),
                                          std::vector<std::uint16_t>(r.depth.size(), 0), 0.001);
      const SegmentationResult& s = pipeline.segment(r.depth, f.scene.camera);
      const std::vector<Detection> detections = detections_of(s.objects);
      const auto& tracks = tracker.update(detections, k ? std::optional<Pose>(f.odometry_T_prev_curr) : std::nullopt,
                                          sequence.frame_period_s, &f.scene.camera);
      if (f.moved_label >= 0) moved.insert(f.moved_label);
      hidden_frames += f.hidden_label >= 0;
      const eval::MotTruth truth = f.blank ? eval::MotTruth{} : eval::mot_truth_of(f.scene);  // as `track` scores
      std::map<int, Vec3d> reported;
      for (const auto& t : tracks)
        if (t.status == TrackStatus::kConfirmed) reported[t.id] = t.position;
      mot.add_frame(truth.positions, reported, truth.dont_care);
    }
    total += mot.score();
    for (int label = 0; label < 40; ++label)
      if (!moved.count(label)) static_switches += mot.id_switches_of(label);
  }
  ASSERT_GT(total.truth_count, 200);
  EXPECT_GE(hidden_frames, 60);  // at least two of the three sequences hide an object
  EXPECT_GE(total.mota(), 0.85);
  EXPECT_EQ(static_switches, 0);
  EXPECT_LT(total.motp_m(), 0.015);
}

// Crowded sequence 7 of `synth --sequence --family crowded --seed 2026`: as the robot turns, a
// box (object 5) that stood out of view for 20 frames comes back into the image where a narrow
// filter box (object 10) leaves it. The first cut sliver of the box lay 8 cm from the box's
// track and 12 cm from the filter box's. The box's track had grown a 36 cm uncertainty while out
// of view (its velocity's uncertainty, though it stood still) and paid a cost for every frame
// unseen, so the filter box's track took the sliver, and the box's track took the filter box
// when it came back: two switches of objects nobody moved. A track out of view stands still
// with the odometry's uncertainty only, and out of view is no cost.
// In frame 16 of the same sequence a board is put down in front of a large flat box (object 2),
// both cut by the image border. The board's visible part, 31 cm high, took the box's track (8 cm
// high), and the box, back in view at frame 46, took a new one. A part of an object is no taller
// than the object.
TEST(Tracker, ObjectsComingBackIntoViewOrHiddenKeepTheirTracks) {
  const std::uint64_t seed = 2026 * 1000003ull + 7;
  std::vector<sim::SequenceFrame> frames =
      sim::generate_sequence(seed, sim::SceneParams{}, sim::SequenceParams{}, sim::Family::kCrowded);
  Pipeline pipeline;
  Tracker tracker;
  eval::MotAccumulator mot(0.1);
  std::optional<Pose> odometry_since;  // as `track` runs it: a blank frame is skipped, its motion kept
  double previous_time = 0;
  for (std::size_t k = 0; k < 60; ++k) {
    sim::SequenceFrame& f = frames[k];
    ASSERT_TRUE(f.moved_label != 5 && f.moved_label != 10) << "frame " << k;  // nobody moves them
    if (k) odometry_since = odometry_since ? *odometry_since * f.odometry_T_prev_curr : f.odometry_T_prev_curr;
    if (f.blank) continue;
    const sim::Rendering r = sim::render(f.scene, sim::SensorParams{}, seed * 7919 + k);
    const auto& tracks = tracker.update(detections_of(pipeline.segment(r.depth, f.scene.camera).objects),
                                        odometry_since, k ? f.time_s - previous_time : NAN, &f.scene.camera);
    odometry_since.reset();
    previous_time = f.time_s;
    std::map<int, Vec3d> reported;
    for (const auto& t : tracks)
      if (t.status == TrackStatus::kConfirmed) reported[t.id] = t.position;
    const eval::MotTruth truth = eval::mot_truth_of(f.scene);
    mot.add_frame(truth.positions, reported, truth.dont_care);
  }
  ASSERT_GT(mot.score().matches, 350);
  EXPECT_EQ(mot.id_switches_of(5), 0);
  EXPECT_EQ(mot.id_switches_of(10), 0);
  EXPECT_EQ(mot.id_switches_of(2), 0);
}

}  // namespace
}  // namespace tablegrasp::tracking
