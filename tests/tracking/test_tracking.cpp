#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/sim/sequence.hpp"
#include "tablegrasp/tracking/hungarian.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::tracking {
namespace {

Pose planar(double x, double y, double yaw) { return planar_pose(x, y, 0.0, yaw); }

double brute_force_best(const std::vector<double>& cost, int rows, int cols, double forbidden) {
  // Every injective map of rows to columns or "none"; the best total of allowed pairs, with each
  // unassigned row paying a penalty larger than any pair so that more pairs always win.
  double best = 1e300;
  std::vector<int> pick(rows, -1);
  const double penalty = 1e6;
  std::function<void(int, double, std::vector<char>&)> go = [&](int r, double total, std::vector<char>& used) {
    if (r == rows) {
      best = std::min(best, total);
      return;
    }
    go(r + 1, total + penalty, used);
    for (int c = 0; c < cols; ++c) {
      const double v = cost[r * cols + c];
      if (used[c] || v >= forbidden) continue;
      used[c] = 1;
      go(r + 1, total + v, used);
      used[c] = 0;
    }
  };
  std::vector<char> used(cols, 0);
  go(0, 0.0, used);
  return best;
}

TEST(Hungarian, MatchesBruteForceOnSmallProblems) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(0.0, 10.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + int(rng() % 5), cols = 1 + int(rng() % 5);
    const double forbidden = 1e9;
    std::vector<double> cost(rows * cols);
    for (double& c : cost) c = (rng() % 5 == 0) ? forbidden : value(rng);
    const std::vector<int> a = solve_assignment(cost, rows, cols, forbidden);
    double total = 0;
    std::vector<char> used(cols, 0);
    for (int r = 0; r < rows; ++r) {
      if (a[r] < 0) {
        total += 1e6;
        continue;
      }
      ASSERT_FALSE(used[a[r]]) << "a column used twice";
      used[a[r]] = 1;
      ASSERT_LT(cost[r * cols + a[r]], forbidden);
      total += cost[r * cols + a[r]];
    }
    EXPECT_NEAR(total, brute_force_best(cost, rows, cols, forbidden), 1e-6) << "trial " << trial;
  }
  EXPECT_TRUE(solve_assignment({}, 0, 3, 1).empty());
  EXPECT_THROW(solve_assignment({1, 2}, 2, 2, 10), InvalidArgument);
}

TEST(Tracker, StaticObjectSeenFromAMovingRobotStaysPutInTheWorld) {
  Tracker tracker;
  const Vec3d world_object(1.2, 0.1, 0.8);
  Pose T_world_base = Pose::Identity();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.004);
  int id = -1;
  for (int k = 0; k < 60; ++k) {
    const Pose step = planar(0.01, 0.005, 0.01);
    if (k > 0) T_world_base = T_world_base * step;
    const Vec3d seen = T_world_base.inverse() * world_object + Vec3d(noise(rng), noise(rng), noise(rng));
    const auto& tracks =
        tracker.update({{seen, Vec3d(0.08, 0.08, 0.1)}}, k > 0 ? std::optional<Pose>(step) : std::nullopt, 0.1);
    ASSERT_EQ(tracks.size(), 1u);
    if (k >= 2) {
      EXPECT_EQ(tracks[0].status, TrackStatus::kConfirmed);  // confirmed from the first hit by default
      if (id < 0) id = tracks[0].id;
      EXPECT_EQ(tracks[0].id, id);
      EXPECT_LT((T_world_base * tracks[0].position - world_object).norm(), 0.012) << k;
    }
  }
}

