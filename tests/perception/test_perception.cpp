#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "common/point_kd_tree.hpp"
#include "common/scenes.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/perception/clustering.hpp"
#include "tablegrasp/perception/normals.hpp"
#include "tablegrasp/perception/plane.hpp"
#include "tablegrasp/perception/support_plane.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp {
namespace {

using perception::NormalEstimator;
using perception::NormalParams;
using perception::OrganizedClustering;

using test::render_scene;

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
    const auto f = render_scene(sim::Family::kTabletop, seed, 0, true);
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
  const auto f = render_scene(sim::Family::kSingle, 3, 0, true);
  OrganizedCloud cloud;
  back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
  NormalParams params;
  params.stride_px = 1;
  params.depth_dependent_window = false;
  params.max_hole_fraction = 0;  // the article's windows: no pixel without depth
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

TEST(Normals, KeptThroughScatteredHolesButNeverAcrossJumps) {
  // A table seen from above with half a percent of its pixels lost at random (Kinect speckle,
  // stereo holes): counted as breaks, they leave about half the table without normals.
  const auto f = render_scene(sim::Family::kSingle, 3, 0, true);
  OrganizedCloud cloud;
  back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pixel(0, cloud.size() - 1);
  for (int k = 0; k < cloud.size() / 200; ++k) {
    const int i = pixel(rng);
    cloud.points[i] = Vec3f::Constant(NAN);
    cloud.depth_m[i] = NAN;
  }
  const auto normals_with = [&](double max_hole_fraction) {
    NormalParams params;
    params.stride_px = 1;
    params.depth_dependent_window = false;
    params.max_hole_fraction = max_hole_fraction;
    std::vector<Vec3f> normals;
    std::vector<std::uint8_t> facing;
    NormalEstimator(params).compute(cloud, Vec3f::UnitZ(), 0.9f, normals, facing);
    return normals;
  };
  const std::vector<Vec3f> strict = normals_with(0.0), tolerant = normals_with(0.1);
  const int r = NormalParams().smoothing_radius_px;
  const double factor = NormalParams().max_depth_change_factor;
  int strict_table = 0, tolerant_table = 0;
  std::vector<double> errors;
  for (int v = r; v < cloud.height - r; ++v)
    for (int u = r; u < cloud.width - r; ++u) {
      const int i = v * cloud.width + u;
      if (f.rendering.labels[i] != sim::kLabelSupport) continue;
      strict_table += strict[i] == strict[i];
      if (!(tolerant[i] == tolerant[i])) continue;
      ++tolerant_table;
      errors.push_back(angle_deg(tolerant[i], Vec3f::UnitZ()));
      // No depth jump between valid neighbours anywhere in the window, and few holes.
      int holes = 0;
      for (int dv = -r; dv < r; ++dv)
        for (int du = -r; du < r; ++du) {
          const int j = (v + dv) * cloud.width + u + du;
          const float z = cloud.depth_m[j], zr = cloud.depth_m[j + 1], zd = cloud.depth_m[j + cloud.width];
          const double limit = factor * z + 1e-6;
          ASSERT_FALSE(z == z && zr == zr && std::abs(zr - z) > limit);
          ASSERT_FALSE(z == z && zd == zd && std::abs(zd - z) > limit);
          holes += !(z == z && zr == zr && zd == zd);
        }
      ASSERT_LE(holes, 0.1 * 4 * r * r);
    }
  // Most of the table keeps its normals, and they are right.
  EXPECT_GT(tolerant_table, 1.5 * strict_table);
  ASSERT_GT(errors.size(), 1000u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1.0);
}

TEST(Normals, KeptOnTheGridTurnedAndWrittenOutAsTheFullOutput) {
  // The pipeline keeps the normals on their grid, turns them into the pose it finds, and writes
  // them per pixel only when asked: the same values as computing them in that frame's cloud.
  const auto f = render_scene(sim::Family::kClutter, 4, 0, false);
  OrganizedCloud cloud;
  back_project(f.rendering.depth, f.scene.camera.intrinsics, Pose::Identity(), cloud);
  const Eigen::Matrix3f R = f.scene.camera.T_base_camera->linear().cast<float>();
  const float min_cos = 0.95f;
  for (int stride : {1, 2, 3}) {
    NormalParams params;
    params.stride_px = stride;
    NormalEstimator estimator(params);
    std::vector<Vec3f> full, written;
    std::vector<std::uint8_t> full_facing, facing;
    estimator.compute(cloud, -Vec3f::UnitY(), min_cos, full, full_facing, f.scene.camera.intrinsics.fx);
    estimator.compute(cloud, -Vec3f::UnitY(), min_cos, facing, f.scene.camera.intrinsics.fx);
    EXPECT_EQ(facing, full_facing);
    estimator.write_normals(cloud, written);
    const auto same_or_both_nan = [](const Vec3f& a, const Vec3f& b) { return a == b || (a != a && b != b); };
    ASSERT_EQ(written.size(), full.size());
    EXPECT_TRUE(std::equal(full.begin(), full.end(), written.begin(), same_or_both_nan)) << "stride " << stride;

    estimator.turn(R, min_cos, cloud, facing);
    estimator.write_normals(cloud, written);
    int horizontal = 0;
    for (std::size_t i = 0; i < full.size(); ++i) {
      if (!(full[i] == full[i])) {
        ASSERT_EQ(facing[i], full_facing[i]);  // kNoNormal, or 0 without depth
        ASSERT_FALSE(written[i] == written[i]);
        continue;
      }
      const Vec3f turned = R * full[i];
      ASSERT_EQ(written[i], turned);
      ASSERT_EQ(facing[i], turned.z() >= min_cos ? perception::kFacing : 0);
      horizontal += facing[i] == perception::kFacing;
    }
    EXPECT_GT(horizontal, cloud.size() / 10) << "stride " << stride;  // the table, seen in the base frame
  }
  // Another frame's size is refused.
  NormalEstimator estimator{NormalParams{}};
  std::vector<Vec3f> normals;
  std::vector<std::uint8_t> facing;
  EXPECT_THROW(estimator.write_normals(cloud, normals), InvalidArgument);
  estimator.compute(cloud, Vec3f::UnitZ(), min_cos, facing);
  OrganizedCloud smaller;
  smaller.width = cloud.width / 2;
  smaller.height = cloud.height;
  EXPECT_NE(test::error_of([&] { estimator.turn(R, min_cos, smaller, facing); }).find("normals were computed for"),
            std::string::npos);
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
  p = NormalParams();
  p.max_hole_fraction = 0.9;
  EXPECT_THROW(NormalEstimator{p}, InvalidArgument);
  p.max_hole_fraction = NAN;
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
    const auto f = render_scene(seed % 2 ? sim::Family::kClutter : sim::Family::kTabletop, 40 + seed, 0);
    OrganizedCloud cloud;
    back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
    std::vector<std::uint8_t> mask(cloud.size(), 0);
    for (int i = 0; i < cloud.size(); ++i) mask[i] = cloud.valid(i) && f.rendering.labels[i] >= sim::kFirstObjectLabel;
    const OrganizedClustering::Tolerance tol{0.008, 0.003, 0.0, 525.0};
    const std::vector<int> reference = kdtree_clusters(cloud, mask, tol);
    std::map<int, int> reference_size;
    for (int i = 0; i < cloud.size(); ++i)
      if (reference[i] >= 0) ++reference_size[reference[i]];
    // The default window (1, written out for the image's inside) and a wider one.
    for (const int window : {1, 2}) {
      std::vector<std::vector<int>> clusters;
      OrganizedClustering clustering;
      clusters.resize(clustering.cluster(cloud, mask, tol, 1, window, clusters));
      // Each organized cluster lies inside one reference cluster, and the reference clusters of 20
      // points or more are each one organized cluster.
      std::map<int, std::set<int>> organized_of_reference;
      for (std::size_t c = 0; c < clusters.size(); ++c) {
        std::set<int> refs;
        for (int i : clusters[c]) refs.insert(reference[i]), organized_of_reference[reference[i]].insert(int(c));
        EXPECT_EQ(refs.size(), 1u) << "an organized cluster spans two Euclidean clusters (window " << window << ")";
      }
      for (const auto& [ref, size] : reference_size) {
        if (size >= 20) {
          EXPECT_EQ(organized_of_reference[ref].size(), 1u)
              << "seed " << seed << ", window " << window << " split a cluster of " << size;
        }
      }
    }
  }
}

