#include "tablegrasp/viz/picture.hpp"

#include <algorithm>
#include <cmath>

namespace tablegrasp::viz {
namespace {

// Control points of a perceptual rainbow (close to "turbo").
constexpr double kStops[][3] = {{48, 18, 59},   {70, 107, 227}, {40, 188, 235}, {50, 241, 151},
                                {164, 252, 60}, {237, 208, 58}, {251, 128, 34}, {122, 4, 3}};

constexpr Rgb kPalette[] = {{230, 25, 75},  {60, 180, 75},   {255, 225, 25}, {0, 130, 200},
                            {245, 130, 48}, {145, 30, 180},  {70, 240, 240}, {240, 50, 230},
                            {210, 245, 60}, {250, 190, 212}, {0, 128, 128},  {220, 190, 255},
                            {170, 110, 40}, {255, 250, 200}, {128, 0, 0},    {170, 255, 195}};

// The rainbow at t in [0, 1].
Rgb false_colour(double t) {
  constexpr int n = 8;
  t = std::clamp(t, 0.0, 1.0) * (n - 1);
  const int i = std::min(int(t), n - 2);
  const double f = t - i;
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = std::uint8_t(std::lround(kStops[i][k] * (1 - f) + kStops[i + 1][k] * f));
  return c;
}

void put(Image8& picture, int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= picture.width || y >= picture.height) return;
  std::copy(colour.begin(), colour.end(), picture.at(x, y));
}

// 5x7 glyphs, one byte per row (low 5 bits, most significant bit leftmost).
struct Glyph {
  char c;
  std::uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},      {'2', {14, 17, 1, 2, 4, 8, 31}},
    {'3', {31, 2, 4, 2, 1, 17, 14}},     {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},       {'8', {14, 17, 17, 14, 17, 17, 14}},
    {'9', {14, 17, 17, 15, 1, 2, 12}},   {'.', {0, 0, 0, 0, 0, 12, 12}},      {'-', {0, 0, 0, 31, 0, 0, 0}},
    {':', {0, 12, 12, 0, 12, 12, 0}},    {'/', {1, 1, 2, 4, 8, 16, 16}},      {'=', {0, 0, 31, 0, 31, 0, 0}},
    {'A', {14, 17, 17, 31, 17, 17, 17}}, {'B', {30, 17, 17, 30, 17, 17, 30}}, {'C', {14, 17, 16, 16, 16, 17, 14}},
    {'D', {30, 17, 17, 17, 17, 17, 30}}, {'E', {31, 16, 16, 30, 16, 16, 31}}, {'F', {31, 16, 16, 30, 16, 16, 16}},
    {'G', {14, 17, 16, 23, 17, 17, 15}}, {'H', {17, 17, 17, 31, 17, 17, 17}}, {'I', {14, 4, 4, 4, 4, 4, 14}},
    {'J', {7, 2, 2, 2, 2, 18, 12}},      {'K', {17, 18, 20, 24, 20, 18, 17}}, {'L', {16, 16, 16, 16, 16, 16, 31}},
    {'M', {17, 27, 21, 21, 17, 17, 17}}, {'N', {17, 17, 25, 21, 19, 17, 17}}, {'O', {14, 17, 17, 17, 17, 17, 14}},
    {'P', {30, 17, 17, 30, 16, 16, 16}}, {'Q', {14, 17, 17, 17, 21, 18, 13}}, {'R', {30, 17, 17, 30, 20, 18, 17}},
    {'S', {15, 16, 16, 14, 1, 1, 30}},   {'T', {31, 4, 4, 4, 4, 4, 4}},       {'U', {17, 17, 17, 17, 17, 17, 14}},
    {'V', {17, 17, 17, 17, 17, 10, 4}},  {'W', {17, 17, 17, 21, 21, 21, 10}}, {'X', {17, 17, 10, 4, 10, 17, 17}},
    {'Y', {17, 17, 10, 4, 4, 4, 4}},     {'Z', {31, 1, 2, 4, 8, 16, 31}},
};

}  // namespace