// Odometry with half a degree and 5 mm of noise per frame: with the static objects as landmarks
// the tracks stay on them; without, they wander with the odometry's errors. One object moved by
// hand on the way spoils nothing.
TEST(Tracker, StaticObjectsCorrectTheOdometry) {
  const std::vector<Vec3d> world = {{1.0, 0.3, 0.8}, {1.2, -0.2, 0.8}, {0.9, -0.4, 0.8}, {1.4, 0.1, 0.8}};
  const auto run = [&](bool correct) {
    TrackerParams p;
    p.correct_odometry = correct;
    Tracker tracker(p);
    std::vector<Vec3d> objects = world;
    Pose T_world_base = Pose::Identity();
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.003), unit(0.0, 1.0);
    double worst = 0;
    for (int k = 0; k < 60; ++k) {
      const Pose step = planar(0.01, 0.0, 0.02);
      const Pose measured = planar(0.01 + 0.005 * unit(rng), 0.005 * unit(rng), 0.02 + deg_to_rad(0.5) * unit(rng));
      if (k > 0) T_world_base = T_world_base * step;
      if (k == 30) objects[3] += Vec3d(0.0, 0.12, 0.0);
      std::vector<Detection> detections;
      for (const Vec3d& o : objects)
        detections.push_back(
            {T_world_base.inverse() * o + Vec3d(noise(rng), noise(rng), noise(rng)), Vec3d(0.08, 0.08, 0.1)});
      const auto& tracks = tracker.update(detections, k > 0 ? std::optional<Pose>(measured) : std::nullopt, 0.1);
      if (k < 40) continue;
      for (int i = 0; i < 3; ++i) {  // the ones nobody moved
        double nearest = 1e9;
        for (const Track& t : tracks)
          if (t.id <= 3) nearest = std::min(nearest, (T_world_base * t.position - world[i]).norm());
        worst = std::max(worst, nearest);
      }
    }
    return worst;
  };
  const double corrected = run(true), uncorrected = run(false);
  EXPECT_LT(corrected, 0.01) << corrected << " " << uncorrected;
  EXPECT_GT(uncorrected, 1.5 * corrected) << corrected << " " << uncorrected;
}

TEST(Tracker, PureOdometryTurnKeepsTracksWhereTheyShouldBe) {
  Tracker tracker;
  const Vec3d object(1.0, 0.0, 0.7);
  for (int k = 0; k < 3; ++k) tracker.update({{object, Vec3d(0.1, 0.1, 0.1)}}, std::nullopt, 0.1);
  Pose total = Pose::Identity();
  for (int k = 0; k < 8; ++k) {  // turn left 8 x 5 degrees, nothing detected
    const Pose step = planar(0, 0, deg_to_rad(5));
    total = total * step;
    tracker.update({}, step, 0.1);
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& t = tracker.tracks()[0];
  EXPECT_EQ(t.status, TrackStatus::kCoasting);
  EXPECT_LT((t.position - total.inverse() * object).norm(), 0.01);
}

TEST(Tracker, GatingRejectsAFarDetection) {
  TrackerParams p;
  p.confirm_hits = 2;
  Tracker tracker(p);
  for (int k = 0; k < 4; ++k) tracker.update({{Vec3d(1, 0, 0.7), Vec3d(0.1, 0.1, 0.1)}}, std::nullopt, 0.1);
  const int id = tracker.tracks()[0].id;
  const auto& tracks = tracker.update({{Vec3d(1.5, 0.3, 0.7), Vec3d(0.1, 0.1, 0.1)}}, std::nullopt, 0.1);
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].id, id);
  EXPECT_EQ(tracks[0].detection, -1);
  EXPECT_EQ(tracks[0].status, TrackStatus::kCoasting);
  EXPECT_EQ(tracks[1].status, TrackStatus::kTentative);
  EXPECT_NE(tracks[1].id, id);
}

TEST(Tracker, LifecycleConfirmCoastDrop) {
  TrackerParams p;
  p.confirm_hits = 3;
  p.max_misses = 2;
  Tracker tracker(p);
  const Detection d{Vec3d(1, 0, 0.7), Vec3d(0.1, 0.1, 0.1)};
  EXPECT_EQ(tracker.update({d}, std::nullopt, 0.1)[0].status, TrackStatus::kTentative);
  EXPECT_EQ(tracker.update({d}, std::nullopt, 0.1)[0].status, TrackStatus::kTentative);
  EXPECT_EQ(tracker.update({d}, std::nullopt, 0.1)[0].status, TrackStatus::kConfirmed);
  EXPECT_EQ(tracker.update({}, std::nullopt, 0.1)[0].status, TrackStatus::kCoasting);
  EXPECT_EQ(tracker.update({d}, std::nullopt, 0.1)[0].status, TrackStatus::kConfirmed);
  tracker.update({}, std::nullopt, 0.1);
  tracker.update({}, std::nullopt, 0.1);
  EXPECT_EQ(tracker.update({}, std::nullopt, 0.1).size(), 0u);  // third miss: dropped
  // A tentative track that is missed once is dropped (elsewhere: not the remembered object).
  const Detection elsewhere{Vec3d(1, 0.5, 0.7), Vec3d(0.1, 0.1, 0.1)};
  EXPECT_EQ(tracker.update({elsewhere}, std::nullopt, 0.1)[0].status, TrackStatus::kTentative);
  EXPECT_EQ(tracker.update({}, std::nullopt, 0.1).size(), 0u);
}

