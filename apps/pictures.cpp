#include "pictures.hpp"

#include "tablegrasp/viz/picture.hpp"

namespace tablegrasp::app {

Image8 segmentation_picture(const OrganizedCloud& cloud, const CameraIntrinsics& k, const SegmentationResult& r) {
  Image8 picture = viz::depth_picture(cloud.depth_m, cloud.width, cloud.height);
  std::vector<std::uint16_t> labels(r.labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = r.labels[i] ? std::uint16_t(r.labels[i] + 1) : std::uint16_t(r.plane_mask[i] != 0);
  viz::overlay_labels(picture, labels, 0.6);
  const Pose& T = r.T_base_camera;
  const viz::Rgb white{255, 255, 255};
  if (r.plane.found) {
    const auto& hull = r.plane.hull;
    const Vec3d& n = r.plane.plane.normal;
    const auto on_plane = [&](const Vec2d& h) {
      return Vec3d(h.x(), h.y(), -(r.plane.plane.offset + n.x() * h.x() + n.y() * h.y()) / n.z());
    };
    for (std::size_t i = 0; i < hull.size(); ++i)
      viz::draw_segment_3d(picture, k, T, on_plane(hull[i]), on_plane(hull[(i + 1) % hull.size()]), white, 2);
  }
  const int scale = cloud.width >= 320 ? 2 : 1;
  for (const auto& o : r.objects) {
    const Vec3d half = o.extent_m / 2;
    Vec3d corners[8];
    for (int c = 0; c < 8; ++c)
      corners[c] = o.box_pose * Vec3d((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(), (c & 4 ? 1 : -1) * half.z());
    const viz::Rgb colour = viz::label_colour(o.id + 1);
    const viz::Rgb edge{std::uint8_t(colour[0] / 2), std::uint8_t(colour[1] / 2), std::uint8_t(colour[2] / 2)};
    for (int a = 0; a < 8; ++a)
      for (int bit : {1, 2, 4})
        if (!(a & bit)) viz::draw_segment_3d(picture, k, T, corners[a], corners[a | bit], edge, scale);
    if (const auto at = viz::project(k, T, o.box_pose.translation() + o.box_pose.linear().col(2) * half.z())) {
      viz::draw_text(picture, *at + Vec2d(1, -8.0 * scale + 1), std::to_string(o.id), {0, 0, 0}, scale);
      viz::draw_text(picture, *at + Vec2d(0, -8.0 * scale), std::to_string(o.id), white, scale);
    }
  }
  return picture;
}

}  // namespace tablegrasp::app
