#include "tablegrasp/perception/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/detail/pixels.hpp"

namespace tablegrasp::perception {

// Whether neighbours i and j, beyond `limit` apart, lie on one horizontal face (see HorizontalFaces).
__attribute__((noinline)) bool OrganizedClustering::on_one_horizontal_face(const OrganizedCloud& cloud,
                                                                           const std::vector<std::uint8_t>& mask,
                                                                           const HorizontalFaces& faces, float base,
                                                                           float limit, int i, int j) {
  const int W = cloud.width, H = cloud.height;
  const float h = faces.height_m[i];
  if (!(std::abs(faces.height_m[j] - h) <= base)) return false;
  const Vec3f &p = cloud.points[i], d = cloud.points[j] - p;
  const float distance2 = d.squaredNorm();
  // The face goes on evenly beyond one of the two: one more step out from `from` past `to`.
  const auto goes_on = [&](int from, int to) {
    const int mu = 2 * (to % W) - from % W, mv = 2 * (to / W) - from / W;
    if (mu < 0 || mu >= W || mv < 0 || mv >= H) return false;
    const int m = mv * W + mu;
    const Vec3f &a = cloud.points[from], &b = cloud.points[to];
    return mask[m] && std::abs(faces.height_m[m] - h) <= base &&
           ((cloud.points[m] - b) - (b - a)).squaredNorm() <= kUnevenStep * kUnevenStep * distance2;
  };
  if (!goes_on(i, j) && !goes_on(j, i)) return false;
  // The part along i's horizontal line of sight shrunk by its slant.
  const Vec3f ray = p - faces.viewpoint;
  const Vec3f level = ray - ray.dot(faces.up) * faces.up;
  const float above = faces.viewpoint_height_m - h;  // <= 0: seen from below, no top
  const float slant = above > 0.0f ? std::clamp(ray.norm() / above, 1.0f, kMaxSlant) : 1.0f;
  const float along = level.squaredNorm() > 0.0f ? d.dot(level.normalized()) : 0.0f, shrunk = along / slant;
  return distance2 - along * along + shrunk * shrunk <= limit * limit;
}

int OrganizedClustering::cluster(const OrganizedCloud& cloud, const std::vector<std::uint8_t>& mask,
                                 const Tolerance& tolerance, int min_points, int window_px,
                                 std::vector<std::vector<int>>& clusters, const HorizontalFaces* faces,
                                 ThreadPool* pool) {
  const int W = cloud.width, H = cloud.height, n = cloud.size();
  parent_.resize(n);
  members_.reserve(std::size_t(n));
  first_root_.resize(n);
  const float base = float(tolerance.base_m), quadratic = float(tolerance.per_m2);
  const float per_pixel = float(tolerance.per_pixel / tolerance.focal_px);
  const auto root = [this](int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];  // path halving
    return i;
  };
  // Union by smaller index: a cluster's root is its first pixel in row order.
  const auto join = [&](int a, int b) {
    a = root(a), b = root(b);
    if (a < b)
      parent_[b] = a;
    else if (b < a)
      parent_[a] = b;
  };
  // The members (candidates are sparse). parent_ is set for them only: every read of another
  // pixel's entry checks its mask first.
  members_.clear();
  detail::append_marked(mask.data(), n, members_);

