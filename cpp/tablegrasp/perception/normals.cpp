#include "tablegrasp/perception/normals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tablegrasp::perception {

void NormalParams::visit(ParamVisitor& v) {
  v.field("smoothing_radius_px", smoothing_radius_px, "half size of the normal window (fixed window)");
  v.field("max_depth_change_factor", max_depth_change_factor,
          "neighbours whose depth differs by more than this times the depth end a window (no normal across)");
  v.field("depth_dependent_window", depth_dependent_window, "use a window of constant metric size");
  v.field("smoothing_radius_m", smoothing_radius_m, "half size of the depth-dependent window");
  v.field("stride_px", stride_px,
          "normals on every stride-th pixel of every stride-th row, each serving its block (1: all; 0: 2 from 320 px "
          "wide, else 1)");
}

void NormalParams::validate() const {
  if (smoothing_radius_px < 1 || smoothing_radius_px > 100)
    check::fail("normals.smoothing_radius_px", smoothing_radius_px, "must be in [1, 100]");
  check::positive("normals.max_depth_change_factor", max_depth_change_factor);
  check::positive("normals.smoothing_radius_m", smoothing_radius_m);
  if (stride_px < 0 || stride_px > 8) check::fail("normals.stride_px", stride_px, "must be in [0, 8]");
}

NormalEstimator::NormalEstimator(const NormalParams& params) : params_(params) { params_.validate(); }