// A static object hidden behind another for 30 frames while the robot moves (longer than it
// coasts) keeps its identity when it is seen again where it stood, even in part at first; an
// object of another size there, or one seen after the memory ran out, is a new one.
TEST(Tracker, HiddenStaticObjectKeepsItsIdentity) {
  TrackerParams p;
  p.memory_frames = 100;
  const Detection hidden{Vec3d(1.2, 0.1, 0.8), Vec3d(0.08, 0.06, 0.1), 0.4};
  const Detection in_front{Vec3d(0.9, 0.1, 0.85), Vec3d(0.2, 0.05, 0.2)};
  const Pose step = planar(0.005, 0.002, deg_to_rad(0.3));  // the robot's motion per frame
  // Runs 5 frames seeing both, `frames_hidden` seeing only the front one, then one seeing `seen`
  // (positions in the first frame's base); returns the id of the track `seen` updated.
  const auto reappearing_id = [&](const TrackerParams& params, int frames_hidden, const Detection& seen,
                                  int* hidden_id) {
    Tracker tracker(params);
    Pose T_world_base = Pose::Identity();
    const auto in_base = [&](Detection d) {
      d.position = T_world_base.inverse() * d.position;
      d.yaw_rad -= std::atan2(T_world_base.linear()(1, 0), T_world_base.linear()(0, 0));
      return d;
    };
    for (int k = 0; k < 5; ++k) tracker.update({in_base(hidden), in_base(in_front)}, std::nullopt, 0.1);
    *hidden_id = tracker.tracks()[0].id;
    for (int k = 0; k < frames_hidden; ++k) {
      T_world_base = T_world_base * step;
      tracker.update({in_base(in_front)}, step, 0.1);
    }
    T_world_base = T_world_base * step;
    const auto& tracks = tracker.update({in_base(in_front), in_base(seen)}, step, 0.1);
    for (const Track& t : tracks)
      if (t.detection == 1) return t.id;
    return -1;
  };
  int id = 0;
  EXPECT_EQ(reappearing_id(p, 30, hidden, &id), id);
  Detection half = hidden;  // its left half is still hidden
  half.extent_m.x() = 0.04;
  half.position += Vec3d(0.02 * std::cos(0.4), 0.02 * std::sin(0.4), 0);
  EXPECT_EQ(reappearing_id(p, 30, half, &id), id);
  Detection larger = hidden;
  larger.extent_m = Vec3d(0.25, 0.2, 0.1);
  EXPECT_NE(reappearing_id(p, 30, larger, &id), id);
  Detection beside = hidden;
  beside.position.y() += 0.15;
  EXPECT_NE(reappearing_id(p, 30, beside, &id), id);
  EXPECT_NE(reappearing_id(p, 120, hidden, &id), id);  // remembered for 100 frames only
  p.memory_frames = 0;
  EXPECT_NE(reappearing_id(p, 30, hidden, &id), id);
  p.memory_frames = -1;
  EXPECT_THROW(Tracker{p}, InvalidArgument);
}

// A camera 1 m up looking along the base's +x, 640 x 480.
Camera forward_camera() {
  Camera camera;
  camera.intrinsics = {640, 480, 525, 525, 319.5, 239.5};
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Vec3d(0, 0, 1.0);
  camera.T_base_camera = T;
  return camera;
}

// The id of the track that detection `detection` updated this frame, or -1.
int track_of(const Tracker& tracker, int detection) {
  for (const Track& t : tracker.tracks())
    if (t.detection == detection) return t.id;
  return -1;
}