  const int k = window_px;
  pixel_distance_.resize(std::size_t((k + 1) * (2 * k + 1)));  // rows dv = 0..k, columns du = -k..k
  for (int dv = 0; dv <= k; ++dv)
    for (int du = -k; du <= k; ++du)
      pixel_distance_[std::size_t(dv * (2 * k + 1) + du + k)] = std::sqrt(float(du * du + dv * dv));
  const auto window_distance = [&](int dv, int du) { return pixel_distance_[std::size_t(dv * (2 * k + 1) + du + k)]; };
  const float diagonal_distance = window_distance(1, 1);
  // On a pool the members are split into bands of equal counts (in row order). A band joins the
  // pairs inside it itself, its pixels' parents pointing into it only, and hands the pairs that
  // reach into a later band (its last rows' forward windows) to the caller, joined after all bands.
  // The clusters are the connected pieces of the pairs either way, so the result is the same
  // whatever the thread count.
  const int bands = band_count(pool, int(members_.size()), kMinMembersPerBand);
  if (int(pairs_.size()) < bands) pairs_.resize(std::size_t(bands));
  const auto band_members = [&](int b) {
    const RowBand band = row_band(int(members_.size()), bands, b);
    return std::pair{std::size_t(band.begin), std::size_t(band.end)};
  };
  // Every member's root into first_root_, band by band on the pool. A parent comes before its child
  // in row order (see join): a parent in the band has its root by then, without walking. Only one in
  // an earlier band (joined across bands) is walked to its root; parent_ is only read here.
  const auto flatten_roots = [&] {
    const int* parent = parent_.data();
    int* flat = first_root_.data();
    run_tasks(bands > 1 ? pool : nullptr, bands, [&](int b) {
      const auto [m0, m1] = band_members(b);
      if (m0 == m1) return;
      const int band_start = members_[m0];
      for (std::size_t m = m0; m < m1; ++m) {
        const int i = members_[m];
        int p = parent[i];
        if (p >= band_start) {
          flat[i] = p == i ? i : flat[p];
          continue;
        }
        while (parent[p] != p) p = parent[p];
        flat[i] = p;
      }
    });
  };
  // The members [first_member, end_member) of a band whose later bands start at pixel
  // `later_band`. Only its last rows' windows reach there (kCheck): the others are visited without
  // asking. The sizes and limits as locals and copies: captured by reference, GCC reloads them
  // after every store into parent_.
  const auto first_pass_over = [&, base, quadratic, per_pixel, diagonal_distance ](
      const int* first_member, const int* end_member, int later_band, auto kCheck,
      std::vector<std::pair<int, int>>& pairs) __attribute__((always_inline)) {
    const int width = W, rows = H, window = k;
    detail::RowCursor pixel(width);
    for (const int* member = first_member; member != end_member; ++member) {
      const int i = *member;
      pixel.move_to(i);
      const int v = pixel.v(), u = pixel.u();
      const Vec3f& p = cloud.points[i];
      const float z = cloud.depth_m[i];
      // Pairs join within the tolerance of the nearer point, or on one horizontal face (rare:
      // only pairs beyond the tolerance ask, out of line).
      const auto close = [&](int j, float pixel_distance) __attribute__((always_inline)) {
        const float zn = std::min(z, cloud.depth_m[j]);
        const float limit = base + zn * (quadratic * zn + per_pixel * pixel_distance);
        return (cloud.points[j] - p).squaredNorm() <= limit * limit ||
               (faces && on_one_horizontal_face(cloud, mask, *faces, base, limit, i, j));
      };
      // i's root, kept up to date across its neighbours (join() would look it up for each). Inside
      // an object most neighbours joined i's cluster already (through the rows above): their
      // roots are compared first, and only the others pay for the distance test.
      int ri = root(i);
      const auto meet = [&](int j, float pixel_distance) __attribute__((always_inline)) {
        if (!mask[j]) return;
        if (kCheck && j >= later_band) {
          if (close(j, pixel_distance)) pairs.emplace_back(i, j);
          return;
        }
        if (parent_[j] == ri) return;  // joined to i's root already
        const int rj = root(j);
        if (rj == ri || !close(j, pixel_distance)) return;
        if (rj < ri)
          parent_[ri] = rj, ri = rj;
        else
          parent_[rj] = ri;
      };
      // The forward half of the (2k+1)^2 window: the rest of this row, then window rows below. The
      // default window (window = 1) inside the image written out: four neighbours.
      if (window == 1 && u > 0 && u + 1 < width && v + 1 < rows) {
        meet(i + 1, 1.0f);
        meet(i + width - 1, diagonal_distance);
        meet(i + width, 1.0f);
        meet(i + width + 1, diagonal_distance);
        continue;
      }
      for (int du = 1; du <= window && u + du < width; ++du) meet(i + du, float(du));
      for (int dv = 1; dv <= window && v + dv < rows; ++dv)
        for (int du = std::max(-window, -u); du <= window && u + du < width; ++du)
          meet(i + dv * width + du, window_distance(dv, du));
    }
  };
  const auto first_pass = [&](int b) {
    const auto [m0, m1] = band_members(b);
    std::vector<std::pair<int, int>>& pairs = pairs_[std::size_t(b)];
    pairs.clear();
    detail::reserve_with_headroom(pairs, m1 - m0);  // a pair per member at most, in practice
    for (std::size_t m = m0; m < m1; ++m) parent_[members_[m]] = members_[m];
    const int *first = members_.data() + m0, *end = members_.data() + m1;
    if (m1 == members_.size()) {
      first_pass_over(first, end, n, std::false_type{}, pairs);
      return;
    }
    const int later_band = *end;
    // The members whose windows (k rows down, k columns across) stay before the later bands.
    const int* unchecked = std::lower_bound(first, end, later_band - k * W - k);
    first_pass_over(first, unchecked, later_band, std::false_type{}, pairs);
    first_pass_over(unchecked, end, later_band, std::true_type{}, pairs);
  };
  const auto join_pairs = [&] {
    for (int b = 0; b < bands; ++b)
      for (const auto& [i, j] : pairs_[std::size_t(b)]) join(i, j);
  };
  run_tasks(bands > 1 ? pool : nullptr, bands, first_pass);
  join_pairs();

