#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include "tablegrasp/core/detail/point_kd_tree.hpp"
#include <numeric>
#include <set>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/eval/segmentation_score.hpp"
#include "tablegrasp/perception/clustering.hpp"
#include "tablegrasp/perception/normals.hpp"
#include "tablegrasp/perception/plane.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp {
namespace {

using perception::NormalEstimator;
using perception::NormalParams;
using perception::OrganizedClustering;

struct Frame {
  sim::Scene scene;
  sim::Rendering rendering;
};

Frame make_frame(sim::Family family, std::uint64_t seed, int index, bool noise_free = false, int width = 640) {
  sim::SceneParams params;
  params.image_width_px = width;
  params.image_height_px = width * 3 / 4;
  Frame f;
  f.scene = sim::generate_scene(family, seed, index, params);
  sim::SensorParams sensor;
  sensor.noise_free = noise_free;
  f.rendering = sim::render(f.scene, sensor, seed * 31 + index);
  return f;
}

double angle_deg(const Vec3f& a, const Vec3f& b) {
  return rad_to_deg(std::acos(std::clamp(double(a.normalized().dot(b.normalized())), -1.0, 1.0)));
}

// ---- normals -----------------------------------------------------------------------------

// The normal of the points in the (2r+1)^2 window by PCA, or NaN when any is invalid.
Vec3f pca_normal(const OrganizedCloud& cloud, int u, int v, int r) {
  Vec3d mean = Vec3d::Zero();
  int n = 0;
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du) {
      const int i = (v + dv) * cloud.width + u + du;
      if (!cloud.valid(i)) return Vec3f::Constant(NAN);
      mean += cloud.points[i].cast<double>();
      ++n;
    }
  mean /= n;
  Mat3d covariance = Mat3d::Zero();
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du) {
      const Vec3d d = cloud.points[(v + dv) * cloud.width + u + du].cast<double>() - mean;
      covariance += d * d.transpose();
    }
  Vec3d normal = Eigen::SelfAdjointEigenSolver<Mat3d>(covariance).eigenvectors().col(0);
  if (normal.dot(cloud.viewpoint - cloud.points[v * cloud.width + u].cast<double>()) < 0) normal = -normal;
  return normal.cast<float>();
}

TEST(Normals, IntegralImagesAgreeWithPcaOnPlanesAndCylinders) {
  // Noise-free tabletop scenes hold planes (table, box faces) and cylinders (cups, glue).
  for (int seed : {1, 2}) {
    const Frame f = make_frame(sim::Family::kTabletop, seed, 0, true);
    OrganizedCloud cloud;
    back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
    NormalParams params;
    params.stride_px = 1;
    params.depth_dependent_window = false;
    params.smoothing_radius_px = 4;
    NormalEstimator estimator(params);
    std::vector<Vec3f> normals;
    std::vector<std::uint8_t> facing;
    estimator.compute(cloud, Vec3f::UnitZ(), 0.9f, normals, facing);
    std::map<bool, std::vector<double>> errors;  // true: object pixels, false: support
    for (int v = 10; v < cloud.height - 10; v += 3)
      for (int u = 10; u < cloud.width - 10; u += 3) {
        const int i = v * cloud.width + u;
        if (!(normals[i] == normals[i])) continue;
        const Vec3f reference = pca_normal(cloud, u, v, params.smoothing_radius_px);
        if (!(reference == reference)) continue;
        const std::uint16_t label = f.rendering.labels[i];
        if (label == 0) continue;
        errors[label >= sim::kFirstObjectLabel].push_back(angle_deg(normals[i], reference));
      }
    for (auto& [on_object, e] : errors) {
      ASSERT_GT(e.size(), 100u);
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      EXPECT_LT(e[e.size() / 2], 1.0) << (on_object ? "objects" : "support") << " seed " << seed;
    }
  }
}