// An object seen for five frames, then a board standing in front of it for 20 (the object
// hidden), then the object again: the board never takes the object's track, and the object, seen
// again, is its track's.
void expect_the_board_is_not_the_object_behind_it(const Detection& object, const Detection& board) {
  Tracker tracker;
  const Camera camera = forward_camera();  // at (0, 0, 1), looking along +x
  for (int k = 0; k < 5; ++k) tracker.update({object}, std::nullopt, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const int object_id = tracker.tracks()[0].id;
  for (int k = 0; k < 20; ++k) {
    tracker.update({board}, std::nullopt, 0.1, &camera);
    ASSERT_NE(track_of(tracker, 0), object_id) << "frame " << k << " with the board";
  }
  tracker.update({object}, std::nullopt, 0.1, &camera);
  EXPECT_EQ(track_of(tracker, 0), object_id);
}

TEST(Tracker, OutOfViewTracksCoastWithoutMisses) {
  TrackerParams p;
  p.max_misses = 1;
  Tracker tracker(p);
  const Camera camera = forward_camera();
  const Detection d{Vec3d(1.5, 0, 0.8), Vec3d(0.1, 0.1, 0.1)};
  for (int k = 0; k < 3; ++k) tracker.update({d}, std::nullopt, 0.1, &camera);
  const Pose turn = planar(0, 0, M_PI / 2);  // the object is now to the right, out of view
  tracker.update({}, turn, 0.1, &camera);
  for (int k = 0; k < 5; ++k) tracker.update({}, std::nullopt, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].misses, 0);
}

