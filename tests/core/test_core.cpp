#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/thread_pool.hpp"

namespace tablegrasp {
namespace {

CameraIntrinsics kinect(int w = 640, int h = 480) {
  return {w, h, 525.0 * w / 640, 525.0 * w / 640, (w - 1) / 2.0, (h - 1) / 2.0};
}

Pose looking_down(double height, double pitch) {
  // Optical z forward-down, x right (= -y base), y down.
  Pose T = Pose::Identity();
  const Vec3d z(std::cos(pitch), 0, -std::sin(pitch)), x(0, -1, 0);
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = Vec3d(0.1, 0.2, height);
  return T;
}

TEST(BackProjection, PixelAtKnownDepthLandsAtKnownBasePoint) {
  const CameraIntrinsics k = kinect();
  std::vector<std::uint16_t> raw(k.width * k.height, 0);
  const int u = 500, v = 100;
  raw[v * k.width + u] = 1500;  // 1.5 m
  raw[0] = 800;
  const DepthImage depth = DepthImage::from_uint16(k.width, k.height, raw, 0.001);
  const Pose T = looking_down(1.4, 0.7);
  OrganizedCloud cloud;
  back_project(depth, k, T, cloud);
  EXPECT_EQ(cloud.num_valid, 2);
  const Vec3d p_cam(1.5 * (u - k.cx) / k.fx, 1.5 * (v - k.cy) / k.fy, 1.5);
  const Vec3d expected = T * p_cam;
  EXPECT_LT((cloud.points[v * k.width + u].cast<double>() - expected).norm(), 1e-5);
  EXPECT_FLOAT_EQ(cloud.depth_m[v * k.width + u], 1.5f);
  EXPECT_FALSE(cloud.valid(1));
  EXPECT_TRUE(std::isnan(cloud.points[1].x()));
  EXPECT_LT((cloud.viewpoint - T.translation()).norm(), 1e-12);
}

TEST(BackProjection, FloatDepthAndTumScale) {
  const CameraIntrinsics k = kinect(160, 120);
  std::vector<float> metres(k.width * k.height, 2.0f);
  metres[3] = 0.0f;
  metres[4] = std::nanf("");
  OrganizedCloud cloud;
  back_project(DepthImage::from_float(k.width, k.height, metres), k, Pose::Identity(), cloud);
  EXPECT_EQ(cloud.num_valid, k.width * k.height - 2);
  // TUM RGB-D: 5000 units per metre.
  std::vector<std::uint16_t> raw(k.width * k.height, 5000);
  back_project(DepthImage::from_uint16(k.width, k.height, raw, 0.0002), k, Pose::Identity(), cloud);
  EXPECT_NEAR(cloud.depth_m[10], 1.0f, 1e-6);
}

TEST(BackProjection, ReusesBuffers) {
  const CameraIntrinsics k = kinect(160, 120);
  const DepthImage depth =
      DepthImage::from_uint16(k.width, k.height, std::vector<std::uint16_t>(k.width * k.height, 1000), 0.001);
  OrganizedCloud cloud;
  back_project(depth, k, Pose::Identity(), cloud);
  const Vec3f* before = cloud.points.data();
  back_project(depth, k, Pose::Identity(), cloud);
  EXPECT_EQ(before, cloud.points.data());
}

TEST(BackProjection, RejectsMismatchedSizeAndNonRigidPose) {
  const CameraIntrinsics k = kinect(160, 120);
  const DepthImage depth = DepthImage::from_uint16(80, 60, std::vector<std::uint16_t>(80 * 60, 1000), 0.001);
  OrganizedCloud cloud;
  EXPECT_THROW(back_project(depth, k, Pose::Identity(), cloud), InvalidArgument);
  const DepthImage right = DepthImage::from_uint16(160, 120, std::vector<std::uint16_t>(160 * 120, 1000), 0.001);
  Pose scaled = Pose::Identity();
  scaled.linear() *= 1.1;
  EXPECT_THROW(back_project(right, k, scaled, cloud), InvalidArgument);
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(back_project(right, k, nan_pose, cloud), InvalidArgument);
  Pose mirrored = Pose::Identity();
  mirrored.linear()(0, 0) = -1;
  EXPECT_THROW(check_rigid(mirrored, "pose"), InvalidArgument);
}

TEST(ThreadPool, LargestFirstOrdersBySizeThenIndex) {
  const std::vector<int> sizes = {3, 9, 3, 0, 9, 5};
  std::vector<int> order = {42};  // whatever it held is replaced
  largest_first(
      int(sizes.size()), [&](int k) { return sizes[std::size_t(k)]; }, order);
  EXPECT_EQ(order, (std::vector<int>{1, 4, 5, 0, 2, 3}));
  largest_first(
      0, [&](int k) { return sizes[std::size_t(k)]; }, order);
  EXPECT_TRUE(order.empty());
}

TEST(ThreadPool, RunsEveryTaskOnceAndPassesErrorsOn) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int count : {0, 1, 2, 3, 17, 1000}) {
      std::vector<std::atomic<int>> runs(std::size_t(count) + 1);
      for (int round = 0; round < 3; ++round) pool.run(count, [&](int k) { runs[std::size_t(k)]++; });
      for (int k = 0; k < count; ++k) EXPECT_EQ(runs[std::size_t(k)].load(), 3) << threads << " threads, task " << k;
      EXPECT_EQ(runs[std::size_t(count)].load(), 0);
    }
    // A task's error comes out of run, after the others; the pool goes on working.
    std::atomic<int> done{0};
    EXPECT_THROW(pool.run(50,
                          [&](int k) {
                            if (k == 7) throw InvalidArgument("task 7");
                            ++done;
                          }),
                 InvalidArgument);
    EXPECT_EQ(done.load(), 49);
    pool.run(10, [&](int) { ++done; });
    EXPECT_EQ(done.load(), 59);
  }
  EXPECT_GE(ThreadPool(0).size(), 1);  // every core
  EXPECT_THROW(ThreadPool(-1), InvalidArgument);
  EXPECT_THROW(ThreadPool(ThreadPool::kMaxThreads + 1), InvalidArgument);
}

