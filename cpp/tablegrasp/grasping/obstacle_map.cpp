#include "tablegrasp/grasping/obstacle_map.hpp"

#include <algorithm>
#include <cmath>

#include "tablegrasp/core/detail/lanes.hpp"
#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::grasping {

namespace {
constexpr std::uint16_t kMixed = 0xFFFF;
constexpr std::uint16_t kEmpty = 0xFFFE;
constexpr int kMinPixelsPerBand = 20000;  // fewer are not worth waking a thread for
}  // namespace

void ObstacleMap::build(View<Vec3f> cloud, View<float> height, View<std::uint16_t> labels, double min_height_m,
                        double max_height_m, const Vec2d& centre, double radius_m, double cell_m, ThreadPool* pool) {
  if (height.size() != cloud.size() || labels.size() != cloud.size())
    throw InvalidArgument("obstacle map: heights and labels must have one entry per cloud point");
  if (!(cell_m > 0) || !(radius_m > 0)) throw InvalidArgument("obstacle map: cell size and radius must be > 0");
  cell_ = cell_m;
  cols_ = rows_ = int(std::ceil(2 * radius_m / cell_m));
  origin_ = centre - Vec2d::Constant(radius_m);
  const int num_cells = cols_ * rows_;
  // The obstacles are staged in bands of the pixels (on the pool), each in cloud order, then
  // sorted by cell band after band: within a cell in cloud order, whatever the band count.
  const int n = int(cloud.size());
  const int bands = band_count(pool, n, kMinPixelsPerBand);
  if (int(staged_.size()) < bands) staged_.resize(std::size_t(bands));
  const float lo = float(min_height_m), hi = float(max_height_m);
  const auto stage_band = [&](int b) {
    const RowBand pixels = row_band(n, bands, b);
    Staged& out = staged_[std::size_t(b)];
    out.points.clear(), out.cells.clear();
    // At most every pixel of the band: no frame reallocates (pages are only touched as used).
    out.points.reserve(std::size_t(pixels.end - pixels.begin)),
        out.cells.reserve(std::size_t(pixels.end - pixels.begin));
    // Locals: through references (captured, or this's members) every store would force reloads.
    const Vec3f* const points = cloud.data();
    const float* const heights = height.data();
    const std::uint16_t* const point_labels = labels.data();
    const double x0 = origin_.x(), y0 = origin_.y(), cell = cell_;
    const int cols = cols_, rows = rows_;
    const detail::FloatLanes low = detail::FloatLanes{} + lo, high = detail::FloatLanes{} + hi;
    const auto stage = [&](std::size_t i) {
      const Vec3f& p = points[i];
      // Offsets in cells; truncation is the floor for those in the map (NaN fails the test too).
      const double fx = (p.x() - x0) / cell, fy = (p.y() - y0) / cell;
      if (!(fx >= 0 && fy >= 0 && fx < cols && fy < rows)) return;
      out.points.push_back({p.x(), p.y(), heights[i], point_labels[i]});
      out.cells.push_back(int(fy) * cols + int(fx));
    };
    // Obstacles: object points, and points at the heights given. Four pixels at a time: most are
    // neither (the table, the floor, no depth), and a block of four that holds none costs no branch
    // per pixel. NaN heights fail the test.
    std::size_t i = std::size_t(pixels.begin);
    const std::size_t end = std::size_t(pixels.end);
    for (; i + 4 <= end; i += 4) {
      const auto h = detail::load_lanes<detail::FloatLanes>(heights + i);
      const auto label =
          __builtin_convertvector(detail::load_lanes<detail::Uint16Lanes>(point_labels + i), detail::IntLanes);
      for (int bits = detail::lane_bits((label > 0) | ((h >= low) & (h <= high))); bits; bits &= bits - 1)
        stage(i + std::size_t(__builtin_ctz(unsigned(bits))));
    }
    for (; i < end; ++i)
      if (point_labels[i] > 0 || (heights[i] >= low[0] && heights[i] <= high[0])) stage(i);
  };
  run_tasks(bands > 1 ? pool : nullptr, bands, stage_band);
  // Counting sort by cell.
  cell_start_.assign(num_cells + 1, 0);
  std::size_t total = 0;
  for (int b = 0; b < bands; ++b) {
    for (int c : staged_[std::size_t(b)].cells) ++cell_start_[c + 1];
    total += staged_[std::size_t(b)].cells.size();
  }
  for (int c = 0; c < num_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  points_.reserve(cloud.size());  // at most every point: no frame reallocates
  points_.resize(total);
  std::vector<int>& fill = fill_;
  fill.assign(cell_start_.begin(), cell_start_.end() - 1);
  sole_label_.assign(num_cells, kEmpty);
  for (int b = 0; b < bands; ++b) {
    const Staged& in = staged_[std::size_t(b)];
    for (std::size_t k = 0; k < in.points.size(); ++k) {
      const int c = in.cells[k];
      points_[std::size_t(fill[c]++)] = in.points[k];
      std::uint16_t& sole = sole_label_[c];
      sole = sole == kEmpty || sole == in.points[k].label ? in.points[k].label : kMixed;
    }
  }
  // Per row of cells, running counts (the sizes as locals: each store would reload the members).
  const int cols = cols_, rows = rows_;
  const int* const start = cell_start_.data();
  row_prefix_.assign(std::size_t(rows) * (cols + 1), 0);
  for (int r = 0; r < rows; ++r) {
    int* prefix = &row_prefix_[std::size_t(r) * (cols + 1)];
    const int* row_start = start + std::size_t(r) * cols;
    for (int c = 0; c < cols; ++c) prefix[c + 1] = prefix[c] + row_start[c + 1] - row_start[c];
  }
}

template <class Inside>
bool ObstacleMap::row_free(int row, int c0, int c1, const TargetExclusion& exclude, const Inside& inside) const {
  c0 = std::max(c0, 0);
  c1 = std::min(c1, cols_ - 1);
  if (row < 0 || row >= rows_ || c0 > c1) return true;
  const int* prefix = &row_prefix_[std::size_t(row) * (cols_ + 1)];
  if (prefix[c1 + 1] == prefix[c0]) return true;
  for (int c = c0; c <= c1; ++c) {
    const int cell = row * cols_ + c;
    const std::uint16_t sole = sole_label_[cell];
    if (sole == kEmpty || (sole != 0 && sole != kMixed && sole == exclude.label)) continue;
    for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
      const Point& p = points_[k];
      if (inside(p) && !exclude.excludes(p.x, p.y, p.height, p.label)) return false;
    }
  }
  return true;
}