  // Border pass: a pixel with a 4-neighbour outside its cluster also meets every candidate of
  // another cluster within the image radius its tolerance can reach at its depth. This joins
  // what the fixed window misses (points close in 3D but a few pixels apart, e.g. across a
  // dropout line), so that no cluster that a 3D Euclidean clustering keeps whole is split.
  // Most border pixels have no other cluster in reach (an object's outline against the table): a
  // coarse grid of blocks knows which blocks hold candidates of one cluster only, and the window
  // is visited block by block, passing over those of the pixel's own cluster or of none. The order
  // of the joins does not matter: the clusters are the connected pieces either way.
  const float inv_focal = float(1.0 / tolerance.focal_px);
  const int blocks_wide = (W + kBlock - 1) / kBlock;
  block_label_.assign(std::size_t(blocks_wide) * ((H + kBlock - 1) / kBlock), kNoCluster);
  flatten_roots();  // the labels after the first pass
  {
    detail::RowCursor pixel(W);
    for (int i : members_) {
      const int label = first_root_[i];
      pixel.move_to(i);
      int& block = block_label_[std::size_t(pixel.v() / kBlock) * blocks_wide + pixel.u() / kBlock];
      block = block == kNoCluster || block == label ? label : kSeveralClusters;
    }
  }
  // A block whose candidates are of one cluster, with none of another in the eight blocks around
  // it: no window of its pixels (kMaxBorderWindowPx <= kBlock out) reaches another cluster.
  // Inside objects (most candidates) this one look replaces the border test and the window.
  const int blocks_high = (H + kBlock - 1) / kBlock;
  block_quiet_.assign(block_label_.size(), 0);
  for (int by = 0; by < blocks_high; ++by)
    for (int bx = 0; bx < blocks_wide; ++bx) {
      const int label = block_label_[std::size_t(by) * blocks_wide + bx];
      if (label < 0) continue;  // none, or several
      bool quiet = true;
      for (int y = std::max(0, by - 1); y <= std::min(blocks_high - 1, by + 1) && quiet; ++y)
        for (int x = std::max(0, bx - 1); x <= std::min(blocks_wide - 1, bx + 1); ++x) {
          const int other = block_label_[std::size_t(y) * blocks_wide + x];
          quiet &= other == kNoCluster || other == label;
        }
      block_quiet_[std::size_t(by) * blocks_wide + bx] = quiet;
    }
  const auto first = [&](int j) { return mask[j] ? first_root_[j] : -1; };
  // Read-only on the flat labels: each band gathers its pairs, joined afterwards.
  const auto border_pass = [&](int b) {
    const auto [m0, m1] = band_members(b);
    std::vector<std::pair<int, int>>& pairs = pairs_[std::size_t(b)];
    pairs.clear();
    detail::reserve_with_headroom(pairs, m1 - m0);  // a pair per member at most, in practice
    detail::RowCursor pixel(W);
    for (std::size_t m = m0; m < m1; ++m) {
      const int i = members_[m];
      pixel.move_to(i);
      const int v = pixel.v(), u = pixel.u();
      if (block_quiet_[std::size_t(v / kBlock) * blocks_wide + u / kBlock]) continue;
      const int li = first_root_[i];
      const bool border = u == 0 || v == 0 || u + 1 == W || v + 1 == H || first(i - 1) != li || first(i + 1) != li ||
                          first(i - W) != li || first(i + W) != li;
      if (!border) continue;
      const float z = cloud.depth_m[i];
      const float reach = base + quadratic * z * z;
      const int K = std::min(kMaxBorderWindowPx, int(std::ceil(reach / (z * inv_focal))));
      if (K <= k) continue;  // the first pass saw all of it
      const Vec3f& p = cloud.points[i];
      const int u0 = std::max(0, u - K), u1 = std::min(W - 1, u + K), v0 = std::max(0, v - K),
                v1 = std::min(H - 1, v + K);
      for (int bv = v0 / kBlock; bv <= v1 / kBlock; ++bv)
        for (int bu = u0 / kBlock; bu <= u1 / kBlock; ++bu) {
          const int block = block_label_[std::size_t(bv) * blocks_wide + bu];
          if (block == kNoCluster || block == li) continue;
          for (int y = std::max(v0, bv * kBlock); y <= std::min(v1, bv * kBlock + kBlock - 1); ++y)
            for (int x = std::max(u0, bu * kBlock); x <= std::min(u1, bu * kBlock + kBlock - 1); ++x) {
              const int j = y * W + x;
              const int lj = first(j);
              if (lj < 0 || lj == li) continue;
              const float zn = std::min(z, cloud.depth_m[j]);
              const float limit = base + quadratic * zn * zn;
              // Joined by their first-pass labels: one pair per two clusters met in a row.
              if ((cloud.points[j] - p).squaredNorm() <= limit * limit &&
                  (pairs.empty() || pairs.back() != std::pair{li, lj}))
                pairs.emplace_back(li, lj);
            }
        }
    }
  };
  run_tasks(bands > 1 ? pool : nullptr, bands, border_pass);
  join_pairs();