// An object the robot turns half out of view: its cut detection (the visible part, shifted by
// 4 cm) still updates its track, loosely and without shrinking it; when it is no longer detected
// it coasts as out of view, however long.
TEST(Tracker, ObjectCutByTheImageBorder) {
  TrackerParams p;
  p.max_misses = 2;
  Tracker tracker(p);
  const Camera camera = forward_camera();
  // At 1.5 m the image's right border (u = 640) is 0.91 m to the right (y = -0.91).
  const Detection whole{Vec3d(1.5, -0.7, 0.8), Vec3d(0.1, 0.1, 0.1)};
  for (int k = 0; k < 3; ++k) tracker.update({whole}, std::nullopt, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const int id = tracker.tracks()[0].id;
  // The robot turned left by 8 degrees: the object is at y = -0.91 now, half outside; its visible
  // half's box is 4 cm narrower and shifted 4 cm into the image.
  const Pose turn = planar(0, 0, deg_to_rad(8));
  const Vec3d moved = turn.inverse() * whole.position;
  const Detection cut{moved + Vec3d(0, 0.04, 0), Vec3d(0.05, 0.1, 0.1)};
  tracker.update({cut}, turn, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& t = tracker.tracks()[0];
  EXPECT_EQ(t.id, id);
  EXPECT_EQ(t.detection, 0);
  EXPECT_LT((t.position - moved).norm(), 0.025);  // a loose update stays nearer the prediction
  EXPECT_NEAR(t.extent_m.x(), 0.1, 1e-9);         // the cut box did not shrink it
  for (int k = 0; k < 10; ++k) tracker.update({}, std::nullopt, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].misses, 0);
  // A wholly visible object that goes undetected is dropped after max_misses.
  Tracker other(p);
  for (int k = 0; k < 3; ++k) other.update({whole}, std::nullopt, 0.1, &camera);
  for (int k = 0; k < 3; ++k) other.update({}, std::nullopt, 0.1, &camera);
  EXPECT_TRUE(other.tracks().empty());
}

// A long box the robot drives past until it leaves the image across its right border: its
// detections are the visible part, their centres up to 8 cm inside the image from the box's
// centre. The track stays on the box: the part's inner end is the box's, and the box is as long
// as when it was seen whole. Taking the part's centre for the box's pulled the track inwards, and
// the scores lost the box (stacked sequence 4 of `synth --sequence --family stacked --seed 2026`).
TEST(Tracker, ABoxLeavingTheViewIsTrackedWhereItIsNotWhereItsVisiblePartIs) {
  Tracker tracker;
  const Camera camera = forward_camera();
  const double depth = 1.5, half_length = 0.15;
  const double border_y = -(640 - 319.5) / 525.0 * depth;  // the image's right border at that depth
  Vec3d centre(depth, -0.6, 0.8);
  const double step = 0.03;  // the robot moves left by this per frame
  double worst_part = 0, worst_track = 0;
  for (int k = 0; k < 14; ++k) {
    if (k) centre.y() -= step;
    const double right = std::max(centre.y() - half_length, border_y), left = centre.y() + half_length;
    const Detection part{Vec3d(depth, 0.5 * (left + right), 0.8), Vec3d(left - right, 0.1, 0.1), deg_to_rad(90)};
    tracker.update({part}, k ? std::optional<Pose>(planar(0, step, 0)) : std::nullopt, 0.1, &camera);
    ASSERT_EQ(tracker.tracks().size(), 1u);
    ASSERT_EQ(tracker.tracks()[0].detection, 0) << "frame " << k;
    worst_part = std::max(worst_part, (part.position - centre).norm());
    worst_track = std::max(worst_track, (tracker.tracks()[0].position - centre).norm());
  }
  EXPECT_GT(worst_part, 0.07);
  EXPECT_LT(worst_track, 0.01);
}

// A box and a slim object beside it, out of view while the robot looks elsewhere (their tracks
// grow as uncertain as its odometry); it turns back, and the box comes into view first, cut by the
// image border: its detection is a sliver as narrow as the slim object and about as far from both
// tracks. It is the box's: a cut box is smaller than its object, never larger, so its narrowness
// costs nothing. Counting the extent difference both ways gave it to the slim object's track, and
// the neighbours' identities cascaded.
TEST(Tracker, CutDetectionKeepsItsObjectsTrackBesideASlimNeighbour) {
  Tracker tracker;
  const Camera camera = forward_camera();
  const Detection box{Vec3d(1.5, -0.75, 0.8), Vec3d(0.08, 0.16, 0.15)};
  const Detection slim{Vec3d(1.5, -0.63, 0.8), Vec3d(0.06, 0.05, 0.15)};
  for (int k = 0; k < 3; ++k) tracker.update({box, slim}, std::nullopt, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const int box_id = tracker.tracks()[0].detection == 0 ? tracker.tracks()[0].id : tracker.tracks()[1].id;
  const double away = deg_to_rad(60), back = away + deg_to_rad(7.6);
  tracker.update({}, planar(0, 0, -away), 0.1, &camera);
  for (int k = 0; k < 20; ++k) tracker.update({}, planar(0, 0, 0), 0.1, &camera);
  // Turned back to 7.6 degrees left of the start: the box reaches beyond the image's right
  // border; its visible part is a 4 cm sliver at the border.
  const Pose turned = planar(0, 0, deg_to_rad(7.6));
  const Vec3d box_now = turned.inverse() * box.position, slim_now = turned.inverse() * slim.position;
  const Detection sliver{Vec3d(box_now.x(), box_now.y() + 0.06, 0.8), Vec3d(0.08, 0.04, 0.15)};
  ASSERT_NEAR((sliver.position - box_now).norm(), (sliver.position - slim_now).norm(), 0.01);
  tracker.update({sliver}, planar(0, 0, back), 0.1, &camera);
  EXPECT_EQ(track_of(tracker, 0), box_id);
}

// A board put down in front of a cup hides it: the board is not the cup (it stands between the
// cup and the camera, on one line of sight), and when the board goes, the cup coming out from
// behind it is not the board. The cup keeps its identity throughout.
TEST(Tracker, AnObjectPutInFrontOfAnotherIsNotIt) {
  const Camera camera = forward_camera();
  const Detection cup{Vec3d(1.2, 0.0, 0.8), Vec3d(0.08, 0.08, 0.1)};
  const Detection board{Vec3d(1.08, 0.01, 0.87), Vec3d(0.25, 0.04, 0.25), deg_to_rad(90)};
  expect_the_board_is_not_the_object_behind_it(cup, board);
  // Beside the cup rather than in front of it, the board would have been the cup moved (within the
  // gate): the rule is about the line of sight only.
  Tracker beside_tracker;
  for (int k = 0; k < 5; ++k) beside_tracker.update({cup}, std::nullopt, 0.1, &camera);
  const Detection moved{Vec3d(1.2, 0.1, 0.8), Vec3d(0.08, 0.08, 0.1)};
  beside_tracker.update({moved}, std::nullopt, 0.1, &camera);
  EXPECT_EQ(beside_tracker.tracks()[0].detection, 0);
}

// The same with a board so tall that the image's top cuts it (stacked sequence 1 of `synth
// --sequence --family stacked --seed 7`): its detection is cut, but only its top. Its footprint,
// and so its centre across the table, is whole, and the line-of-sight rule holds for it as for an
// uncut one. It is also not much taller than the bottle, so the rule that a part is no taller
// than its object does not tell them apart.
TEST(Tracker, ABoardCutByTheImageTopIsNotTheBottleBehindIt) {
  // The image's top at 1.08 m is 1.49 m up: the board's top at 1.49 m is cut, its foot is not.
  const Detection bottle{Vec3d(1.2, 0.0, 1.05), Vec3d(0.08, 0.08, 0.6)};
  const Detection board{Vec3d(1.08, 0.01, 1.12), Vec3d(0.25, 0.04, 0.74), deg_to_rad(90)};
  expect_the_board_is_not_the_object_behind_it(bottle, board);
}

// A box hidden (undetected in view) for six frames of a robot standing still (its odometry's
// noise grows the box's gate); then a bottle is put down 12 cm beside where the box stood, within
// that gate. The box's track does not take it: undetected for half the frames it may coast, it
// is held to where it stood, as it will be once remembered (crowded sequence 1 of `synth
// --sequence --family crowded --seed 7`, where a hidden box's track took a bottle coming into
// view). The box, seen again, is its track's.
TEST(Tracker, ATrackUndetectedForLongTakesOnlyWhatStandsWhereItStood) {
  Tracker tracker;
  const Camera camera = forward_camera();
  const Detection box{Vec3d(1.5, 0.0, 0.8), Vec3d(0.08, 0.08, 0.1)};
  const Detection bottle{Vec3d(1.5, 0.12, 0.8), Vec3d(0.04, 0.04, 0.1)};
  const Pose still = Pose::Identity();
  for (int k = 0; k < 5; ++k) tracker.update({box}, still, 0.1, &camera);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const int box_id = tracker.tracks()[0].id;
  for (int k = 0; k < 6; ++k) tracker.update({}, still, 0.1, &camera);
  ASSERT_EQ(tracker.tracks()[0].misses, 6);
  tracker.update({bottle}, still, 0.1, &camera);
  EXPECT_NE(track_of(tracker, 0), box_id);
  EXPECT_GT(track_of(tracker, 0), 0);  // a track of its own
  tracker.update({bottle, box}, still, 0.1, &camera);
  EXPECT_EQ(track_of(tracker, 1), box_id);
}

// The segmentation split a pen in two: the half its track does not take starts no track, while a
// detection beside the pen does.
TEST(Tracker, PiecesOfASplitObjectStartNoTrack) {
  Tracker tracker;
  const Detection pen{Vec3d(1.0, 0.0, 0.75), Vec3d(0.14, 0.01, 0.01), 0.3};
  for (int k = 0; k < 3; ++k) tracker.update({pen}, std::nullopt, 0.1);
  const Vec3d along(std::cos(0.3), std::sin(0.3), 0), across(-along.y(), along.x(), 0);
  const Detection half_a{pen.position + 0.035 * along, Vec3d(0.07, 0.01, 0.01), 0.3};
  const Detection half_b{pen.position - 0.035 * along, Vec3d(0.07, 0.01, 0.01), 0.3};
  tracker.update({half_a, half_b}, std::nullopt, 0.1);
  EXPECT_EQ(tracker.tracks().size(), 1u);
  const Detection beside{pen.position + 0.04 * across, Vec3d(0.03, 0.03, 0.05)};
  tracker.update({pen, beside}, std::nullopt, 0.1);
  EXPECT_EQ(tracker.tracks().size(), 2u);
}

// A cup's handle, seen apart from the body in one frame (the segmentation joins them in the others),
// is a piece of the cup: the track of a cloth hidden nearby, whose gate grew while it was hidden,
// does not take it (clutter sequence 5 lost the cloth's identity to a handle this way), and it
// starts no track. The cloth's own detection, where it stood, is still its own.
TEST(Tracker, AHandleSeenApartIsNoHiddenNeighbour) {
  Tracker tracker;
  const Detection cup{Vec3d(1.0, 0.0, 0.80), Vec3d(0.10, 0.08, 0.095), 0.0};
  const Detection cloth{Vec3d(1.14, 0.0, 0.77), Vec3d(0.155, 0.10, 0.034), 0.0};
  for (int k = 0; k < 3; ++k) tracker.update({cup, cloth}, Pose::Identity(), 0.1);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const int cloth_id = tracker.tracks()[1].id;
  for (int k = 0; k < 8; ++k) tracker.update({cup}, Pose::Identity(), 0.1);                      // the cloth hidden
  const Detection handle{cup.position + Vec3d(0.045, 0.0, 0.0), Vec3d(0.015, 0.02, 0.05), 0.0};  // at the cup's end
  tracker.update({cup, handle}, Pose::Identity(), 0.1);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  for (const Track& t : tracker.tracks())
    if (t.id == cloth_id) {
      EXPECT_LT(t.detection, 0) << "the cloth's track took the handle";
    }
  tracker.update({cup, cloth}, Pose::Identity(), 0.1);
  for (const Track& t : tracker.tracks())
    if (t.id == cloth_id) {
      EXPECT_EQ(t.detection, 1);
    }
}

TEST(Tracker, BadInput) {
  Tracker tracker;
  EXPECT_THROW(tracker.update({{Vec3d(NAN, 0, 0), Vec3d::Zero()}}, std::nullopt, 0.1), InvalidArgument);
  EXPECT_THROW(tracker.update({{Vec3d(1, 0, 0), Vec3d(0.1, 0.1, 0.1), NAN}}, std::nullopt, 0.1), InvalidArgument);
  EXPECT_THROW(tracker.update({}, std::nullopt, -0.1), InvalidArgument);
  EXPECT_THROW(tracker.update({}, std::nullopt, INFINITY), InvalidArgument);
  Pose scaled = Pose::Identity();
  scaled.linear() *= 2;
  EXPECT_THROW(tracker.update({}, scaled, 0.1), InvalidArgument);
  EXPECT_NO_THROW(tracker.update({}, std::nullopt, NAN));  // no time: the default period
  TrackerParams p;
  p.confirm_hits = 0;
  EXPECT_THROW(Tracker{p}, InvalidArgument);
  p = TrackerParams();
  p.measurement_noise_m = -1;
  EXPECT_THROW(Tracker{p}, InvalidArgument);
}

TEST(Sequence, BadInput) {
  sim::SequenceParams sequence;
  EXPECT_THROW(sim::generate_sequence(1, sim::SceneParams{}, sequence, sim::Family::kEmptyTable), InvalidArgument);
  EXPECT_THROW(sim::generate_sequence(1, sim::SceneParams{}, sequence, sim::Family::kNoTable), InvalidArgument);
  sequence.hide_frames = -1;
  EXPECT_THROW(sim::generate_sequence(1, sim::SceneParams{}, sequence), InvalidArgument);
}

// The hand puts the moved object down on a free spot: on the table, clear of the others.
TEST(Sequence, MovedObjectLandsClearOfTheOthers) {
  sim::SequenceParams sequence;
  sequence.frames = 4;
  int moved_checked = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const auto frames = sim::generate_sequence(seed, sim::SceneParams{}, sequence);
    const sim::Scene& before = frames[1].scene;
    const sim::Scene& after = frames[2].scene;
    ASSERT_GE(frames[2].moved_label, 0);
    for (const auto& o : after.objects) {
      if (o.label != frames[2].moved_label) continue;
      const Vec3d from = frames[2].T_world_base.inverse() * frames[1].T_world_base *
                         std::find_if(before.objects.begin(), before.objects.end(), [&](const auto& b) {
                           return b.label == o.label;
                         })->pose.translation();
      EXPECT_NEAR((o.pose.translation() - from).head<2>().norm(), sequence.moved_object_shift_m, 1e-6);
      bool crowded = false;  // no free spot at all: the roomiest one is taken, which may be tight
      for (const auto& other : after.objects)
        if (other.label != o.label)
          crowded |= (other.pose.translation() - o.pose.translation()).head<2>().norm() <
                     o.footprint_radius() + other.footprint_radius() + 0.03;
      moved_checked += !crowded;
    }
  }
  EXPECT_GE(moved_checked, 27);
}

}  // namespace
}  // namespace tablegrasp::tracking