TEST(Normals, NoNormalAcrossDiscontinuitiesOrInvalidPixels) {
  // A box seen from the side: depth jumps at its silhouette.
  const Frame f = make_frame(sim::Family::kSingle, 3, 0, true);
  OrganizedCloud cloud;
  back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
  NormalParams params;
  params.stride_px = 1;
  params.depth_dependent_window = false;
  NormalEstimator estimator(params);
  std::vector<Vec3f> normals;
  std::vector<std::uint8_t> facing;
  estimator.compute(cloud, Vec3f::UnitZ(), 0.9f, normals, facing);
  const int r = params.smoothing_radius_px;
  int checked = 0;
  for (int v = r; v < cloud.height - r; ++v)
    for (int u = r; u < cloud.width - r; ++u) {
      const int i = v * cloud.width + u;
      if (!(normals[i] == normals[i])) continue;
      // The window's tangents [u - r, u + r) x [v - r, v + r) reach one pixel further: every
      // pixel they touch is valid, and none jumps to its right or lower neighbour by more than the factor.
      for (int dv = -r; dv < r; ++dv)
        for (int du = -r; du < r; ++du) {
          const int j = (v + dv) * cloud.width + u + du;
          ASSERT_TRUE(cloud.valid(j));
          const double limit = params.max_depth_change_factor * cloud.depth_m[j] + 1e-6;
          ASSERT_LE(std::abs(cloud.depth_m[j + 1] - cloud.depth_m[j]), limit);
          ASSERT_LE(std::abs(cloud.depth_m[j + cloud.width] - cloud.depth_m[j]), limit);
        }
      ++checked;
      if (checked > 2000) return;
      u += 7;
    }
  EXPECT_GT(checked, 100);
}

TEST(Normals, RejectsBadParameters) {
  NormalParams p;
  p.smoothing_radius_px = 0;
  EXPECT_THROW(NormalEstimator{p}, InvalidArgument);
  p = NormalParams();
  p.max_depth_change_factor = -1;
  EXPECT_THROW(NormalEstimator{p}, InvalidArgument);
  p = NormalParams();
  p.stride_px = 99;
  EXPECT_THROW(NormalEstimator{p}, InvalidArgument);
}

// ---- clustering --------------------------------------------------------------------------

// Reference: Euclidean clustering with a kd-tree (nanoflann) on the masked points, joining pairs
// within base + per_m2 * min(z)^2.
std::vector<int> kdtree_clusters(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask,
                                 const OrganizedClustering::Tolerance& tol) {
  std::vector<int> index;
  std::vector<Vec3f> points;
  for (int i = 0; i < cloud.size(); ++i)
    if (mask[i]) index.push_back(i), points.push_back(cloud.points[i]);
  tablegrasp::detail::PointCloudAdaptor adaptor{points};
  tablegrasp::detail::PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  float max_z = 0;
  for (int i : index) max_z = std::max(max_z, cloud.depth_m[i]);
  const float max_radius = float(tol.base_m + tol.per_m2 * max_z * max_z);
  std::vector<int> label(points.size(), -1);
  tablegrasp::detail::KdMatches found;
  int next = 0;
  for (std::size_t seed = 0; seed < points.size(); ++seed) {
    if (label[seed] >= 0) continue;
    std::vector<std::size_t> queue{seed};
    label[seed] = next;
    while (!queue.empty()) {
      const std::size_t q = queue.back();
      queue.pop_back();
      found.clear();
      tree.radiusSearch(points[q].data(), max_radius * max_radius, found, nanoflann::SearchParams(32, 0, false));
      for (const auto& [j, d2] : found) {
        if (label[j] >= 0) continue;
        const float z = std::min(cloud.depth_m[index[q]], cloud.depth_m[index[j]]);
        const float limit = float(tol.base_m + tol.per_m2 * z * z);
        if (d2 > limit * limit) continue;
        label[j] = next;
        queue.push_back(j);
      }
    }
    ++next;
  }
  std::vector<int> per_pixel(cloud.size(), -1);
  for (std::size_t k = 0; k < index.size(); ++k) per_pixel[index[k]] = label[k];
  return per_pixel;
}

TEST(Clustering, DoesNotSplitWhatKdTreeEuclideanClusteringKeepsWhole) {
  for (int seed = 0; seed < 4; ++seed) {
    const Frame f = make_frame(seed % 2 ? sim::Family::kClutter : sim::Family::kTabletop, 40 + seed, 0);
    OrganizedCloud cloud;
    back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
    std::vector<std::uint8_t> mask(cloud.size(), 0);
    for (int i = 0; i < cloud.size(); ++i) mask[i] = cloud.valid(i) && f.rendering.labels[i] >= sim::kFirstObjectLabel;
    const OrganizedClustering::Tolerance tol{0.008, 0.003, 0.0, 525.0};
    std::vector<std::vector<int>> clusters;
    OrganizedClustering clustering;
    clustering.cluster(cloud, mask, tol, 1, 2, clusters);
    const std::vector<int> reference = kdtree_clusters(cloud, mask, tol);
    // Each organized cluster lies inside one reference cluster, and the reference clusters of 20
    // points or more are each one organized cluster.
    std::map<int, std::set<int>> organized_of_reference;
    std::map<int, int> reference_size;
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      std::set<int> refs;
      for (int i : clusters[c]) refs.insert(reference[i]), organized_of_reference[reference[i]].insert(int(c));
      EXPECT_EQ(refs.size(), 1u) << "an organized cluster spans two Euclidean clusters";
    }
    for (int i = 0; i < cloud.size(); ++i)
      if (reference[i] >= 0) ++reference_size[reference[i]];
    for (const auto& [ref, size] : reference_size) {
      if (size >= 20) EXPECT_EQ(organized_of_reference[ref].size(), 1u) << "seed " << seed << " split a cluster of " << size;
    }
  }
}