// On a pool the members are split into bands whose pairs across the bands are joined afterwards:
// the clusters are the very same, on crowded and stacked tables (objects touching across bands).
TEST(Clustering, SameClustersWhateverTheThreadCount) {
  int clusters_seen = 0;
  for (const auto family : {sim::Family::kCrowded, sim::Family::kStacked}) {
    const auto f = render_scene(family, 3, 1);
    OrganizedCloud cloud;
    back_project(f.rendering.depth, f.scene.camera.intrinsics, *f.scene.camera.T_base_camera, cloud);
    std::vector<std::uint8_t> mask(cloud.size(), 0);
    std::vector<float> height(cloud.size(), NAN);
    for (int i = 0; i < cloud.size(); ++i) {
      mask[i] = cloud.valid(i) && f.rendering.labels[i] >= sim::kFirstObjectLabel;
      height[i] = cloud.points[i].z();
    }
    const OrganizedClustering::Tolerance tol{0.006, 0.003, 1.5, 525.0};
    const OrganizedClustering::HorizontalFaces faces{height.data(), Vec3f::UnitZ(), cloud.viewpoint.cast<float>(),
                                                     float(cloud.viewpoint.z())};
    for (const int window : {1, 2}) {
      std::vector<std::vector<int>> one, many;
      OrganizedClustering clustering;
      const int found = clustering.cluster(cloud, mask, tol, 10, window, one, &faces);
      ASSERT_GT(found, 1);
      clusters_seen += found;
      for (const int threads : {2, 3, 7}) {
        ThreadPool pool(threads);
        ASSERT_EQ(clustering.cluster(cloud, mask, tol, 10, window, many, &faces, &pool), found) << threads;
        for (int c = 0; c < found; ++c) EXPECT_EQ(many[std::size_t(c)], one[std::size_t(c)]) << threads << " threads";
      }
    }
  }
  EXPECT_GT(clusters_seen, 10);
}

