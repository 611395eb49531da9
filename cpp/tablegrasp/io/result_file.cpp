#include "tablegrasp/io/result_file.hpp"

#include "tablegrasp/io/detail/json_util.hpp"

namespace tablegrasp::io {

using detail::json;

namespace {

json vec(const Vec3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json quat(const Pose& T) {
  const Quatd q(T.linear());
  return json::array({q.w(), q.x(), q.y(), q.z()});
}

json pose_json(const Pose& T) { return {{"position", vec(T.translation())}, {"orientation_wxyz", quat(T)}}; }

json plane_json(const perception::SupportPlane& p) {
  json plane = {{"found", p.found}, {"num_inliers", p.num_inliers}, {"num_horizontal_points", p.num_horizontal}};
  if (p.found) {
    json hull = json::array();
    for (const Vec2d& h : p.hull) hull.push_back(vec(Vec3d(h.x(), h.y(), p.plane.height_at(h))));
    plane["normal"] = vec(p.plane.normal);
    plane["offset"] = p.plane.offset;
    plane["height_m"] = p.height_m;
    plane["hull"] = hull;
    plane["hull_edge_open"] = json::array();
    for (std::uint8_t open : p.hull_edge_open) plane["hull_edge_open"].push_back(bool(open));
  } else {
    plane["reason"] = p.reason;
  }
  return plane;
}

json segmentation_json(const SegmentationResult& r) {
  json planes = json::array();
  for (const auto& p : r.planes) planes.push_back(plane_json(p));
  json objects = json::array();
  for (const auto& o : r.objects) {
    objects.push_back({{"id", o.id},
                       {"surface", o.surface},
                       {"num_points", o.pixels.size()},
                       {"centroid", vec(o.centroid)},
                       {"height_m", o.height_m},
                       {"base_m", o.base_m},
                       {"axes", {vec(o.major_axis), vec(o.minor_axis)}},
                       {"extent_m", vec(o.extent_m)},
                       {"box", pose_json(o.box_pose)}});
  }
  json rejected = json::array();
  for (const auto& s : r.rejected)
    rejected.push_back({{"reason", s.reason}, {"num_points", s.num_points}, {"centroid", vec(s.centroid)}});
  const auto& t = r.timing;
  json camera = {{"pose_estimated", r.pose_estimated}, {"T_base_camera", pose_json(r.T_base_camera)}};
  if (!r.pose_reason.empty()) camera["reason"] = r.pose_reason;
  return {{"plane", plane_json(r.plane)},
          {"planes", planes},
          {"objects", objects},
          {"rejected", rejected},
          {"camera", camera},
          {"image", {{"width", r.width}, {"height", r.height}, {"num_valid_pixels", r.num_valid}}},
          {"timing_ms",
           {{"cloud", t.cloud_ms},
            {"normals", t.normals_ms},
            {"pose", t.pose_ms},
            {"plane", t.plane_ms},
            {"objects", t.objects_ms},
            {"total", t.total_ms}}}};
}

void add_grasps(const grasping::GraspPlanner& planner, const std::vector<grasping::ObjectGrasps>& plans, json& result) {
  using namespace grasping;
  json grasps = json::array(), planning = json::array();
  for (const ObjectGrasps& plan : plans) {
    for (int rank = 0; rank < int(plan.ranked.size()); ++rank) {
      const GraspCandidate& c = plan.candidates[plan.ranked[rank]];
      json waypoints = json::array();
      for (const Waypoint& w : planner.waypoints(c))
        waypoints.push_back({{"name", w.name},
                             {"position", vec(w.pose.translation())},
                             {"orientation", quat(w.pose)},
                             {"opening_m", w.opening_m}});
      grasps.push_back({{"object", plan.object_id},
                        {"type", grasp_type_name(c.type)},
                        {"arm", arm_name(c.arm)},
                        {"position", vec(c.pose.translation())},
                        {"orientation", quat(c.pose)},
                        {"pre_grasp_position", vec(c.pre_grasp.translation())},
                        {"pre_grasp_orientation", quat(c.pre_grasp)},
                        {"width", c.width_m},
                        {"score", c.score},
                        {"rank", rank},
                        {"chosen", rank == 0},
                        {"yaw_clamped", c.yaw_clamped},
                        {"waypoints", waypoints}});
    }
    json rejected = json::object();
    for (int r = 1; r < kNumRejections; ++r) rejected[rejection_name(Rejection(r))] = plan.rejections[std::size_t(r)];
    json entry = {{"object", plan.object_id},
                  {"num_candidates", plan.candidates.size()},
                  {"num_feasible", plan.ranked.size()},
                  {"rejected", rejected}};
    if (const GraspCandidate* c = plan.chosen())
      entry["chosen"] = {{"type", grasp_type_name(c->type)}, {"arm", arm_name(c->arm)}};
    else
      entry["chosen"] = nullptr, entry["reason"] = plan.reason;
    planning.push_back(entry);
  }
  result["grasps"] = grasps;
  result["grasp_planning"] = planning;
  result["robot"] = planner.robot().name;
  result["timing_ms"]["grasp_obstacles"] = planner.timings().obstacles_ms;
  result["timing_ms"]["grasp_planning"] = planner.timings().planning_ms;
}

json tracks_json(int frame, const std::vector<tracking::Track>& tracks,
                 const std::vector<perception::ObjectSegment>& objects) {
  json list = json::array();
  for (const auto& t : tracks) {
    if (t.status == tracking::TrackStatus::kTentative) continue;
    const bool matched = t.detection >= 0 && t.detection < int(objects.size());
    list.push_back({{"id", t.id},
                    {"status", tracking::track_status_name(t.status)},
                    {"position", vec(t.position)},
                    {"velocity", vec(t.velocity)},
                    {"extent_m", vec(t.extent_m)},
                    {"object", matched ? json(objects[std::size_t(t.detection)].id) : json(nullptr)}});
  }
  return {{"frame", frame}, {"tracks", list}};
}

}  // namespace

std::string result_to_json(const SegmentationResult& result) { return segmentation_json(result).dump(2) + "\n"; }

std::string result_to_json(const SegmentationResult& result, const grasping::GraspPlanner& planner,
                           const std::vector<grasping::ObjectGrasps>& plans) {
  json document = segmentation_json(result);
  add_grasps(planner, plans, document);
  return document.dump(2) + "\n";
}

void write_result_json(const std::string& path, const SegmentationResult& result) {
  detail::write_text_file(path, result_to_json(result));
}

void write_result_json(const std::string& path, const SegmentationResult& result, const grasping::GraspPlanner& planner,
                       const std::vector<grasping::ObjectGrasps>& plans) {
  detail::write_text_file(path, result_to_json(result, planner, plans));
}

std::string tracks_to_json(int frame, const std::vector<tracking::Track>& tracks,
                           const std::vector<perception::ObjectSegment>& objects) {
  return tracks_json(frame, tracks, objects).dump(1) + "\n";
}

void write_tracks_json(const std::string& path, int frame, const std::vector<tracking::Track>& tracks,
                       const std::vector<perception::ObjectSegment>& objects) {
  detail::write_text_file(path, tracks_to_json(frame, tracks, objects));
}

}  // namespace tablegrasp::io