TEST(ThreadPool, RowBandsCoverTheRowsOnceOnAlignedStarts) {
  for (int rows : {1, 7, 120, 481})
    for (int bands : {1, 2, 3, 8})
      for (int align : {1, 4}) {
        int next = 0;
        for (int k = 0; k < bands; ++k) {
          const RowBand b = row_band(rows, bands, k, align);
          EXPECT_EQ(b.begin, next);
          EXPECT_LE(b.begin, b.end);
          if (b.begin < rows) {
            EXPECT_EQ(b.begin % align, 0);
          }
          next = b.end;
        }
        EXPECT_EQ(next, rows) << rows << " rows, " << bands << " bands";
      }
}

TEST(BackProjection, SameCloudOnSeveralThreads) {
  const CameraIntrinsics k = kinect(64, 48);
  std::vector<std::uint16_t> raw(64 * 48);
  for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = i % 13 ? std::uint16_t(700 + i % 300) : 0;
  const DepthImage depth = DepthImage::from_uint16(64, 48, raw, 0.001);
  OrganizedCloud one, three;
  back_project(depth, k, looking_down(1.2, 0.6), one);
  ThreadPool pool(3);
  back_project(depth, k, looking_down(1.2, 0.6), three, &pool);
  EXPECT_EQ(one.num_valid, three.num_valid);
  EXPECT_EQ(one.num_valid, int(raw.size()) - int((raw.size() + 12) / 13));
  for (int i = 0; i < one.size(); ++i)
    EXPECT_TRUE(one.points[std::size_t(i)] == three.points[std::size_t(i)] || !one.valid(i)) << i;
}

TEST(DepthImage, ChecksSizeAndScale) {
  EXPECT_THROW(DepthImage::from_uint16(0, 0, {}, 0.001), InvalidArgument);
  EXPECT_THROW(DepthImage::from_uint16(4, 4, std::vector<std::uint16_t>(15), 0.001), InvalidArgument);
  EXPECT_THROW(DepthImage::from_uint16(4, 4, std::vector<std::uint16_t>(16), 0.0), InvalidArgument);
  EXPECT_THROW(DepthImage::from_uint16(4, 4, std::vector<std::uint16_t>(16), std::nan("")), InvalidArgument);
  EXPECT_THROW(DepthImage::from_float(4, 3, std::vector<float>(16)), InvalidArgument);
  const DepthImage d = DepthImage::from_uint16(2, 2, {0, 1000, 2000, 3000}, 0.001);
  const DepthStats s = depth_stats(d);
  EXPECT_EQ(s.num_valid, 3);
  EXPECT_NEAR(s.min_m, 1.0, 1e-9);
  EXPECT_NEAR(s.max_m, 3.0, 1e-9);
  EXPECT_NEAR(s.valid_fraction(), 0.75, 1e-12);
}

