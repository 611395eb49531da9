#include "tablegrasp/perception/normals.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "tablegrasp/core/detail/lanes.hpp"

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
  v.field("max_hole_fraction", max_hole_fraction,
          "share of a window's neighbour pairs that may lack depth (sensor holes; 0: none, as the article)");
}

void NormalParams::validate() const {
  if (smoothing_radius_px < 1 || smoothing_radius_px > 100)
    check::fail("normals.smoothing_radius_px", smoothing_radius_px, "must be in [1, 100]");
  check::positive("normals.max_depth_change_factor", max_depth_change_factor);
  check::positive("normals.smoothing_radius_m", smoothing_radius_m);
  if (stride_px < 0 || stride_px > 8) check::fail("normals.stride_px", stride_px, "must be in [0, 8]");
  check::in_range("normals.max_hole_fraction", max_hole_fraction, 0.0, 0.5);
}

NormalEstimator::NormalEstimator(const NormalParams& params) : params_(params) { params_.validate(); }

namespace {
// A cell is two sets of four lanes (core/detail/lanes.hpp). Unsigned lanes wrap, which is defined.
using Lanes = detail::UintLanes;
using SignedLanes = detail::IntLanes;
using detail::FloatLanes;

inline Lanes half(const std::uint32_t* p) { return detail::load_lanes<Lanes>(p); }
inline void store(std::uint32_t* p, const Lanes& v) { detail::store_lanes(p, v); }

constexpr float kUnitsPerM = 1e6f;  // integral sums count tangents in micrometres

// Metres to integer units, clamped to [low, high]; NaN becomes 0.
inline Lanes to_units(FloatLanes t, FloatLanes low, FloatLanes high) {
  t *= kUnitsPerM;
  t = FloatLanes(SignedLanes(t) & (t == t));
  return (Lanes)detail::round_to_int(detail::clamp(t, low, high));
}
// One image row of normals and facing flags from its grid row (a grid pixel serves s pixels),
// NaN and 0 where the pixel has no depth; either output may be null. Four pixels at a time for the
// strides 1 and 2.
void write_block_row(const float* depth, const Vec3f* grid_normals, const std::uint8_t* grid_facing, int W, int s,
                     Vec3f* normals, std::uint8_t* facing) {
  const FloatLanes none = FloatLanes{} + std::numeric_limits<float>::quiet_NaN();
  const auto write_four = [&](int x, FloatLanes nx, FloatLanes ny, FloatLanes nz, SignedLanes up_facing) {
    const FloatLanes z = detail::load_lanes<FloatLanes>(depth + x);
    const SignedLanes has_depth = z == z;
    if (normals)
      detail::store_interleaved(normals[x].data(), detail::select(has_depth, nx, none),
                                detail::select(has_depth, ny, none), detail::select(has_depth, nz, none));
    if (facing) detail::store_bytes(facing + x, up_facing & has_depth);
  };
  int x = 0;
  if (s == 1) {
    for (; x + 4 <= W; x += 4) {
      FloatLanes nx, ny, nz;
      detail::load_interleaved(grid_normals[x].data(), nx, ny, nz);
      write_four(x, nx, ny, nz, detail::load_bytes(grid_facing + x));
    }
  } else if (s == 2) {
    for (; x + 8 <= W; x += 8) {
      FloatLanes nx, ny, nz;
      detail::load_interleaved(grid_normals[x / 2].data(), nx, ny, nz);
      const SignedLanes up_facing = detail::load_bytes(grid_facing + x / 2);
      write_four(x, __builtin_shufflevector(nx, nx, 0, 0, 1, 1), __builtin_shufflevector(ny, ny, 0, 0, 1, 1),
                 __builtin_shufflevector(nz, nz, 0, 0, 1, 1),
                 __builtin_shufflevector(up_facing, up_facing, 0, 0, 1, 1));
      write_four(x + 4, __builtin_shufflevector(nx, nx, 2, 2, 3, 3), __builtin_shufflevector(ny, ny, 2, 2, 3, 3),
                 __builtin_shufflevector(nz, nz, 2, 2, 3, 3),
                 __builtin_shufflevector(up_facing, up_facing, 2, 2, 3, 3));
    }
  }
  for (; x < W; ++x) {
    const bool has_depth = depth[x] == depth[x];
    if (normals) normals[x] = has_depth ? grid_normals[x / s] : Vec3f::Constant(none[0]);
    if (facing) facing[x] = has_depth ? grid_facing[x / s] : std::uint8_t(0);
  }
}

// The nearest depth of the grid pixels (every s-th of every s-th row, `grid_width` a row) in grid
// rows [first, end), NaN skipped; infinity without any. Four lanes of minima: one running minimum
// is a chain of dependent instructions over the whole band.
float nearest_on_grid(const float* depth, int W, int s, int grid_width, int first, int end) {
  const FloatLanes none = FloatLanes{} + std::numeric_limits<float>::infinity();
  FloatLanes lanes = none;
  float nearest = none[0];
  for (int gv = first; gv < end; ++gv) {
    const float* row = depth + std::size_t(gv) * s * W;
    int gu = 0;
    // minps keeps its second operand where the first is NaN.
    if (s == 1)
      for (; gu + 4 <= grid_width; gu += 4) lanes = detail::minimum(detail::load_lanes<FloatLanes>(row + gu), lanes);
    else if (s == 2)
      for (; (gu + 4) * 2 <= W; gu += 4) {
        const FloatLanes a = detail::load_lanes<FloatLanes>(row + 2 * gu),
                         b = detail::load_lanes<FloatLanes>(row + 2 * gu + 4);
        lanes = detail::minimum(FloatLanes(__builtin_shufflevector(a, b, 0, 2, 4, 6)), lanes);
      }
    for (; gu < grid_width; ++gu) nearest = std::min(nearest, row[std::size_t(gu) * s]);
  }
  for (int k = 0; k < 4; ++k) nearest = std::min(nearest, lanes[k]);
  return nearest;
}
}  // namespace