// Horizontal rectangles seen at 160x120 from 0.3 m above the first, about 1 m away: the rays'
// nearest hits, with the mask and the heights above z = 0.
struct GrazingTops {
  struct Top {
    float x0, x1, y0, y1, z;  // base frame, metres
  };
  static constexpr float kTop_m = 0.93f, kCamera_m = 1.23f, kFocal_px = 131.25f;
  OrganizedCloud cloud;
  std::vector<std::uint8_t> mask;
  std::vector<float> height;
  explicit GrazingTops(const std::vector<Top>& tops) {
    const int W = 160, H = 120;
    const Vec3f camera(0.0f, 0.0f, kCamera_m), forward = Vec3f(1.0f, 0.0f, kTop_m - kCamera_m).normalized();
    const Vec3f right(0.0f, -1.0f, 0.0f), down = forward.cross(right);
    cloud.width = W, cloud.height = H, cloud.viewpoint = camera.cast<double>();
    cloud.points.assign(W * H, Vec3f::Constant(NAN));
    cloud.depth_m.assign(W * H, NAN);
    mask.assign(W * H, 0);
    height.assign(W * H, NAN);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const Vec3f ray = right * ((u - 79.5f) / kFocal_px) + down * ((v - 59.5f) / kFocal_px) + forward;
        const int i = v * W + u;
        for (const Top& top : tops) {
          const float depth = (top.z - kCamera_m) / ray.z();  // the ray's optical-axis part is 1
          const Vec3f p = camera + depth * ray;
          if (depth > 0 && !(depth >= cloud.depth_m[i]) && p.x() >= top.x0 && p.x() <= top.x1 && p.y() >= top.y0 &&
              p.y() <= top.y1)
            cloud.points[i] = p, cloud.depth_m[i] = depth, mask[i] = 1, height[i] = p.z();
        }
      }
  }
  int clusters(bool with_faces) {
    const OrganizedClustering::Tolerance tol{0.006, 0.003, 1.5, kFocal_px};  // the defaults
    const OrganizedClustering::HorizontalFaces faces{height.data(), Vec3f::UnitZ(), cloud.viewpoint.cast<float>(),
                                                     kCamera_m};
    std::vector<std::vector<int>> found;
    OrganizedClustering clustering;
    return clustering.cluster(cloud, mask, tol, 1, 1, found, with_faces ? &faces : nullptr);
  }
};

TEST(Clustering, AHorizontalFaceSeenAtAGrazingAngleStaysOneButEndsWhereItsStepsJump) {
  // A 20 cm deep top, slant 3.4: its rows lie 26 mm apart, beyond the tolerance (20 mm at 1 m).
  GrazingTops top({{0.9f, 1.1f, -0.04f, 0.04f, GrazingTops::kTop_m}});
  EXPECT_GT(top.clusters(false), 1) << "the plain tolerance keeps the rows together: the test shows nothing";
  EXPECT_EQ(top.clusters(true), 1);
  // A second top right behind it, 5 mm lower (within the height tolerance): the step across from
  // the first to it (54 mm) is no step along one face (34 mm there).
  GrazingTops two({{0.9f, 1.1f, -0.04f, 0.04f, GrazingTops::kTop_m}, {1.1f, 1.3f, -0.04f, 0.04f, 0.925f}});
  EXPECT_EQ(two.clusters(true), 2);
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
  // How far inside: the least distance to an edge's line, less the margin; negative outside.
  EXPECT_NEAR(inside.depth({0.5, 0.5}), 0.4, 1e-12);
  EXPECT_NEAR(inside.depth({0.05, 0.5}), -0.05, 1e-12);
  EXPECT_NEAR(outside.depth({1.5, 0.5}), -0.4, 1e-12);
  EXPECT_LT(perception::ConvexRegion().depth({0.0, 0.0}), -1e300);
}