TEST(DepthImage, ViewsReadTheCallersPixelsWithTheSameChecks) {
  std::vector<std::uint16_t> raw{0, 1000, 2000, 65535, 1, 7};
  const DepthImage owned = DepthImage::from_uint16(3, 2, raw, 0.001);
  const DepthImage viewed = DepthImage::view_uint16(3, 2, raw, 0.001);
  EXPECT_EQ(viewed.uint16_data().data(), raw.data());  // no copy
  for (int i = 0; i < 6; ++i) {
    if (i == 0)
      EXPECT_TRUE(std::isnan(viewed.depth_m(i)));
    else
      EXPECT_EQ(viewed.depth_m(i), owned.depth_m(i));
  }
  const DepthImage copy = owned;  // an owning copy reads its own pixels
  EXPECT_NE(copy.uint16_data().data(), owned.uint16_data().data());
  EXPECT_EQ(copy.depth_m(2), owned.depth_m(2));
  const std::vector<float> metres{0.5f, 0.0f, NAN, -1.0f};
  const DepthImage f = DepthImage::view_float(2, 2, metres);
  EXPECT_EQ(f.float_data().data(), metres.data());
  EXPECT_EQ(f.depth_m(0), 0.5f);
  EXPECT_TRUE(std::isnan(f.depth_m(1)) && std::isnan(f.depth_m(2)) && std::isnan(f.depth_m(3)));
  EXPECT_TRUE(f.uint16_data().empty());
  EXPECT_THROW(DepthImage::view_uint16(4, 2, raw, 0.001), InvalidArgument);
  EXPECT_THROW(DepthImage::view_uint16(3, 2, raw, 0.0), InvalidArgument);
  EXPECT_THROW(DepthImage::view_float(0, 2, metres), InvalidArgument);
}

TEST(Pose, FromMatrixChecksRigidity) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M(0, 3) = 1.5;
  EXPECT_EQ(pose_from_matrix(M, "T").translation().x(), 1.5);
  M(3, 0) = 0.1;
  EXPECT_THROW(pose_from_matrix(M, "T"), InvalidArgument);
  M = 2 * Eigen::Matrix4d::Identity();
  M(3, 3) = 1;
  EXPECT_THROW(pose_from_matrix(M, "T"), InvalidArgument);
  M(0, 0) = NAN;
  EXPECT_THROW(pose_from_matrix(M, "T"), InvalidArgument);
}

TEST(Camera, Validation) {
  Camera c;
  c.intrinsics = kinect();
  EXPECT_NO_THROW(c.validate());
  c.intrinsics.fx = 0;
  EXPECT_THROW(c.validate(), InvalidArgument);
  c.intrinsics = kinect();
  c.intrinsics.width = 0;
  EXPECT_THROW(c.validate(), InvalidArgument);
  c.intrinsics = kinect();
  c.intrinsics.cy = std::nan("");
  EXPECT_THROW(c.validate(), InvalidArgument);
  c.intrinsics = kinect();
  c.depth_scale_m = -1;
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(Pose, MakePoseChecksTheQuaternion) {
  EXPECT_NO_THROW(make_pose(Vec3d(1, 2, 3), Eigen::Vector4d(1, 0, 0, 0), "p"));
  EXPECT_THROW(make_pose(Vec3d(1, 2, 3), Eigen::Vector4d(2, 0, 0, 0), "p"), InvalidArgument);
  EXPECT_THROW(make_pose(Vec3d(1, 2, std::nan("")), Eigen::Vector4d(1, 0, 0, 0), "p"), InvalidArgument);
  try {
    make_pose(Vec3d::Zero(), Eigen::Vector4d(0, 0, 0, 0), "camera.T_base_camera");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("camera.T_base_camera"), std::string::npos);
  }
}