// The frame's constants, shared by every band.
struct NormalEstimator::Frame {
  const OrganizedCloud& cloud;
  Vec3f up, eye;
  float min_cos;
  Vec3f* grid_normals;        // the grid's rows, grid_stride apart
  std::uint8_t* grid_facing;  // the same
  std::uint8_t* facing;       // every pixel's
  int W, H, s, GW, GH, grid_stride;
  float factor;  // max_depth_change_factor
  bool adaptive;
  float radius_scale;  // adaptive window: radius in grid cells = radius_scale / depth
  int fixed_r, max_r;
  float hole_share;  // holes a window of radius r may hold: hole_share * r^2
  float max_units;   // a tangent's components are clamped to this many units: no window sum overflows

  std::size_t pixel(int gu, int gv) const { return std::size_t(gv) * s * W + std::size_t(gu) * s; }
  // Clamped as a float: a depth of a few nanometres (a float image says anything) gives inf.
  int radius(float z) const { return int(std::clamp(radius_scale / z + 0.5f, 1.0f, float(max_r))); }
};

void NormalEstimator::compute(const OrganizedCloud& cloud, const Vec3f& up, float min_cos, std::vector<Vec3f>& normals,
                              std::vector<std::uint8_t>& facing, double focal_px, ThreadPool* pool) {
  compute(cloud, up, min_cos, facing, focal_px, pool);
  write_normals(cloud, normals, pool);
}