// contains() answers from its inscribed box first; that must never change the answer of the
// edges' tests, least of all just inside and just outside an edge. Tables far from the base, thin
// slivers, open edges and regions shrunk to nothing included.
TEST(Plane, ConvexRegionAgreesWithItsEdgesEverywhere) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int inside = 0, asked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2d centre(50.0 * (unit(rng) - 0.5) * (trial % 4 == 0 ? 100.0 : 1.0), 50.0 * (unit(rng) - 0.5));
    const Vec2d size(0.01 + 2.0 * unit(rng), trial % 5 == 0 ? 1e-3 : 0.01 + 2.0 * unit(rng));
    std::vector<Vec2d> points;
    for (int k = 0; k < 3 + trial % 20; ++k)
      points.emplace_back(centre + Vec2d(size.x() * unit(rng), size.y() * unit(rng)));
    const std::vector<Vec2d> hull = perception::convex_hull(points);
    if (hull.size() < 3) continue;
    std::vector<std::uint8_t> open(hull.size(), 0);
    if (trial % 3 == 0) open[std::size_t(trial) % hull.size()] = 1;
    const double margin = (unit(rng) - 0.3) * 0.5 * size.minCoeff();
    const perception::ConvexRegion region(hull, margin, open);
    // Random points round the hull, and points a hair inside and outside each edge's line.
    std::vector<Vec2d> probes;
    for (int k = 0; k < 300; ++k)
      probes.emplace_back(centre + Vec2d((1.4 * unit(rng) - 0.2) * size.x(), (1.4 * unit(rng) - 0.2) * size.y()));
    for (std::size_t e = 0; e < hull.size(); ++e) {
      const Vec2d a = hull[e], b = hull[(e + 1) % hull.size()], along = b - a;
      const Vec2d inward = Vec2d(-along.y(), along.x()).normalized();
      for (const double t : {0.25, 0.5, 0.75})
        for (const double off : {-1e-12, 0.0, 1e-12}) probes.emplace_back(a + t * along + (margin + off) * inward);
    }
    for (const Vec2d& p : probes) {
      const bool by_edges = region.depth(p) >= 0.0;
      ASSERT_EQ(region.contains(p), by_edges) << "trial " << trial << " at " << p.transpose();
      inside += by_edges, ++asked;
    }
  }
  EXPECT_GT(inside, asked / 10);  // both answers asked often
  EXPECT_LT(inside, asked * 9 / 10);
  // Assigned again from too few points, a region contains nothing: no box is left over.
  perception::ConvexRegion reused(perception::convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}}), 0.1);
  ASSERT_TRUE(reused.contains({0.5, 0.5}));
  reused.assign({{0, 0}, {1, 1}}, 0.1);
  EXPECT_FALSE(reused.contains({0.5, 0.5}));
}

// min_inliers counts at 640 x 480: a surface covers a sixteenth of those pixels at 160 x 120.
TEST(SupportPlane, MinimumInliersScaleWithTheImage) {
  perception::SupportPlaneParams p;
  EXPECT_EQ(p.min_inliers_for(640 * 480), 60);
  EXPECT_EQ(p.min_inliers_for(1280 * 960), 240);
  EXPECT_EQ(p.min_inliers_for(320 * 240), 15);
  EXPECT_EQ(p.min_inliers_for(160 * 120), perception::SupportPlaneParams::kMinScaledInliers);  // not 4
  p.min_inliers = 5;  // below the floor: taken as it is
  EXPECT_EQ(p.min_inliers_for(160 * 120), 5);
  EXPECT_EQ(p.min_inliers_for(640 * 480), 5);
  p.min_inliers = std::numeric_limits<int>::max();  // absurd, but it does not wrap on a larger image
  EXPECT_EQ(p.min_inliers_for(1280 * 960), std::numeric_limits<int>::max());
}

// ---- the pipeline ------------------------------------------------------------------------

}  // namespace
}  // namespace tablegrasp