// The four-lane helpers the per-pixel loops are built from (normals, plane heights, objects).
TEST(Lanes, TransposeSquareRootBitsCountsAndInterleaving) {
  using detail::FloatLanes;
  FloatLanes a = {0, 1, 2, 3}, b = {4, 5, 6, 7}, c = {8, 9, 10, 11}, d = {12, 13, 14, 15};
  detail::transpose(a, b, c, d);
  const FloatLanes rows[4] = {a, b, c, d};
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(rows[j][k], float(4 * k + j));

  const FloatLanes v = {2.0f, 0.3f, 1e-20f, 12345.678f};
  const FloatLanes root = detail::square_root(v);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(root[k], std::sqrt(v[k]));  // correctly rounded, as the scalar one

  EXPECT_EQ(detail::lane_bits(v > 1.0f), 0b1001);
  EXPECT_EQ(detail::lane_bits(v < 0.0f), 0);
  EXPECT_EQ(detail::count_true(v > 1.0f), 2);
  EXPECT_EQ(detail::count_true(v < 0.0f), 0);
  EXPECT_EQ(detail::count_true(v > 0.0f), 4);
  EXPECT_EQ(detail::count_true(v == 0.3f), 1);

  float packed[12];
  for (int i = 0; i < 12; ++i) packed[i] = float(i);
  FloatLanes x, y, z;
  detail::load_interleaved(packed, x, y, z);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(x[k], float(3 * k));
    EXPECT_EQ(y[k], float(3 * k + 1));
    EXPECT_EQ(z[k], float(3 * k + 2));
  }
  float again[12];
  detail::store_interleaved(again, x, y, z);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(again[i], packed[i]);
}

// The grasp planner's width scan: extremes of the offsets in the slab, the others standing in as 0.
TEST(Lanes, MinimumMaximumAndMasked) {
  using detail::FloatLanes, detail::IntLanes;
  const FloatLanes a = {-1.5f, 2.0f, 0.25f, -3.0f}, b = {1.0f, -2.0f, 0.5f, -4.0f};
  const FloatLanes low = detail::minimum(a, b), high = detail::maximum(a, b);
  const IntLanes mask = {-1, 0, -1, 0};
  const FloatLanes kept = detail::masked(mask, a);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(low[k], std::min(a[k], b[k]));
    EXPECT_EQ(high[k], std::max(a[k], b[k]));
    EXPECT_EQ(kept[k], mask[k] ? a[k] : 0.0f);
  }
  // Negated where the mask holds, bit for bit as unary minus (signed zeros and NaN included).
  const FloatLanes signs = {0.0f, -0.0f, std::numeric_limits<float>::quiet_NaN(), -2.5f};
  for (const IntLanes& where : {IntLanes{-1, -1, -1, -1}, IntLanes{0, -1, 0, -1}}) {
    const FloatLanes flipped = detail::negate_where(where, signs);
    for (int k = 0; k < 4; ++k) {
      const float got = flipped[k], expected = where[k] ? -signs[k] : signs[k];
      EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << k;
    }
  }
}

// The normals' tangents in integer units: to the nearest, ties to even, as adding and taking away
// 1.5 * 2^23 rounds, up to the largest unit count 2^22.
TEST(Lanes, RoundToIntIsNearestTiesToEven) {
  using detail::FloatLanes;
  const float shift = 12582912.0f;
  const FloatLanes values[] = {{0.5f, 1.5f, 2.5f, -0.5f},
                               {-1.5f, -2.5f, 0.49999997f, -0.49999997f},
                               {4194304.0f, -4194304.0f, 4194303.5f, -4194302.5f},
                               {123.456f, -98765.4321f, 0.0f, -0.0f}};
  for (const FloatLanes& v : values) {
    const detail::IntLanes rounded = detail::round_to_int(v);
    for (int k = 0; k < 4; ++k) {
      volatile float up = v[k] + shift;  // rounded to an integer here, not folded away
      EXPECT_EQ(rounded[k], int(up - shift)) << v[k];
      EXPECT_EQ(rounded[k], int(std::nearbyint(v[k]))) << v[k];
    }
  }
}

TEST(Lanes, KeptIndicesArePackedInOrderForEveryPattern) {
  for (int bits = 0; bits < 16; ++bits) {
    std::int32_t out[4] = {-1, -1, -1, -1};
    const int kept = detail::store_kept_indices(out, 1000, bits);
    std::vector<std::int32_t> expected;
    for (int k = 0; k < 4; ++k)
      if (bits >> k & 1) expected.push_back(1000 + k);
    ASSERT_EQ(kept, int(expected.size())) << "bits " << bits;
    EXPECT_EQ(std::vector<std::int32_t>(out, out + kept), expected) << "bits " << bits;
  }
}

}  // namespace
}  // namespace tablegrasp