void NormalEstimator::compute(const OrganizedCloud& cloud, const Vec3f& up, float min_cos,
                              std::vector<std::uint8_t>& facing, double focal_px, ThreadPool* pool) {
  const int W = cloud.width, H = cloud.height;
  facing.resize(std::size_t(W) * H);  // every pixel is written by its band
  // The grid the normals are computed on: every s-th pixel of every s-th row. Each grid normal
  // serves its s x s block of pixels. Its rows are padded to whole sets of four lanes.
  const int s = params_.stride_px > 0 ? params_.stride_px : (W >= 320 ? 2 : 1);
  grid_ = Grid{W, H, s, (W + s - 1) / s, (H + s - 1) / s, ((W + s - 1) / s + 3) / 4 * 4};
  grid_normals_.resize(std::size_t(grid_.stride) * grid_.height);
  grid_facing_.resize(std::size_t(grid_.stride) * grid_.height);
  const bool adaptive = params_.depth_dependent_window && focal_px > 0.0;
  const int fixed_r = std::max(1, (params_.smoothing_radius_px + s / 2) / s);
  const int max_r = adaptive ? std::max(1, 100 / s) : fixed_r;
  Frame frame{cloud,
              up,
              cloud.viewpoint.cast<float>(),
              min_cos,
              grid_normals_.data(),
              grid_facing_.data(),
              facing.data(),
              W,
              H,
              s,
              grid_.width,
              grid_.height,
              grid_.stride,
              float(params_.max_depth_change_factor),
              adaptive,
              float(params_.smoothing_radius_m * focal_px / s),
              fixed_r,
              max_r,
              float(4.0 * params_.max_hole_fraction),
              0.0f};
  // Each band's largest window radius is its nearest point's; the frame's is the largest of them.
  // A window holds (2 r)^2 tangents; wrapping sums stay exact while the true sum fits in int32, so
  // the tangents' clamp follows the frame's largest radius, the same for every band.
  const int bands = pool ? pool->size() : 1;
  if (int(bands_.size()) < bands) bands_.resize(std::size_t(bands));
  const auto band_radius = [&](int k) {
    const RowBand rows = row_band(frame.GH, bands, k);
    const float nearest = nearest_on_grid(cloud.depth_m.data(), W, s, frame.GW, rows.begin, rows.end);
    bands_[std::size_t(k)].largest_radius =
        nearest < std::numeric_limits<float>::infinity() ? frame.radius(nearest) : 1;
  };
  if (adaptive)
    run_tasks(pool, bands, band_radius);
  else
    for (int k = 0; k < bands; ++k) bands_[std::size_t(k)].largest_radius = fixed_r;
  int largest_r = bands_[0].largest_radius;
  for (int k = 1; k < bands; ++k) largest_r = std::max(largest_r, bands_[std::size_t(k)].largest_radius);
  frame.max_units = std::min(4194304.0f, std::floor(2147483647.0f / float(4 * largest_r * largest_r)));
  const auto run_band = [&](int k) {
    const RowBand rows = row_band(frame.GH, bands, k);
    compute_band(frame, rows.begin, rows.end, bands_[std::size_t(k)]);
  };
  run_tasks(pool, bands, run_band);
}

void NormalEstimator::check_grid_of(const OrganizedCloud& cloud) const {
  if (cloud.width != grid_.image_width || cloud.height != grid_.image_height || grid_normals_.empty())
    throw InvalidArgument("normals: the cloud (" + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                          ") is not the one the normals were computed for");
}

// Calls body(gv, first pixel, block rows) for every grid row gv, in row bands on the pool.
template <class Body>
void NormalEstimator::for_each_grid_row(const Grid& g, ThreadPool* pool, Body&& body) {
  for_each_row_band(pool, g.height, [&](int first, int end, int) {
    for (int gv = first; gv < end; ++gv)
      body(gv, std::size_t(gv) * g.step * g.image_width, std::min(g.step, g.image_height - gv * g.step));
  });
}

void NormalEstimator::turn(const Eigen::Matrix3f& R, float min_cos, const OrganizedCloud& cloud,
                           std::vector<std::uint8_t>& facing, ThreadPool* pool) {
  check_grid_of(cloud);
  const int W = grid_.image_width, GW = grid_.width, s = grid_.step;
  facing.resize(std::size_t(W) * grid_.image_height);
  const float* depth = cloud.depth_m.data();
  for_each_grid_row(grid_, pool, [&](int gv, std::size_t first, int block_rows) {
    Vec3f* const normals = grid_normals_.data() + std::size_t(gv) * grid_.stride;
    std::uint8_t* const grid_facing = grid_facing_.data() + std::size_t(gv) * grid_.stride;
    for (int gu = 0; gu < GW; ++gu)
      if (normals[gu].x() == normals[gu].x())  // else no normal: kNoNormal (or 0 without depth) stays
        grid_facing[gu] = (normals[gu] = R * normals[gu]).z() >= min_cos ? kFacing : 0;
    for (int dv = 0; dv < block_rows; ++dv) {
      const std::size_t row = first + std::size_t(dv) * W;
      write_block_row(depth + row, normals, grid_facing, W, s, nullptr, facing.data() + row);
    }
  });
}

