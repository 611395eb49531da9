// Pipeline: one frame end to end on generated scenes with known truth: the plane to a millimetre,
// open hull edges, balls and pens, a rigidly moved scene, determinism and buffer reuse, an
// unknown camera pose, and empty or degenerate frames.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/scenes.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp {
namespace {

using test::render_scene;

// Open hull edges are where the surface may go on unseen: the image border's trace on the plane,
// or a chord across a part of the table hidden behind an object. So beyond an open edge there is
// mostly table (or the image border), and beyond a closed one the table ends.
TEST(Plane, HullEdgesOpenWhereTheTableGoesOnUnseen) {
  Pipeline pipeline;
  int open_edges = 0, chords = 0, chords_on_table = 0, closed_edges = 0, closed_where_it_ends = 0;
  for (int index = 0; index < 24; ++index) {
    const auto f = render_scene(sim::Family::kTabletop, 41, index);
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    ASSERT_TRUE(r.plane.found);
    const auto& hull = r.plane.hull;
    ASSERT_EQ(r.plane.hull_edge_open.size(), hull.size());
    const auto& k = f.scene.camera.intrinsics;
    const Pose T_camera_base = f.scene.camera.T_base_camera->inverse();
    // Bits of the borders a plane point projects within 45 pixels of (left, right, top, bottom).
    const auto borders = [&](const Vec2d& xy) {
      const Vec3d c = T_camera_base * Vec3d(xy.x(), xy.y(), r.plane.height_m);
      const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy, near = 45;
      return int(u < near) | int(u > k.width - near) << 1 | int(v < near) << 2 | int(v > k.height - near) << 3;
    };
    const auto& outline = f.scene.support.outline;  // counter-clockwise
    const auto on_table = [&](const Vec2d& p) {
      for (std::size_t i = 0; i < outline.size(); ++i) {
        const Vec2d a = outline[i], e = outline[(i + 1) % outline.size()] - a;
        if (e.x() * (p - a).y() - e.y() * (p - a).x() < 0) return false;
      }
      return true;
    };
    for (std::size_t e = 0; e < hull.size(); ++e) {
      const Vec2d a = hull[e], b = hull[(e + 1) % hull.size()], middle = 0.5 * (a + b);
      const Vec2d outward = Vec2d((b - a).y(), -(b - a).x()).normalized();  // right of a counter-clockwise edge
      if (r.plane.hull_edge_open[e]) {
        ++open_edges;
        if (borders(a) & borders(b) & borders(middle)) continue;
        ++chords;
        chords_on_table += on_table(middle + 0.02 * outward);
      } else {
        ++closed_edges;
        closed_where_it_ends += !on_table(middle + 0.08 * outward);
      }
    }
  }
  EXPECT_GT(open_edges, 0);
  EXPECT_GT(chords, 0);
  // Most chords cross table hidden behind objects; some run along its true edge, hidden by objects
  // standing right at it: the image cannot tell those apart, and the edge stays open.
  EXPECT_GE(chords_on_table, 0.75 * chords) << chords_on_table << " of " << chords << " chords with table beyond";
  EXPECT_GE(closed_where_it_ends, 0.9 * closed_edges)
      << open_edges << " open, " << chords << " chords, " << closed_edges << " closed";
}

TEST(Pipeline, PlaneWithinAMillimetreAndADegreeWithNoise) {
  for (int seed = 0; seed < 6; ++seed) {
    const auto f = render_scene(seed % 2 ? sim::Family::kTabletop : sim::Family::kShelf, 100 + seed, seed);
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    ASSERT_TRUE(r.plane.found) << r.plane.reason;
    const auto& n = r.plane.plane.normal;
    EXPECT_LT(rad_to_deg(std::acos(n.z())), 1.0);
    const Vec2d c = f.scene.support.outline[0] / 4 + f.scene.support.outline[1] / 4 + f.scene.support.outline[2] / 4 +
                    f.scene.support.outline[3] / 4;
    const double z = -(r.plane.plane.offset + n.x() * c.x() + n.y() * c.y()) / n.z();
    EXPECT_NEAR(z, f.scene.support.height_m, 0.003);
    EXPECT_FALSE(r.pose_estimated);
  }
}

// A ball shows its near half only: its centre comes from the fitted sphere, not from the box of
// its points (which sits about a third of its radius too close to the camera).
TEST(Pipeline, BallCentreFromTheFittedSphere) {
  Pipeline pipeline;
  double error_sum = 0;
  int balls = 0;
  for (int index = 0; index < 40 && balls < 8; ++index) {
    const auto f = render_scene(sim::Family::kTabletop, 77, index);
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    for (const auto& o : f.scene.objects) {
      if (o.type != "sphere" || o.num_valid_pixels < 500) continue;
      const Vec3d centre = o.pose * Vec3d(0, 0, o.dimensions_m.z() / 2);
      double nearest = 1e9;
      const perception::ObjectSegment* found = nullptr;
      for (const auto& s : r.objects)
        if ((s.box_pose.translation() - centre).norm() < nearest)
          nearest = (s.box_pose.translation() - centre).norm(), found = &s;
      ASSERT_NE(found, nullptr);
      error_sum += nearest;
      ++balls;
      EXPECT_NEAR(found->extent_m.x(), o.dimensions_m.x(), 0.01) << "scene " << index;
    }
  }
  ASSERT_GE(balls, 4);
  EXPECT_LT(error_sum / balls, 0.005);
}

TEST(Pipeline, PenLyingFlatAtOneAndAHalfMetres) {
  // A table 1.5 m from the camera with a pen on it (hand-placed into a generated scene).
  int found = 0, tried = 0;
  for (int seed = 0; seed < 8 && tried < 4; ++seed) {
    auto f = render_scene(sim::Family::kArticle, 900 + seed, 7 * 12 + seed % 12);  // the pen
    const Vec3d pen = f.scene.objects[0].pose.translation();
    const double distance = (pen - f.scene.camera.T_base_camera->translation()).norm();
    if (distance < 1.2 || distance > 1.8) continue;
    ++tried;
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    for (const auto& o : r.objects) found += (o.centroid.head<2>() - pen.head<2>()).norm() < 0.05 && o.height_m < 0.03;
  }
  EXPECT_EQ(found, tried);
}

TEST(Pipeline, MovedSceneGivesMovedResults) {
  const auto f = render_scene(sim::Family::kTabletop, 7, 2);
  Pipeline a, b;
  const SegmentationResult ra = a.segment(f.rendering.depth, f.scene.camera);
  Camera moved = f.scene.camera;
  Pose M = Pose::Identity();
  M.linear() = Eigen::AngleAxisd(0.3, Vec3d::UnitZ()).toRotationMatrix();
  M.translation() = Vec3d(0.05, -0.1, 0.0);
  moved.T_base_camera = M * *moved.T_base_camera;
  const SegmentationResult& rb = b.segment(f.rendering.depth, moved);
  ASSERT_EQ(ra.objects.size(), rb.objects.size());
  for (std::size_t k = 0; k < ra.objects.size(); ++k)
    EXPECT_LT((M * ra.objects[k].centroid - rb.objects[k].centroid).norm(), 1e-4);
  EXPECT_NEAR(ra.plane.height_m, rb.plane.height_m, 1e-4);
}

TEST(Pipeline, DeterministicAndReusesBuffers) {
  const auto f = render_scene(sim::Family::kClutter, 8, 1);
  Pipeline pipeline;
  const SegmentationResult& first = pipeline.segment(f.rendering.depth, f.scene.camera);
  const std::vector<std::uint16_t> labels = first.labels;
  const auto* buffer = first.labels.data();
  const SegmentationResult& second = pipeline.segment(f.rendering.depth, f.scene.camera);
  EXPECT_EQ(second.labels, labels);
  EXPECT_EQ(second.labels.data(), buffer);
  Pipeline other;
  EXPECT_EQ(other.segment(f.rendering.depth, f.scene.camera).labels, labels);
}

// Row bands on several threads: the same frame gives the very same result, pixel for pixel and
// bit for bit, whatever the thread count (and the integral-image normals start each band anew).
TEST(Pipeline, SameResultWhateverTheThreadCount) {
  std::vector<Pipeline> pipelines;
  for (int threads : {1, 2, 3, 7}) {
    PipelineParams params;
    params.threads = threads;
    pipelines.emplace_back(params);
  }
  int objects = 0;
  for (const auto family : {sim::Family::kTabletop, sim::Family::kClutter, sim::Family::kShelf}) {
    for (const int width : {640, 160}) {
      for (const bool pose_known : {true, false}) {
        const auto f = render_scene(family, 12, 0, false, width);
        Camera camera = f.scene.camera;
        if (!pose_known) camera.T_base_camera.reset();
        const SegmentationResult& one = pipelines[0].segment(f.rendering.depth, camera);
        for (std::size_t p = 1; p < pipelines.size(); ++p) {
          const SegmentationResult& r = pipelines[p].segment(f.rendering.depth, camera);
          SCOPED_TRACE(std::to_string(pipelines[p].params().threads) + " threads, " + std::to_string(width) +
                       (pose_known ? " wide, pose known" : " wide, pose unknown"));
          EXPECT_EQ(r.labels, one.labels);
          EXPECT_EQ(r.plane_mask, one.plane_mask);
          EXPECT_EQ(r.plane.hull, one.plane.hull);
          EXPECT_EQ(r.plane.plane.normal, one.plane.plane.normal);
          EXPECT_EQ(r.T_base_camera.matrix(), one.T_base_camera.matrix());
          EXPECT_EQ(r.num_valid, one.num_valid);
          EXPECT_EQ(r.num_candidates, one.num_candidates);
          EXPECT_EQ(r.plane.num_inliers, one.plane.num_inliers);
          EXPECT_EQ(r.plane.num_horizontal, one.plane.num_horizontal);
          ASSERT_EQ(r.objects.size(), one.objects.size());
          for (std::size_t k = 0; k < r.objects.size(); ++k) {
            EXPECT_EQ(r.objects[k].pixels, one.objects[k].pixels);
            EXPECT_EQ(r.objects[k].box_pose.matrix(), one.objects[k].box_pose.matrix());
            EXPECT_EQ(r.objects[k].extent_m, one.objects[k].extent_m);
          }
          const auto same_or_both_nan = [](const Vec3f& a, const Vec3f& b) { return a == b || (a != a && b != b); };
          const auto& n1 = pipelines[0].normals();
          const auto& np = pipelines[p].normals();
          ASSERT_EQ(n1.size(), np.size());
          EXPECT_TRUE(std::equal(n1.begin(), n1.end(), np.begin(), same_or_both_nan));
        }
        objects += int(one.objects.size());
      }
    }
  }
  EXPECT_GT(objects, 20);  // the frames had objects to agree on
}

TEST(Pipeline, ThreadCountIsChecked) {
  PipelineParams params;
  params.threads = -1;
  EXPECT_NE(test::error_of([&] { Pipeline{params}; }).find("pipeline.threads"), std::string::npos);
  params.threads = ThreadPool::kMaxThreads + 1;
  EXPECT_THROW(Pipeline{params}, InvalidArgument);
  params.threads = 0;  // every core
  EXPECT_GE(Pipeline(params).thread_pool().size(), 1);
}

TEST(Pipeline, EstimatesAnUnknownCameraPose) {
  const auto f = render_scene(sim::Family::kTabletop, 9, 0);
  const Pose truth = *f.scene.camera.T_base_camera;
  Camera camera;  // the same without a pose (GCC 12 warns falsely about a copy whose pose is reset)
  camera.intrinsics = f.scene.camera.intrinsics;
  camera.depth_scale_m = f.scene.camera.depth_scale_m;
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(f.rendering.depth, camera);
  ASSERT_TRUE(r.pose_estimated);
  ASSERT_TRUE(r.plane.found);
  // The estimated up direction, seen from the camera, is the true one.
  const Vec3d up_true = truth.linear().transpose() * Vec3d::UnitZ();
  const Vec3d up_estimated = r.T_base_camera.linear().transpose() * Vec3d::UnitZ();
  EXPECT_LT(rad_to_deg(std::acos(std::clamp(up_true.dot(up_estimated), -1.0, 1.0))), 1.0);
  // The camera's height above the table is kept (the frame's origin is on the floor when the
  // floor is the dominant plane, else on the table).
  EXPECT_NEAR(r.T_base_camera.translation().z() - r.plane.height_m, truth.translation().z() - f.scene.support.height_m,
              0.005);
  int true_objects = 0;
  for (const auto& o : f.scene.objects) true_objects += o.num_valid_pixels >= 200;
  EXPECT_GE(int(r.objects.size()), true_objects);
}

TEST(Pipeline, EmptyAndDegenerateFrames) {
  const auto f = render_scene(sim::Family::kTabletop, 10, 0);
  const Camera& camera = f.scene.camera;
  const int w = camera.intrinsics.width, h = camera.intrinsics.height;
  Pipeline pipeline;
  // All invalid: a result that says why, no objects.
  const auto& empty =
      pipeline.segment(DepthImage::from_uint16(w, h, std::vector<std::uint16_t>(w * h, 0), 0.001), camera);
  EXPECT_FALSE(empty.plane.found);
  EXPECT_NE(empty.plane.reason.find("no valid depth"), std::string::npos);
  EXPECT_TRUE(empty.objects.empty());
  // No table: nothing but the floor (below the search space) and walls.
  const auto none = render_scene(sim::Family::kNoTable, 10, 0);
  const auto& r = pipeline.segment(none.rendering.depth, none.scene.camera);
  EXPECT_FALSE(r.plane.found);
  EXPECT_TRUE(r.objects.empty());
  // Depth in the wrong unit: metres read as millimetres.
  std::vector<std::uint16_t> raw(f.rendering.depth.uint16_data().begin(), f.rendering.depth.uint16_data().end());
  EXPECT_THROW(pipeline.segment(DepthImage::from_uint16(w, h, raw, 1.0), camera), InvalidArgument);
  // A camera that does not match the image, a NaN pose.
  Camera small = camera;
  small.intrinsics.width = 320;
  EXPECT_THROW(pipeline.segment(f.rendering.depth, small), InvalidArgument);
  Camera nan_pose = camera;
  nan_pose.T_base_camera->translation().x() = NAN;
  EXPECT_THROW(pipeline.segment(f.rendering.depth, nan_pose), InvalidArgument);
  // Bad parameters are refused with the field's name.
  PipelineParams p;
  p.support_plane.inlier_distance_m = -0.01;
  try {
    Pipeline bad(p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("support_plane.inlier_distance_m"), std::string::npos);
  }
}

// The depth-scale check takes the median of every 61st pixel's depth (index n / 2 of the sorted
// sample): a frame is refused exactly when that median is below 0.1 m or beyond 20 m.
// A cloud given with its pose is turned into the base frame point by point: four at a time and the
// row's last ones (an odd width) alike; points without depth stay NaN.
TEST(Pipeline, CloudWithAPoseIsTurnedIntoTheBaseFrame) {
  constexpr int kW = 37, kH = 9;
  OrganizedCloud cloud;
  cloud.width = kW, cloud.height = kH;
  cloud.points.resize(kW * kH);
  cloud.depth_m.resize(kW * kH);
  for (int i = 0; i < kW * kH; ++i) {
    const float z = 0.8f + 0.01f * float(i % 13);
    cloud.points[std::size_t(i)] = Vec3f(0.01f * float(i % kW - kW / 2), 0.02f * float(i / kW), z);
    cloud.depth_m[std::size_t(i)] = z;
  }
  for (const int i : {0, 5, 36, 37, 200, kW * kH - 1}) {  // lanes of a block and the rows' tails
    cloud.points[std::size_t(i)] = Vec3f::Constant(NAN);
    cloud.depth_m[std::size_t(i)] = NAN;
  }
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(2.1, Vec3d(0.2, -0.9, 0.4).normalized()).toRotationMatrix();
  T.translation() = Vec3d(0.3, -0.2, 1.1);
  Pipeline pipeline;
  pipeline.segment_cloud(cloud, T, 525.0);
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vec3f t = T.translation().cast<float>();
  ASSERT_EQ(pipeline.cloud().points.size(), cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Vec3f& p = cloud.points[i];
    const Vec3f& turned = pipeline.cloud().points[i];
    if (std::isnan(p.x())) {
      EXPECT_TRUE(turned.array().isNaN().all()) << "pixel " << i;
      continue;
    }
    EXPECT_LT((turned - (R * p + t)).norm(), 1e-6f) << "pixel " << i;
  }
}

TEST(Pipeline, DepthScaleCheckedByTheMedianOfTheSample) {
  constexpr int kW = 64, kH = 48, kStride = 61;
  const int samples = (kW * kH + kStride - 1) / kStride;  // 51: the median is the 26th smallest
  const auto cloud_with = [&](int odd, float odd_depth) {
    OrganizedCloud cloud;
    cloud.width = kW, cloud.height = kH;
    cloud.depth_m.assign(kW * kH, 1.0f);
    for (int k = 0; k < odd; ++k) cloud.depth_m[std::size_t(k) * kStride] = odd_depth;
    cloud.depth_m[1] = NAN;  // not sampled: changes nothing
    cloud.points.resize(cloud.depth_m.size());
    for (std::size_t i = 0; i < cloud.points.size(); ++i) cloud.points[i] = Vec3f(0, 0, cloud.depth_m[i]);
    return cloud;
  };
  Pipeline pipeline;
  const auto refused = [&](int odd, float odd_depth) {
    try {
      pipeline.segment_cloud(cloud_with(odd, odd_depth), std::nullopt, 525.0);
      return std::string();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(refused(samples / 2, 0.05f), "");  // 25 near ones: the median is 1 m
  EXPECT_NE(refused(samples / 2 + 1, 0.05f).find("implausible for a depth camera (median 0.05"), std::string::npos);
  EXPECT_EQ(refused(samples - samples / 2 - 1, 30.0f), "");  // 25 far ones
  EXPECT_NE(refused(samples - samples / 2, 30.0f).find("(median 30.0"), std::string::npos);
}

}  // namespace
}  // namespace tablegrasp
