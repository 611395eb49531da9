#include "pictures.hpp"

#include "tablegrasp/viz/picture.hpp"

namespace tablegrasp::app {

Image8 segmentation_picture(const OrganizedCloud& cloud, const CameraIntrinsics& k, const SegmentationResult& r) {
  Image8 picture = viz::depth_picture(cloud.depth_m, cloud.width, cloud.height);
  std::vector<std::uint16_t> labels(r.labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i)
    labels[i] = r.labels[i] ? std::uint16_t(r.labels[i] + 1) : std::uint16_t(r.plane_mask[i] != 0);
  viz::overlay_labels(picture, labels, 0.6);
  const Pose& T = r.T_base_camera;
  const viz::Rgb white{255, 255, 255};
  // Every surface's hull edges in white, open ones (the image border, a hidden corner) in grey.
  for (const perception::SupportPlane& surface : r.planes) {
    const auto& hull = surface.hull;
    const auto on_plane = [&](const Vec2d& h) { return Vec3d(h.x(), h.y(), surface.plane.height_at(h)); };
    const viz::Rgb grey{150, 150, 150};
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const bool open = i < surface.hull_edge_open.size() && surface.hull_edge_open[i];
      viz::draw_segment_3d(picture, k, T, on_plane(hull[i]), on_plane(hull[(i + 1) % hull.size()]), open ? grey : white,
                           2);
    }
  }
  const int scale = cloud.width >= 320 ? 2 : 1;
  for (const auto& o : r.objects) {
    const Vec3d half = o.extent_m / 2;
    Vec3d corners[8];
    for (int c = 0; c < 8; ++c)
      corners[c] =
          o.box_pose * Vec3d((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(), (c & 4 ? 1 : -1) * half.z());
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

namespace tablegrasp::app {

namespace {

// The top-down panel: base x up the picture, base y to the left, fitted around the robot and the objects.
struct TopView {
  Vec2d origin;  // base x-y at the panel centre
  double px_per_m;
  int size;
  Vec2d to_px(const Vec2d& p) const {
    return {size / 2.0 - (p.y() - origin.y()) * px_per_m, size / 2.0 - (p.x() - origin.x()) * px_per_m};
  }
};

void draw_polygon(Image8& picture, const TopView& view, const std::vector<Vec2d>& polygon, viz::Rgb colour,
                  int offset_x) {
  for (std::size_t i = 0; i < polygon.size(); ++i)
    viz::draw_line(picture, view.to_px(polygon[i]) + Vec2d(offset_x, 0),
                   view.to_px(polygon[(i + 1) % polygon.size()]) + Vec2d(offset_x, 0), colour, 1);
}

}  // namespace

Image8 grasp_picture(const OrganizedCloud& cloud, const CameraIntrinsics& k, const SegmentationResult& r,
                     const grasping::GraspPlanner& planner, const std::vector<grasping::ObjectGrasps>& plans) {
  using namespace grasping;
  const Image8 scene = segmentation_picture(cloud, k, r);
  const int panel = scene.height;
  Image8 picture(scene.width + panel, scene.height, 3);
  for (int y = 0; y < scene.height; ++y)
    std::copy_n(&scene.data[std::size_t(y) * scene.width * 3], scene.width * 3,
                &picture.data[std::size_t(y) * picture.width * 3]);
  const Pose& T = r.T_base_camera;
  const int thick = cloud.width >= 320 ? 2 : 1;
  const viz::Rgb faint{110, 110, 110}, red{255, 40, 40}, green{40, 220, 40}, blue{60, 120, 255};

  // In the image: candidates as approach arrows from the pre-grasp to the grasp, the chosen grasp as a frame.
  auto draw_frame_3d = [&](Image8& img, const Pose& g, double length) {
    const Vec3d o = g.translation();
    viz::draw_segment_3d(img, k, T, o, o + length * g.linear().col(0), red, thick + 1);
    viz::draw_segment_3d(img, k, T, o, o + length * g.linear().col(1), green, thick + 1);
    viz::draw_segment_3d(img, k, T, o, o + length * g.linear().col(2), blue, thick + 1);
  };
  for (const ObjectGrasps& plan : plans)
    for (const GraspCandidate& c : plan.candidates) {
      const Vec3d g = c.pose.translation(), x = c.pose.linear().col(0);
      if (c.rejected != Rejection::kNone) viz::draw_segment_3d(picture, k, T, g - 0.03 * x, g, faint, 1);
    }
  for (const ObjectGrasps& plan : plans)
    for (int i : plan.ranked) {
      const GraspCandidate& c = plan.candidates[i];
      const Vec3d g = c.pose.translation(), x = c.pose.linear().col(0);
      viz::draw_segment_3d(picture, k, T, g - (0.01 + 0.05 * c.score) * x, g, red, thick);
    }
  for (const ObjectGrasps& plan : plans)
    if (const GraspCandidate* c = plan.chosen()) {
      draw_frame_3d(picture, c->pose, 0.06);
      viz::draw_segment_3d(picture, k, T, c->pre_grasp.translation(), c->pose.translation(), {255, 255, 0}, thick);
    }

  // The top-down panel.
  for (int y = 0; y < panel; ++y)
    for (int x = scene.width; x < picture.width; ++x)
      for (int ch = 0; ch < 3; ++ch) picture.data[(std::size_t(y) * picture.width + x) * 3 + ch] = 24;
  Eigen::AlignedBox2d bounds;
  const RobotParams& robot = planner.robot();
  bounds.extend(Vec2d(robot.centre_x_m, robot.centre_y_m));
  for (Arm arm : robot.arms()) bounds.extend(robot.shoulder(arm, planner.surface_height_m()).head<2>());
  for (const auto& o : r.objects) bounds.extend(o.centroid.head<2>());
  const double span = std::max(0.6, bounds.sizes().maxCoeff() + 0.8);
  const TopView view{bounds.center(), panel / span, panel};
  const Vec2d shift(scene.width, 0);
  auto put = [&](const Vec2d& p, viz::Rgb colour) {
    const Vec2d q = view.to_px(p) + shift;
    const int u = int(q.x()), v = int(q.y());
    if (u >= scene.width && u < picture.width && v >= 0 && v < panel)
      std::copy(colour.begin(), colour.end(), &picture.data[(std::size_t(v) * picture.width + u) * 3]);
  };
  for (const auto& p : planner.obstacles().points())
    put(Vec2d(p.x, p.y), p.label ? viz::label_colour(p.label + 1) : viz::Rgb{150, 150, 150});
  for (Arm arm : robot.arms())
    viz::draw_circle(picture, view.to_px(robot.shoulder(arm, planner.surface_height_m()).head<2>()) + shift, 3,
                     {255, 255, 255}, true);
  for (const ObjectGrasps& plan : plans)
    for (int i : plan.ranked) {
      const GraspCandidate& c = plan.candidates[i];
      const Vec2d g = c.pose.translation().head<2>(), x = grasping::approach_heading(c.pose);
      viz::draw_line(picture, view.to_px(g - (0.01 + 0.04 * c.score) * x) + shift, view.to_px(g) + shift, red, 1);
    }
  for (const ObjectGrasps& plan : plans)
    if (const GraspCandidate* c = plan.chosen()) {
      const auto regions = planner.collision_regions(*c);
      viz::draw_circle(picture, view.to_px(regions.shoulder) + shift, regions.shoulder_radius * view.px_per_m,
                       {230, 200, 40});
      viz::draw_circle(picture, view.to_px(regions.grasp) + shift, regions.gripper_radius * view.px_per_m,
                       {230, 200, 40});
      draw_polygon(picture, view, regions.forearm, {230, 200, 40}, scene.width);
      const Vec2d g = regions.grasp;
      const Vec3d x = c->pose.linear().col(0), y = c->pose.linear().col(1);
      viz::draw_line(picture, view.to_px(g) + shift, view.to_px(g + 0.06 * x.head<2>().normalized()) + shift, red, 2);
      viz::draw_line(picture, view.to_px(g) + shift, view.to_px(g + 0.06 * y.head<2>()) + shift, green, 2);
      viz::draw_line(picture, view.to_px(c->pre_grasp.translation().head<2>()) + shift, view.to_px(g) + shift,
                     {255, 255, 0}, 1);
    }
  viz::draw_text(picture, Vec2d(scene.width + 4, 4), "TOP VIEW", {255, 255, 255}, thick);
  return picture;
}

}  // namespace tablegrasp::app
