#pragma once
// Euclidean clustering on the image grid: a union-find pass joins each candidate pixel with the
// candidates in a small forward window of image neighbours whose 3D distance is within the
// tolerance. On an organized cloud this finds what a kd-tree Euclidean clustering finds (points
// within the tolerance are image neighbours) at a fraction of the cost.
#include <cstdint>
#include <utility>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/thread_pool.hpp"

namespace tablegrasp::perception {

class OrganizedClustering {
 public:
  struct Tolerance {
    double base_m = 0.01;    // fixed part
    double per_m2 = 0.0;     // times depth squared: sensor noise and disparity steps
    double per_pixel = 0.0;  // times the pixel footprint (depth / focal length) and the pixel distance
    double focal_px = 525.0;
    // The distance within which two points `pixels` apart in the image join, at the nearer one's
    // depth z (the formula below; cluster() evaluates it in float).
    double limit_m(double z, double pixels) const { return base_m + z * (per_m2 * z + per_pixel * pixels / focal_px); }
  };
  // Optional: the candidates' heights above a horizontal plane, for faces seen at a grazing angle.
  // A horizontal face (an object's top) seen from above at a slant has neighbouring pixels that lie
  // farther apart than the pixel footprint along the line of sight: by the slant, the ray's length
  // over its height above the face (4 for a top seen 14 degrees from the horizontal, whose rows a
  // 160x120 image would cut apart). Two neighbours beyond the tolerance are on one horizontal face
  // when their heights agree within base_m, the face goes on evenly beyond one of them (the pixel
  // one more step out at that height, the two steps differing by at most kUnevenStep of the step:
  // what lies a little lower behind a top, or a wall face beyond it, jumps), and their distance,
  // its part along the horizontal line of sight shrunk by the slant (at most kMaxSlant), is within
  // the tolerance. Side by side (across the line of sight) nothing changes.
  struct HorizontalFaces {
    const float* height_m = nullptr;  // per pixel, above the plane
    Vec3f up = Vec3f::UnitZ();        // the plane's unit normal
    Vec3f viewpoint = Vec3f::Zero();  // camera centre, in the cloud's frame
    float viewpoint_height_m = 0.0f;  // its height above the plane
  };
  static constexpr float kMaxSlant = 6.0f;     // 9.6 degrees from the horizontal
  static constexpr float kUnevenStep = 0.25f;  // two steps along a face differ by at most this share
  // `mask[i]` != 0 marks candidates. Two neighbours join when their distance is at most the
  // tolerance, evaluated at the nearer one's depth z:
  //   base_m + per_m2 z^2 + per_pixel (z / focal_px) pixel_distance.
  // The last term lets surfaces seen obliquely (whose neighbouring pixels lie far apart) hold
  // together at any resolution. Clusters of at least `min_points` pixels are written
  // to `clusters` (pixel indices in row order), ordered by their first pixel in row order, and
  // their number is returned: the entries after them are spare buffers, kept for the next frame.
  // `window_px`: neighbours up to this many pixels away are compared (>= 1). With `faces`, also
  // the horizontal-face rule above. With a pool, the pair tests run in bands on its threads; the
  // clusters are the same.
  int cluster(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask, const Tolerance& tolerance,
              int min_points, int window_px, std::vector<std::vector<int>>& clusters,
              const HorizontalFaces* faces = nullptr, ThreadPool* pool = nullptr);

 private:
  static constexpr int kBlock = 8;              // pixels per side of the border pass's blocks
  static constexpr int kMaxBorderWindowPx = 8;  // the border pass looks at most this far
  static_assert(kBlock >= kMaxBorderWindowPx, "a border window reaches no further than one block around");
  static constexpr int kNoCluster = -1, kSeveralClusters = -2;
  static constexpr int kMinMembersPerBand = 2000;  // fewer candidates are not worth a second thread
  static bool on_one_horizontal_face(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask,
                                     const HorizontalFaces& faces, float base, float limit, int i, int j);
  std::vector<int> parent_, first_root_, slot_, members_, roots_;
  std::vector<std::vector<std::pair<int, int>>> pairs_;  // per band: pairs to join after the bands
  std::vector<int> block_label_;  // per block: kNoCluster, the one cluster its candidates are in, or kSeveralClusters
  std::vector<std::uint8_t> block_quiet_;  // per block: 1 when it and the 8 around it hold one cluster at most
  std::vector<float> pixel_distance_;      // sqrt(du^2 + dv^2) over the forward window
};

}  // namespace tablegrasp::perception
