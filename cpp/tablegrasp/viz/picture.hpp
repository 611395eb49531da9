#pragma once
// Pictures a person looks at: depth in false colour, labels as coloured overlays, lines, boxes and
// numbers drawn into an RGB image, and 3D base-frame geometry projected through the camera.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/image.hpp"
#include "tablegrasp/core/types.hpp"

namespace tablegrasp::viz {

using Rgb = std::array<std::uint8_t, 3>;

// Depth in false colour (near = warm, far = cool) between the frame's 2nd and 98th percentile;
// invalid pixels black.
Image8 depth_picture(const DepthImage& depth);
// Same for a depth buffer in metres (NaN invalid), e.g. an organized cloud's depth.
Image8 depth_picture(const std::vector<float>& depth_m, int width, int height);

// A distinct colour for label i (1 = support surface, grey-blue).
Rgb label_colour(int label);
// Blends the colour of each non-zero label over the picture. Label 1 is tinted lightly.
void overlay_labels(Image8& picture, const std::vector<std::uint16_t>& labels, double alpha = 0.55);

void draw_line(Image8& picture, Vec2d a, Vec2d b, Rgb colour, int thickness = 1);
void draw_circle(Image8& picture, Vec2d centre, double radius_px, Rgb colour, bool filled = false);
// Digits, capital letters and a few signs in a 5x7 pixel font scaled by `scale`.
void draw_text(Image8& picture, Vec2d top_left, const std::string& text, Rgb colour, int scale = 1);

// Projects a base-frame point through the camera; nothing when it is behind the camera.
std::optional<Vec2d> project(const CameraIntrinsics& k, const Pose& T_base_camera, const Vec3d& p_base);
// Draws the base-frame segment a-b when both ends are in front of the camera.
void draw_segment_3d(Image8& picture, const CameraIntrinsics& k, const Pose& T_base_camera, const Vec3d& a,
                     const Vec3d& b, Rgb colour, int thickness = 1);

}  // namespace tablegrasp::viz