TEST(Clustering, KeepsTwoCentimetreGapsApart) {
  int pairs = 0;
  for (int seed = 0; seed < 6; ++seed) {
    const Frame f = make_frame(sim::Family::kClutter, 70 + seed, 0);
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

// ---- plane fit and hull ------------------------------------------------------------------

TEST(Plane, LeastSquaresAndHull) {
  perception::PlaneAccumulator acc;
  acc.reset(Vec3d(1, 1, 1));
  for (int k = 0; k < 100; ++k) acc.add(Vec3f(float(k % 10) * 0.1f, float(k / 10) * 0.1f, 0.7f));
  const perception::Plane p = acc.fit(Vec3d::UnitZ());
  EXPECT_NEAR(p.normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(p.offset, -0.7, 1e-6);
  const auto hull = perception::convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}});
  EXPECT_EQ(hull.size(), 4u);
  const perception::ConvexRegion inside(hull, 0.1), outside(hull, -0.1);
  EXPECT_TRUE(inside.contains({0.5, 0.5}));
  EXPECT_FALSE(inside.contains({0.05, 0.5}));
  EXPECT_TRUE(outside.contains({-0.05, 0.5}));
  // Skipped edges bound nothing; with every edge skipped the region is the whole plane.
  const perception::ConvexRegion open_left(hull, 0.1, {0, 0, 0, 1});  // hull[3] -> hull[0]: x = 0
  EXPECT_TRUE(open_left.contains({-5.0, 0.5}));
  EXPECT_FALSE(open_left.contains({0.5, 0.95}));
  EXPECT_TRUE(perception::ConvexRegion(hull, 0.1, {1, 1, 1, 1}).contains({9.0, -9.0}));
  EXPECT_FALSE(perception::ConvexRegion().contains({0.0, 0.0}));
}

// Open hull edges are where the surface may go on unseen: the image border's trace on the plane,
// or a chord across a part of the table hidden behind an object. So beyond an open edge there is
// table (or the image border), and beyond a closed one the table ends.
TEST(Plane, HullEdgesOpenWhereTheTableGoesOnUnseen) {
  Pipeline pipeline;
  int open_edges = 0, chords = 0, closed_edges = 0, closed_where_it_ends = 0;
  for (int index = 0; index < 12; ++index) {
    const Frame f = make_frame(sim::Family::kTabletop, 41, index);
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
        EXPECT_TRUE(on_table(middle + 0.02 * outward)) << "scene " << index << ": no table beyond open edge " << e;
      } else {
        ++closed_edges;
        closed_where_it_ends += !on_table(middle + 0.08 * outward);
      }
    }
  }
  EXPECT_GT(open_edges, 0);
  EXPECT_GT(chords, 0);
  EXPECT_GE(closed_where_it_ends, 0.9 * closed_edges) << open_edges << " open, " << chords << " chords, " << closed_edges << " closed";
}

// ---- the pipeline ------------------------------------------------------------------------

TEST(Pipeline, PlaneWithinAMillimetreAndADegreeWithNoise) {
  for (int seed = 0; seed < 6; ++seed) {
    const Frame f = make_frame(seed % 2 ? sim::Family::kTabletop : sim::Family::kShelf, 100 + seed, seed);
    Pipeline pipeline;
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    ASSERT_TRUE(r.plane.found) << r.plane.reason;
    const auto& n = r.plane.plane.normal;
    EXPECT_LT(std::acos(n.z()) * 180 / M_PI, 1.0);
    const Vec2d c = f.scene.support.outline[0] / 4 + f.scene.support.outline[1] / 4 + f.scene.support.outline[2] / 4 +
                    f.scene.support.outline[3] / 4;
    const double z = -(r.plane.plane.offset + n.x() * c.x() + n.y() * c.y()) / n.z();
    EXPECT_NEAR(z, f.scene.support.height_m, 0.003);
    EXPECT_FALSE(r.pose_estimated);
  }
}