void NormalEstimator::compute(const OrganizedCloud& cloud, const Vec3f& up, float min_cos, std::vector<Vec3f>& normals,
                              std::vector<std::uint8_t>& facing, double focal_px) {
  const int W = cloud.width, H = cloud.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  normals.assign(std::size_t(W) * H, Vec3f::Constant(nan));
  facing.assign(std::size_t(W) * H, 0);

  // The grid the normals are computed on: every s-th pixel of every s-th row. Each grid normal
  // serves its s x s block of pixels.
  const int s = params_.stride_px > 0 ? params_.stride_px : (W >= 320 ? 2 : 1);
  const int GW = (W + s - 1) / s, GH = (H + s - 1) / s, stride = GW + 1;
  const auto pixel = [&](int gu, int gv) { return std::size_t(gv) * s * W + std::size_t(gu) * s; };
  const float factor = float(params_.max_depth_change_factor);
  const bool adaptive = params_.depth_dependent_window && focal_px > 0.0;
  const float radius_scale = float(params_.smoothing_radius_m * focal_px / s);
  const int fixed_r = std::max(1, (params_.smoothing_radius_px + s / 2) / s);
  const int max_r = adaptive ? std::max(1, 100 / s) : fixed_r;
  const int ring_rows = std::min(2 * max_r + 2, GH + 1);
  ring_.resize(std::size_t(stride) * ring_rows);
  tangents_.resize(GW);
  window_top_.assign(max_r + 1, nullptr);
  window_bottom_.assign(max_r + 1, nullptr);
  const auto ring_row = [&](int integral_row) { return ring_.data() + std::size_t(integral_row % ring_rows) * stride; };
  std::fill_n(ring_row(0), stride, Cell::Zero());  // integral row 0: above the image

  // Integral row k + 1 holds the sums over grid rows 0..k. It is built just before the first grid
  // row whose window reaches it: grid row v needs integral rows v - r .. v + r.
  const auto build_row = [&](int gv) {
    const bool last_row = gv + 1 == GH;
    // First the row's tangents as whole cells, then their running sum as vector adds. (Mixing
    // scalar lane writes and vector reads of the same cell stalls store forwarding.)
    for (int gu = 0; gu < GW; ++gu) {
      const std::size_t i = pixel(gu, gv), right = i + s, down = i + std::size_t(s) * W;
      const float zc = cloud.depth_m[i];
      const float zr = gu + 1 < GW ? cloud.depth_m[right] : nan;
      const float zd = last_row ? nan : cloud.depth_m[down];
      const float limit = factor * zc;
      Cell& t = tangents_[gu];
      // NaN compares false, so an invalid pixel or neighbour counts as broken.
      if (std::abs(zr - zc) <= limit && std::abs(zd - zc) <= limit) {
        const Vec3f tr = cloud.points[right] - cloud.points[i], tc = cloud.points[down] - cloud.points[i];
        t << tr.x(), tr.y(), tr.z(), tc.x(), tc.y(), tc.z(), 0.0f, 0.0f;
      } else {
        t << 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f;
      }
    }
    const Cell* above = ring_row(gv);
    Cell* here = ring_row(gv + 1);
    here[0].setZero();
    Cell run = Cell::Zero();
    for (int gu = 0; gu < GW; ++gu) {
      run += tangents_[gu];
      here[gu + 1] = above[gu + 1] + run;
    }
  };

  const Vec3f eye = cloud.viewpoint.cast<float>();
  // The normal of grid point (gu, gv) from the window whose integral corners are a, b (top) and c,
  // d (bottom), written to the valid pixels of its block.
  const auto normal_at = [&](int gu, int gv, const Cell& a, const Cell& b, const Cell& c, const Cell& d) {
    // The window's sums: 2 x 4 x 3 reads for the tangents, 4 for the broken count, as vectors.
    const Cell w = (d - b) - (c - a);
    if (w[6] > 0.5f) return;
    const Vec3f tr(w[0], w[1], w[2]), tc(w[3], w[4], w[5]);
    Vec3f n = tr.cross(tc);
    const float length = n.norm();
    if (!(length > 0.0f)) return;
    n /= length;
    const std::size_t i = pixel(gu, gv);
    if (n.dot(eye - cloud.points[i]) < 0.0f) n = -n;
    const std::uint8_t up_facing = n.dot(up) >= min_cos;
    for (int dv = 0; dv < s && gv * s + dv < H; ++dv)
      for (int du = 0; du < s && gu * s + du < W; ++du) {
        const std::size_t j = i + std::size_t(dv) * W + du;
        if (!cloud.valid(int(j))) continue;
        normals[j] = n;
        facing[j] = up_facing;
      }
  };

  int built = 0;  // integral rows 0..built exist
  for (int gv = 0; gv < GH; ++gv) {
    while (built < std::min(GH - 1, gv + max_r)) build_row(built++);
    if (!adaptive) {
      // Window [gu - r, gu + r) x [gv - r, gv + r): those tangents reach one grid step further.
      const int r = fixed_r;
      if (gv - r < 0 || gv + r >= GH) continue;
      const Cell* top = ring_row(gv - r);
      const Cell* bottom = ring_row(gv + r);
      for (int gu = r; gu + r < GW; ++gu)
        if (cloud.valid(int(pixel(gu, gv))))
          normal_at(gu, gv, top[gu - r], top[gu + r], bottom[gu - r], bottom[gu + r]);
      continue;
    }
    // Depth-dependent window: the ring rows of every radius this grid row may use, looked up once.
    for (int r = 1; r <= max_r; ++r) {
      window_top_[r] = gv - r >= 0 ? ring_row(gv - r) : nullptr;
      window_bottom_[r] = gv + r < GH ? ring_row(gv + r) : nullptr;
    }
    for (int gu = 0; gu < GW; ++gu) {
      const float z = cloud.depth_m[pixel(gu, gv)];
      if (!(z == z)) continue;
      // Clamped as a float: a depth of a few nanometres (a float image says anything) gives inf.
      const int r = int(std::clamp(radius_scale / z + 0.5f, 1.0f, float(max_r)));
      const Cell* top = window_top_[r];
      const Cell* bottom = window_bottom_[r];
      if (gu - r < 0 || gu + r >= GW || !top || !bottom) continue;
      normal_at(gu, gv, top[gu - r], top[gu + r], bottom[gu - r], bottom[gu + r]);
    }
  }
}

}  // namespace tablegrasp::perception