  // Gather: count per root, keep the large ones, fill in row order. A root is its cluster's first
  // member in row order: it is met before the others, and its count starts there.
  slot_.resize(std::size_t(n));  // only the roots' entries are used: cleared here, not the whole image
  roots_.clear();
  detail::reserve_with_headroom(roots_, members_.size());
  flatten_roots();  // the final labels
  for (int i : members_) {
    const int r = first_root_[i];
    if (r == i) slot_[i] = 0, roots_.push_back(i);
    ++slot_[r];
  }
  // Every cluster's buffer takes the largest cluster: the clusters' order changes when one comes or
  // goes, and then each buffer holds another cluster than the last frame's.
  int largest = 0;
  for (int r : roots_) largest = std::max(largest, slot_[r]);
  int kept = 0;
  for (int r : roots_) slot_[r] = slot_[r] >= min_points ? -(++kept) : 0;  // a kept root: minus its slot
  // Grown, a few buffers more than this frame needs: a noise speck more in the next frame takes a
  // buffer that is there already.
  if (clusters.size() < std::size_t(kept)) clusters.resize(std::size_t(kept) + std::size_t(kept) / 4 + 4);
  for (std::vector<int>& cluster : clusters) detail::reserve_with_headroom(cluster, std::size_t(largest));
  for (int c = 0; c < kept; ++c) clusters[std::size_t(c)].clear();
  for (int i : members_) {
    const int s = slot_[first_root_[i]];
    if (s < 0) clusters[-s - 1].push_back(i);
  }
  return kept;
}

}  // namespace tablegrasp::perception
