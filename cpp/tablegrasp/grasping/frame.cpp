#include "tablegrasp/grasping/frame.hpp"

#include <cmath>
#include <map>
#include <string>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::grasping {

LabelledFrame::LabelledFrame(int width, int height, std::vector<Vec3f> points, std::vector<std::uint16_t> labels,
                             const perception::Plane& plane, std::optional<double> plane_height_m) {
  const std::size_t size = std::size_t(std::max(0, width)) * std::size_t(std::max(0, height));
  if (width <= 0 || height <= 0 || points.size() != size || labels.size() != size)
    throw InvalidArgument("labelled frame: " + std::to_string(points.size()) + " points and " +
                          std::to_string(labels.size()) + " labels for an image of " + std::to_string(width) + " x " +
                          std::to_string(height));
  if (!plane.normal.allFinite() || !std::isfinite(plane.offset) || std::abs(plane.normal.norm() - 1.0) > 1e-3 ||
      plane.normal.z() < 0.5)
    throw InvalidArgument("labelled frame: the plane needs a finite unit normal pointing up (z >= 0.5)");
  cloud_.width = width;
  cloud_.height = height;
  cloud_.points = std::move(points);
  cloud_.depth_m.assign(size, NAN);  // only validity matters here: a finite point has depth
  for (std::size_t i = 0; i < size; ++i)
    if (cloud_.points[i].allFinite()) cloud_.depth_m[i] = 1.0f, ++cloud_.num_valid;
  labels_ = std::move(labels);
  plane_.found = true;
  plane_.plane = perception::Plane{plane.normal.normalized(), plane.offset};

  std::map<std::uint16_t, std::vector<int>> pixels;  // by label, in label order
  for (std::size_t i = 0; i < size; ++i)
    if (labels_[i] > 0 && cloud_.valid(int(i))) pixels[labels_[i]].push_back(int(i));
  perception::ObjectExtractor describer(perception::ObjectParams{});
  Vec2d mean = Vec2d::Zero();
  for (auto& [label, object_pixels] : pixels) {
    perception::ObjectSegment o;
    o.id = label;
    o.pixels = std::move(object_pixels);
    describer.describe(cloud_, plane_.plane, o);
    mean += o.centroid.head<2>();
    objects_.push_back(std::move(o));
  }
  if (!objects_.empty()) mean /= double(objects_.size());
  plane_.height_m = plane_height_m ? *plane_height_m : plane_.plane.height_at(mean);
  if (!std::isfinite(plane_.height_m)) throw InvalidArgument("labelled frame: the plane height must be finite");
}

Frame LabelledFrame::view() const {
  Frame f;
  f.width = cloud_.width;
  f.height = cloud_.height;
  f.points = cloud_.points;
  f.labels = labels_;
  f.plane = plane_;
  f.objects = objects_;
  return f;
}

}  // namespace tablegrasp::grasping
