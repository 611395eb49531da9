#include "result_json.hpp"

namespace tablegrasp::app {

using nlohmann::json;

namespace {

json vec(const Vec3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json pose_json(const Pose& T) {
  const Quatd q(T.linear());
  return {{"position", vec(T.translation())}, {"orientation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

json segmentation_to_json(const SegmentationResult& r) {
  const auto& p = r.plane;
  json plane = {{"found", p.found}, {"num_inliers", p.num_inliers}, {"num_horizontal_points", p.num_horizontal}};
  if (p.found) {
    json hull = json::array();
    const Vec3d& n = p.plane.normal;
    for (const Vec2d& h : p.hull)
      hull.push_back(vec(Vec3d(h.x(), h.y(), -(p.plane.offset + n.x() * h.x() + n.y() * h.y()) / n.z())));
    plane["normal"] = vec(n);
    plane["offset"] = p.plane.offset;
    plane["height_m"] = p.height_m;
    plane["hull"] = hull;
  } else {
    plane["reason"] = p.reason;
  }
  json objects = json::array();
  for (const auto& o : r.objects) {
    objects.push_back({{"id", o.id},
                       {"num_points", o.pixels.size()},
                       {"centroid", vec(o.centroid)},
                       {"height_m", o.height_m},
                       {"axes", {vec(o.major_axis), vec(o.minor_axis)}},
                       {"extent_m", vec(o.extent_m)},
                       {"box", pose_json(o.box_pose)}});
  }
  const auto& t = r.timing;
  json camera = {{"pose_estimated", r.pose_estimated}, {"T_base_camera", pose_json(r.T_base_camera)}};
  if (!r.pose_reason.empty()) camera["reason"] = r.pose_reason;
  return {{"plane", plane},
          {"objects", objects},
          {"camera", camera},
          {"image", {{"width", r.width}, {"height", r.height}, {"num_valid_pixels", r.num_valid}}},
          {"timing_ms",
           {{"cloud", t.cloud_ms}, {"normals", t.normals_ms}, {"pose", t.pose_ms}, {"plane", t.plane_ms},
            {"objects", t.objects_ms}, {"total", t.total_ms}}}};
}

}  // namespace tablegrasp::app