bool ObstacleMap::circle_free(const Vec2d& centre, double radius, const TargetExclusion& exclude) const {
  if (points_.empty() || !(radius > 0)) return true;
  const double r2 = radius * radius;
  const int r0 = int(std::floor((centre.y() - radius - origin_.y()) / cell_));
  const int r1 = int(std::floor((centre.y() + radius - origin_.y()) / cell_));
  auto inside = [&](const Point& p) {
    const double dx = p.x - centre.x(), dy = p.y - centre.y();
    return dx * dx + dy * dy <= r2;
  };
  for (int row = std::max(r0, 0); row <= std::min(r1, rows_ - 1); ++row) {
    // The circle's widest x-span within this row's y-range.
    const double y0 = origin_.y() + row * cell_, y1 = y0 + cell_;
    const double dy = centre.y() < y0 ? y0 - centre.y() : (centre.y() > y1 ? centre.y() - y1 : 0.0);
    const double half = std::sqrt(std::max(0.0, r2 - dy * dy));
    const int c0 = int(std::floor((centre.x() - half - origin_.x()) / cell_));
    const int c1 = int(std::floor((centre.x() + half - origin_.x()) / cell_));
    if (!row_free(row, c0, c1, exclude, inside)) return false;
  }
  return true;
}

bool ObstacleMap::polygon_free(const std::vector<Vec2d>& polygon, const TargetExclusion& exclude) const {
  if (points_.empty() || polygon.size() < 3) return true;
  const std::size_t n = polygon.size();
  double ymin = polygon[0].y(), ymax = ymin;
  for (const Vec2d& v : polygon) ymin = std::min(ymin, v.y()), ymax = std::max(ymax, v.y());
  auto inside = [&](const Point& p) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2d& a = polygon[i];
      const Vec2d& b = polygon[(i + 1) % n];
      if ((b.x() - a.x()) * (p.y - a.y()) - (b.y() - a.y()) * (p.x - a.x()) < 0) return false;
    }
    return true;
  };
  // Per edge: its lower and upper y and its slope dx/dy, so each strip visits only its edges.
  struct Edge {
    double y_lo, y_hi, x_lo, x_hi;  // its ends, lower first
    double x_at(double y) const { return y_hi > y_lo ? x_lo + (y - y_lo) / (y_hi - y_lo) * (x_hi - x_lo) : x_lo; }
  };
  constexpr std::size_t kMaxVertices = 16;
  if (n > kMaxVertices) throw InvalidArgument("obstacle map: polygons have at most 16 vertices");
  Edge edges[kMaxVertices];
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2d& p = polygon[i];
    const Vec2d& q = polygon[(i + 1) % n];
    edges[i] = p.y() <= q.y() ? Edge{p.y(), q.y(), p.x(), q.x()} : Edge{q.y(), p.y(), q.x(), p.x()};
  }
  const int r0 = int(std::floor((ymin - origin_.y()) / cell_)), r1 = int(std::floor((ymax - origin_.y()) / cell_));
  for (int row = std::max(r0, 0); row <= std::min(r1, rows_ - 1); ++row) {
    // The polygon's x-span within the strip y0..y1: each edge clipped to the strip (a convex
    // polygon's span there is that of its edges' pieces in it).
    const double y0 = origin_.y() + row * cell_, y1 = y0 + cell_;
    double xmin = HUGE_VAL, xmax = -HUGE_VAL;
    for (std::size_t i = 0; i < n; ++i) {
      const Edge& e = edges[i];
      if (e.y_hi < y0 || e.y_lo > y1) continue;
      const double xa = e.y_lo >= y0 ? e.x_lo : e.x_at(y0), xb = e.y_hi <= y1 ? e.x_hi : e.x_at(y1);
      xmin = std::min({xmin, xa, xb}), xmax = std::max({xmax, xa, xb});
    }
    if (xmin > xmax) continue;
    const int c0 = int(std::floor((xmin - origin_.x()) / cell_)), c1 = int(std::floor((xmax - origin_.x()) / cell_));
    if (!row_free(row, c0, c1, exclude, inside)) return false;
  }
  return true;
}

}  // namespace tablegrasp::grasping
