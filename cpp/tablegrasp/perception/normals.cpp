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
}

void NormalParams::validate() const {
  if (smoothing_radius_px < 1 || smoothing_radius_px > 100)
    check::fail("normals.smoothing_radius_px", smoothing_radius_px, "must be in [1, 100]");
  check::positive("normals.max_depth_change_factor", max_depth_change_factor);
  check::positive("normals.smoothing_radius_m", smoothing_radius_m);
}

NormalEstimator::NormalEstimator(const NormalParams& params) : params_(params) { params_.validate(); }

void NormalEstimator::compute(const OrganizedCloud& cloud, std::vector<Vec3f>& normals, double focal_px) {
  const int W = cloud.width, H = cloud.height, stride = W + 1;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  normals.assign(std::size_t(W) * H, Vec3f::Constant(nan));
  integral_.resize(std::size_t(stride) * (H + 1));
  std::fill_n(integral_.begin(), stride, Cell{});  // the zero row above the image
  const float factor = float(params_.max_depth_change_factor);

  // Integral images, one row at a time: running sums along the row added to the row above.
  for (int v = 0; v < H; ++v) {
    const Vec3f* p = cloud.points.data() + std::size_t(v) * W;
    const float* z = cloud.depth_m.data() + std::size_t(v) * W;
    const bool last_row = v + 1 == H;
    const Cell* above = integral_.data() + std::size_t(v) * stride;
    Cell* here = integral_.data() + std::size_t(v + 1) * stride;
    here[0] = Cell{};
    float run[7] = {0, 0, 0, 0, 0, 0, 0};
    for (int u = 0; u < W; ++u) {
      const float zc = z[u];
      const float zr = u + 1 < W ? z[u + 1] : nan;
      const float zd = last_row ? nan : z[u + W];
      const float limit = factor * zc;
      // NaN compares false, so an invalid pixel or neighbour counts as broken.
      const bool ok = std::abs(zr - zc) <= limit && std::abs(zd - zc) <= limit;
      if (ok) {
        const Vec3f tr = p[u + 1] - p[u], tc = p[u + W] - p[u];
        run[0] += tr.x(), run[1] += tr.y(), run[2] += tr.z();
        run[3] += tc.x(), run[4] += tc.y(), run[5] += tc.z();
      } else {
        run[6] += 1.0f;
      }
      Cell& c = here[u + 1];
      const Cell& a = above[u + 1];
      c.row[0] = a.row[0] + run[0], c.row[1] = a.row[1] + run[1], c.row[2] = a.row[2] + run[2];
      c.col[0] = a.col[0] + run[3], c.col[1] = a.col[1] + run[4], c.col[2] = a.col[2] + run[5];
      c.broken = a.broken + run[6];
    }
  }

  const Vec3f eye = cloud.viewpoint.cast<float>();
  const bool adaptive = params_.depth_dependent_window && focal_px > 0.0;
  const float radius_scale = float(params_.smoothing_radius_m * focal_px);
  const int fixed_r = params_.smoothing_radius_px;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = std::size_t(v) * W + u;
      const float zc = cloud.depth_m[i];
      if (!(zc == zc)) continue;
      const int r = adaptive ? std::clamp(int(radius_scale / zc + 0.5f), 1, 100) : fixed_r;
      // Window [u - r, u + r) x [v - r, v + r): the tangents of those pixels reach one further.
      const int u0 = u - r, u1 = u + r, v0 = v - r, v1 = v + r;
      if (u0 < 0 || v0 < 0 || u1 >= W || v1 >= H) continue;
      const Cell& a = integral_[std::size_t(v0) * stride + u0];
      const Cell& b = integral_[std::size_t(v0) * stride + u1];
      const Cell& c = integral_[std::size_t(v1) * stride + u0];
      const Cell& d = integral_[std::size_t(v1) * stride + u1];
      if (d.broken - b.broken - c.broken + a.broken > 0.5f) continue;
      const Vec3f tr(d.row[0] - b.row[0] - c.row[0] + a.row[0], d.row[1] - b.row[1] - c.row[1] + a.row[1],
                     d.row[2] - b.row[2] - c.row[2] + a.row[2]);
      const Vec3f tc(d.col[0] - b.col[0] - c.col[0] + a.col[0], d.col[1] - b.col[1] - c.col[1] + a.col[1],
                     d.col[2] - b.col[2] - c.col[2] + a.col[2]);
      Vec3f n = tr.cross(tc);
      const float length = n.norm();
      if (!(length > 0.0f)) continue;
      n /= length;
      if (n.dot(eye - cloud.points[i]) < 0.0f) n = -n;
      normals[i] = n;
    }
  }
}

}  // namespace tablegrasp::perception