void NormalEstimator::write_normals(const OrganizedCloud& cloud, std::vector<Vec3f>& normals, ThreadPool* pool) const {
  check_grid_of(cloud);
  const int W = grid_.image_width, s = grid_.step;
  normals.resize(std::size_t(W) * grid_.image_height);
  const float* depth = cloud.depth_m.data();
  for_each_grid_row(grid_, pool, [&](int gv, std::size_t first, int block_rows) {
    const std::size_t grid_row = std::size_t(gv) * grid_.stride;
    for (int dv = 0; dv < block_rows; ++dv) {
      const std::size_t row = first + std::size_t(dv) * W;
      write_block_row(depth + row, grid_normals_.data() + grid_row, grid_facing_.data() + grid_row, W, s,
                      normals.data() + row, nullptr);
    }
  });
}

// Grid rows [g0, g1). The band's integral image starts r rows above it (r: the largest window
// radius its pixels use), so it needs nothing from the other bands.
void NormalEstimator::compute_band(const Frame& f, int g0, int g1, Band& band) const {
  const OrganizedCloud& cloud = f.cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int R = band.largest_radius;
  const int stride = f.GW + 1;
  const int ring_rows = std::min(2 * R + 2, f.GH + 1);
  band.ring.resize(std::size_t(stride) * ring_rows);
  band.window_top.assign(std::size_t(R) + 1, nullptr);
  band.window_bottom.assign(std::size_t(R) + 1, nullptr);
  const auto ring_row = [&](int integral_row) {
    return band.ring.data() + std::size_t(integral_row % ring_rows) * stride;
  };
  const int base = std::max(0, g0 - R);  // integral row `base` is zero: sums start at grid row `base`
  std::fill_n(ring_row(base), stride, Cell{});

  // Integral row k + 1 holds the sums over grid rows base..k. It is built just before the first
  // grid row whose window reaches it: grid row v needs integral rows v - r .. v + r. Locals, not
  // the frame's fields, in the loops: the compiler cannot know that stores do not change those.
  const int W = f.W, H = f.H, s = f.s, GW = f.GW, GH = f.GH;
  const float* depth = cloud.depth_m.data();
  const Vec3f* points = cloud.points.data();
  const std::size_t num_points = cloud.points.size();
  const float factor = f.factor, max_units = f.max_units;
  std::uint8_t* const facing = f.facing;
  const auto build_row = [&, depth, points, num_points](int gv) {
    const bool last_row = gv + 1 == GH;
    const FloatLanes high = FloatLanes{} + max_units, low = -high;
    const Cell* above = ring_row(gv);
    Cell* here = ring_row(gv + 1);
    here[0] = Cell{};
    const Lanes jump = {0, 0, 1, 0}, hole = {0, 0, 0, 1};
    Lanes run_row = {}, run_column = {};  // running sums: lanes 0-2 and 3-5 (+ 6 jumps, 7 holes)
    for (int gu = 0; gu < GW; ++gu) {
      const std::size_t i = std::size_t(gv) * s * W + std::size_t(gu) * s, right = i + s, down = i + std::size_t(s) * W;
      const float zc = depth[i];
      const float zr = gu + 1 < GW ? depth[right] : nan;
      const float zd = last_row ? nan : depth[down];
      const float limit = factor * zc;
      // NaN compares false: a pair with an invalid pixel is no tangent. It is a jump when a valid
      // neighbour is too far in depth, else a hole.
      const bool whole = std::abs(zr - zc) <= limit && std::abs(zd - zc) <= limit;
      if (whole) {
        FloatLanes row_tangent, column_tangent;  // lanes 0-2 and 3-5 of a cell: the row's, then the column's
        if (down + 1 < num_points) {             // a point read as four floats takes the next one's x too
          const FloatLanes p = detail::load_lanes<FloatLanes>(points[i].data()),
                           to_right = detail::load_lanes<FloatLanes>(points[right].data()) - p,
                           to_down = detail::load_lanes<FloatLanes>(points[down].data()) - p;
          // r0 r1 r2 d0 in two shufps (GCC 12 takes five shuffles for the one pattern)
          row_tangent =
              __builtin_shufflevector(to_right, __builtin_shufflevector(to_right, to_down, 2, 2, 4, 4), 0, 1, 4, 6);
          column_tangent = __builtin_shufflevector(to_down, FloatLanes{}, 1, 2, 4, 4);
        } else {
          const Vec3f &p = points[i], &pr = points[right], &pd = points[down];
          row_tangent = FloatLanes{pr.x() - p.x(), pr.y() - p.y(), pr.z() - p.z(), pd.x() - p.x()};
          column_tangent = FloatLanes{pd.y() - p.y(), pd.z() - p.z(), 0.0f, 0.0f};
        }
        run_row += to_units(row_tangent, low, high);
        run_column += to_units(column_tangent, low, high);
      } else {
        run_column += std::abs(zr - zc) > limit || std::abs(zd - zc) > limit ? jump : hole;
      }
      store(here[gu + 1].lane, half(above[gu + 1].lane) + run_row);
      store(here[gu + 1].lane + 4, half(above[gu + 1].lane + 4) + run_column);
    }
  };

  // Per grid row, four passes over plain arrays: the window radii four at a time, the window sums
  // (integer vectors), the normals four at a time (the square roots and divisions overlap instead
  // of each stalling the pixel loop), then every pixel of the block rows written once.
  const int padded = f.grid_stride;
  band.sums.resize(std::size_t(padded) * 3);
  band.radii.resize(std::size_t(padded));
  int* const radii = band.radii.data();
  const FloatLanes radius_scale = FloatLanes{} + f.radius_scale, max_radius = FloatLanes{} + float(f.max_r);
  FloatLanes* const sums = band.sums.data();
  const Cell* const* const window_top = band.window_top.data();
  const Cell* const* const window_bottom = band.window_bottom.data();
  const bool adaptive = f.adaptive;
  const float hole_share = f.hole_share, min_cos = f.min_cos;
  const FloatLanes eye_x = FloatLanes{} + f.eye.x(), eye_y = FloatLanes{} + f.eye.y(), eye_z = FloatLanes{} + f.eye.z();
  const FloatLanes up_x = FloatLanes{} + f.up.x(), up_y = FloatLanes{} + f.up.y(), up_z = FloatLanes{} + f.up.z();
  // A block of four grid pixels whose s x 1 pixels all lie in the image row: read as vectors.
  const auto whole_block = [s, W](int gu) { return (gu + 4) * s <= W; };
  const auto even = [](FloatLanes a, FloatLanes b) { return FloatLanes(__builtin_shufflevector(a, b, 0, 2, 4, 6)); };

  int built = base;  // integral rows base..built exist
  for (int gv = g0; gv < g1; ++gv) {
    while (built < std::min(GH - 1, gv + R)) build_row(built++);
    // The ring rows of every radius this grid row may use, looked up once.
    for (int r = 1; r <= R; ++r) {
      band.window_top[std::size_t(r)] = gv - r >= 0 ? ring_row(gv - r) : nullptr;
      band.window_bottom[std::size_t(r)] = gv + r < GH ? ring_row(gv + r) : nullptr;
    }
    const std::size_t first = std::size_t(gv) * s * W;
    Vec3f* const grid_normals = f.grid_normals + std::size_t(gv) * padded;
    std::uint8_t* const grid_facing = f.grid_facing + std::size_t(gv) * padded;
    // 0. Each grid pixel's window radius, four at a time, or 0 where it has no window: no depth,
    // or the window leaves the grid.
    const SignedLanes gv_lanes = SignedLanes{} + gv, lane_offsets = {0, 1, 2, 3};
    for (int gu = 0; gu < padded; gu += 4) {
      const std::size_t i = first + std::size_t(gu) * s;
      FloatLanes z;
      if (whole_block(gu) && s == 1)
        z = detail::load_lanes<FloatLanes>(depth + i);
      else if (whole_block(gu) && s == 2)
        z = even(detail::load_lanes<FloatLanes>(depth + i), detail::load_lanes<FloatLanes>(depth + i + 4));
      else
        for (int k = 0; k < 4; ++k) z[k] = gu + k < GW ? depth[i + std::size_t(k) * s] : nan;
      // Frame::radius's arithmetic, lane by lane (the lanes without depth are dropped below).
      const SignedLanes r =
          adaptive ? __builtin_convertvector(detail::clamp(radius_scale / z + 0.5f, FloatLanes{} + 1.0f, max_radius),
                                             SignedLanes)
                   : SignedLanes{} + R;
      const SignedLanes gu_lanes = lane_offsets + gu;
      const SignedLanes inside =
          (z == z) & (gu_lanes - r >= 0) & (gu_lanes + r < GW) & (gv_lanes - r >= 0) & (gv_lanes + r < GH);
      detail::store_lanes(radii + gu, r & inside);
    }
    // 1. Each grid pixel's window sums (row tangent, column tangent, jumps, holes) and its point
    // (the fourth lane unused), three vectors a pixel.
    for (int gu = 0; gu < padded; ++gu) {
      FloatLanes* out = sums + std::size_t(gu) * 3;
      const int r = radii[gu];
      if (r == 0) {
        out[0] = out[1] = out[2] = FloatLanes{};
        continue;
      }
      // Window [gu - r, gu + r) x [gv - r, gv + r): those tangents reach one grid step further.
      const Cell* top = window_top[r];
      const Cell* bottom = window_bottom[r];
      const Cell &a = top[gu - r], &b = top[gu + r], &c = bottom[gu - r], &d = bottom[gu + r];
      const Lanes first_half = (half(d.lane) - half(b.lane)) - (half(c.lane) - half(a.lane));
      const Lanes second_half = (half(d.lane + 4) - half(b.lane + 4)) - (half(c.lane + 4) - half(a.lane + 4));
      out[0] = __builtin_convertvector((SignedLanes)first_half, FloatLanes);
      out[1] = __builtin_convertvector((SignedLanes)second_half, FloatLanes);
      const std::size_t i = first + std::size_t(gu) * s;
      if (i + 1 < num_points)  // read as four floats, it takes the next point's x too
        out[2] = detail::load_lanes<FloatLanes>(points[i].data());
      else
        out[2] = FloatLanes{points[i].x(), points[i].y(), points[i].z(), 0.0f};
    }
    // 2. Four normals at a time: the cross product of the window's tangents, normalized, turned
    // towards the eye; NaN without a window, across a depth jump or with too many holes (a window
    // of radius r may hold hole_share r^2, r^2 exact in float).
    for (int gu = 0; gu < padded; gu += 4) {
      const FloatLanes* in = sums + std::size_t(gu) * 3;
      FloatLanes rx = in[0], ry = in[3], rz = in[6], cx = in[9];
      FloatLanes cy = in[1], cz = in[4], jumps = in[7], holes = in[10];
      FloatLanes px = in[2], py = in[5], pz = in[8], unused = in[11];
      detail::transpose(rx, ry, rz, cx);
      detail::transpose(cy, cz, jumps, holes);
      detail::transpose(px, py, pz, unused);
      const SignedLanes radius = detail::load_lanes<SignedLanes>(radii + gu);
      const FloatLanes float_radius = __builtin_convertvector(radius, FloatLanes);
      const FloatLanes hole_limit = hole_share * (float_radius * float_radius);
      // The same operations in the same order as Eigen's cross(), norm() and dot() on one pixel.
      FloatLanes nx = ry * cz - rz * cy, ny = rz * cx - rx * cz, nz = rx * cy - ry * cx;
      const FloatLanes length = detail::square_root(nx * nx + (ny * ny + nz * nz));
      const SignedLanes valid = (radius > 0) & (jumps <= 0.0f) & (holes <= hole_limit) & (length > 0.0f);
      const FloatLanes inverse = 1.0f / length;
      nx *= inverse, ny *= inverse, nz *= inverse;
      const SignedLanes away = nx * (eye_x - px) + ((ny * (eye_y - py)) + nz * (eye_z - pz)) < 0.0f;
      nx = detail::negate_where(away, nx), ny = detail::negate_where(away, ny), nz = detail::negate_where(away, nz);
      const SignedLanes up_facing = valid & (nx * up_x + (ny * up_y + nz * up_z) >= min_cos);
      const FloatLanes none = FloatLanes{} + nan;
      detail::store_interleaved(grid_normals[gu].data(), detail::select(valid, nx, none),
                                detail::select(valid, ny, none), detail::select(valid, nz, none));
      detail::store_bytes(grid_facing + gu, (up_facing & kFacing) | (~valid & kNoNormal));
    }
    // 3. Every pixel of the block rows, once: its grid pixel's facing flag where it has depth (the
    // normals stay on the grid).
    const int block_rows = std::min(s, H - gv * s);
    for (int dv = 0; dv < block_rows; ++dv) {
      const std::size_t row = first + std::size_t(dv) * W;
      write_block_row(depth + row, grid_normals, grid_facing, W, s, nullptr, facing + row);
    }
  }
}

}  // namespace tablegrasp::perception