Image8 depth_picture(const std::vector<float>& depth_m, int width, int height) {
  Image8 picture(width, height, 3, 0);
  std::vector<float> valid;
  valid.reserve(depth_m.size());
  for (float d : depth_m)
    if (std::isfinite(d)) valid.push_back(d);
  if (valid.empty()) return picture;
  const auto pick = [&](double q) {
    auto it = valid.begin() + std::ptrdiff_t(q * (valid.size() - 1));
    std::nth_element(valid.begin(), it, valid.end());
    return double(*it);
  };
  const double lo = pick(0.02), hi = std::max(pick(0.98), lo + 1e-3);
  for (int i = 0; i < width * height; ++i) {
    const float d = depth_m[i];
    if (!std::isfinite(d)) continue;
    const Rgb c = false_colour(1.0 - (d - lo) / (hi - lo));
    std::copy(c.begin(), c.end(), picture.data.data() + 3 * i);
  }
  return picture;
}

Image8 depth_picture(const DepthImage& depth) {
  std::vector<float> metres(depth.size());
  for (int i = 0; i < depth.size(); ++i) metres[i] = depth.depth_m(i);
  return depth_picture(metres, depth.width(), depth.height());
}

Rgb label_colour(int label) {
  if (label == 1) return {170, 190, 215};
  return kPalette[(label - 2 + 16 * 1000) % 16];
}

void overlay_labels(Image8& picture, const std::vector<std::uint16_t>& labels, double alpha) {
  const std::size_t n = std::min(labels.size(), std::size_t(picture.width) * picture.height);
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] == 0) continue;
    const Rgb c = label_colour(labels[i]);
    const double a = labels[i] == 1 ? alpha * 0.6 : alpha;
    std::uint8_t* p = picture.data.data() + 3 * i;
    for (int k = 0; k < 3; ++k) p[k] = std::uint8_t(std::lround(p[k] * (1 - a) + c[k] * a));
  }
}

void draw_line(Image8& picture, Vec2d a, Vec2d b, Rgb colour, int thickness) {
  const double length = (b - a).norm();
  if (!std::isfinite(length) || length > 1e5) return;
  const int steps = std::max(1, int(std::ceil(length * 2)));
  const int r = thickness / 2;
  for (int s = 0; s <= steps; ++s) {
    const Vec2d p = a + (b - a) * (double(s) / steps);
    const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) put(picture, x + dx, y + dy, colour);
  }
}

void draw_circle(Image8& picture, Vec2d centre, double radius_px, Rgb colour, bool filled) {
  if (!std::isfinite(radius_px) || radius_px > 1e4) return;
  const int r = int(std::ceil(radius_px));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const double d = std::hypot(dx, dy);
      if (filled ? d <= radius_px : std::abs(d - radius_px) < 0.6)
        put(picture, int(std::lround(centre.x())) + dx, int(std::lround(centre.y())) + dy, colour);
    }
}

void draw_text(Image8& picture, Vec2d top_left, const std::string& text, Rgb colour, int scale) {
  int x0 = int(std::lround(top_left.x()));
  const int y0 = int(std::lround(top_left.y()));
  for (char raw : text) {
    const char c = char(std::toupper(static_cast<unsigned char>(raw)));
    for (const Glyph& g : kFont) {
      if (g.c != c) continue;
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g.rows[row] & (16 >> col))
            for (int sy = 0; sy < scale; ++sy)
              for (int sx = 0; sx < scale; ++sx) put(picture, x0 + col * scale + sx, y0 + row * scale + sy, colour);
    }
    x0 += 6 * scale;
  }
}

std::optional<Vec2d> project(const CameraIntrinsics& k, const Pose& T_base_camera, const Vec3d& p_base) {
  const Vec3d c = T_base_camera.inverse() * p_base;
  if (c.z() < 1e-3) return std::nullopt;
  return Vec2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
}

void draw_segment_3d(Image8& picture, const CameraIntrinsics& k, const Pose& T_base_camera, const Vec3d& a,
                     const Vec3d& b, Rgb colour, int thickness) {
  const auto pa = project(k, T_base_camera, a), pb = project(k, T_base_camera, b);
  if (pa && pb) draw_line(picture, *pa, *pb, colour, thickness);
}

}  // namespace tablegrasp::viz