// Recall, precision and IoU on a small fixed set of every family, at both reference sizes.
TEST(Pipeline, AccuracyOnAFixedSet) {
  eval::SegmentationScore total;
  int objects_in_empty = 0;
  for (int width : {640, 160})
    for (const auto& name : sim::family_names())
      for (int index = 0; index < 3; ++index) {
        const sim::Family family = sim::family_from_name(name);
        const Frame f = make_frame(family, 500 + width, index * 13, false, width);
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

// A ball shows its near half only: its centre comes from the fitted sphere, not from the box of
// its points (which sits about a third of its radius too close to the camera).
TEST(Pipeline, BallCentreFromTheFittedSphere) {
  Pipeline pipeline;
  double error_sum = 0;
  int balls = 0;
  for (int index = 0; index < 40 && balls < 8; ++index) {
    const Frame f = make_frame(sim::Family::kTabletop, 77, index);
    const SegmentationResult& r = pipeline.segment(f.rendering.depth, f.scene.camera);
    for (const auto& o : f.scene.objects) {
      if (o.type != "sphere" || o.num_valid_pixels < 500) continue;
      const Vec3d centre = o.pose * Vec3d(0, 0, o.dimensions_m.z() / 2);
      double nearest = 1e9;
      const perception::ObjectSegment* found = nullptr;
      for (const auto& s : r.objects)
        if ((s.box_pose.translation() - centre).norm() < nearest) nearest = (s.box_pose.translation() - centre).norm(), found = &s;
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
    Frame f = make_frame(sim::Family::kArticle, 900 + seed, 7 * 12 + seed % 12);  // the pen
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
  const Frame f = make_frame(sim::Family::kTabletop, 7, 2);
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
  const Frame f = make_frame(sim::Family::kClutter, 8, 1);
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

TEST(Pipeline, EstimatesAnUnknownCameraPose) {
  const Frame f = make_frame(sim::Family::kTabletop, 9, 0);
  Camera camera = f.scene.camera;
  const Pose truth = *camera.T_base_camera;
  camera.T_base_camera.reset();
  Pipeline pipeline;
  const SegmentationResult& r = pipeline.segment(f.rendering.depth, camera);
  ASSERT_TRUE(r.pose_estimated);
  ASSERT_TRUE(r.plane.found);
  // The estimated up direction, seen from the camera, is the true one.
  const Vec3d up_true = truth.linear().transpose() * Vec3d::UnitZ();
  const Vec3d up_estimated = r.T_base_camera.linear().transpose() * Vec3d::UnitZ();
  EXPECT_LT(std::acos(std::clamp(up_true.dot(up_estimated), -1.0, 1.0)) * 180 / M_PI, 1.0);
  // The camera's height above the table is kept (the frame's origin is on the floor when the
  // floor is the dominant plane, else on the table).
  EXPECT_NEAR(r.T_base_camera.translation().z() - r.plane.height_m, truth.translation().z() - f.scene.support.height_m,
              0.005);
  int true_objects = 0;
  for (const auto& o : f.scene.objects) true_objects += o.num_valid_pixels >= 200;
  EXPECT_GE(int(r.objects.size()), true_objects);
}

TEST(Pipeline, EmptyAndDegenerateFrames) {
  const Frame f = make_frame(sim::Family::kTabletop, 10, 0);
  const Camera& camera = f.scene.camera;
  const int w = camera.intrinsics.width, h = camera.intrinsics.height;
  Pipeline pipeline;
  // All invalid: a result that says why, no objects.
  const auto& empty = pipeline.segment(DepthImage::from_uint16(w, h, std::vector<std::uint16_t>(w * h, 0), 0.001), camera);
  EXPECT_FALSE(empty.plane.found);
  EXPECT_NE(empty.plane.reason.find("no valid depth"), std::string::npos);
  EXPECT_TRUE(empty.objects.empty());
  // No table: nothing but the floor (below the search space) and walls.
  const Frame none = make_frame(sim::Family::kNoTable, 10, 0);
  const auto& r = pipeline.segment(none.rendering.depth, none.scene.camera);
  EXPECT_FALSE(r.plane.found);
  EXPECT_TRUE(r.objects.empty());
  // Depth in the wrong unit: metres read as millimetres.
  std::vector<std::uint16_t> raw = f.rendering.depth.uint16_data();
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

}  // namespace
}  // namespace tablegrasp
