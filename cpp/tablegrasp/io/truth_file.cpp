#include "tablegrasp/io/truth_file.hpp"

#include <cmath>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/detail/json_util.hpp"

namespace tablegrasp::io {

using detail::json;
using detail::to_json;

namespace {

json shape_to_json(const sim::Shape& s) {
  json j = detail::pose_to_json(s.T_world_shape);
  j["shape"] = sim::shape_kind_name(s.kind);
  j["size"] = to_json(s.size);
  return j;
}

sim::Shape shape_from_json(const json& j, const std::string& where, std::uint16_t label) {
  if (!j.is_object() || !j.contains("shape") || !j["shape"].is_string())
    throw IoError(where + ": part without \"shape\"");
  sim::Shape s;
  s.kind = sim::shape_kind_from_name(j["shape"].get<std::string>().c_str());
  s.T_world_shape = detail::pose_from_json(j, where);
  s.size = detail::get_vec3(j, "size", where);
  s.label = label;
  return s;
}

}  // namespace

std::string truth_to_json_string(const sim::Scene& scene) {
  const auto plane = [](const sim::SupportTruth& support) {
    json outline = json::array();
    for (const auto& p : support.outline) outline.push_back({p.x(), p.y(), support.height_m});
    return json{{"present", support.present},  {"kind", support.kind},         {"normal", {0.0, 0.0, 1.0}},
                {"offset", -support.height_m}, {"height_m", support.height_m}, {"outline", outline}};
  };
  json root = {{"family", scene.family}, {"seed", scene.seed}, {"index", scene.index}};
  root["plane"] = plane(scene.support);
  json more = json::array();
  for (const auto& support : scene.more_supports) more.push_back(plane(support));
  root["more_planes"] = more;
  json objects = json::array();
  for (const auto& o : scene.objects) {
    json j = detail::pose_to_json(o.pose);
    j["label"] = o.label;
    j["type"] = o.type;
    j["yaw_rad"] = std::atan2(o.pose.linear()(1, 0), o.pose.linear()(0, 0));
    j["dimensions_m"] = to_json(o.dimensions_m);
    j["num_pixels"] = o.num_pixels;
    j["num_valid_pixels"] = o.num_valid_pixels;
    j["surface"] = o.surface;
    json parts = json::array();
    for (const auto& part : o.parts) parts.push_back(shape_to_json(part));
    j["parts"] = parts;
    objects.push_back(j);
  }
  root["objects"] = objects;
  return root.dump(1) + "\n";
}

void write_truth_json(const std::string& path, const sim::Scene& scene) {
  detail::write_text_file(path, truth_to_json_string(scene));
}

sim::Scene read_truth_json(const std::string& path) {
  const json root = detail::parse_json_file(path);
  sim::Scene scene;
  try {
    scene.family = root.value("family", "");
    scene.seed = root.value("seed", std::uint64_t(0));
    scene.index = root.value("index", 0);
    const auto read_plane = [](const json& plane, sim::SupportTruth& support) {
      support.present = plane.at("present").get<bool>();
      support.kind = plane.value("kind", "");
      support.height_m = plane.at("height_m").get<double>();
      for (const auto& p : plane.at("outline"))
        support.outline.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    };
    read_plane(root.at("plane"), scene.support);
    for (const auto& plane : root.value("more_planes", json::array()))
      read_plane(plane, scene.more_supports.emplace_back());
    for (const auto& j : root.at("objects")) {
      sim::ObjectTruth o;
      o.label = j.at("label").get<std::uint16_t>();
      o.type = j.at("type").get<std::string>();
      o.pose = detail::pose_from_json(j, path + ": object");
      o.dimensions_m = detail::get_vec3(j, "dimensions_m", path);
      o.num_pixels = j.value("num_pixels", 0);
      o.num_valid_pixels = j.value("num_valid_pixels", 0);
      o.surface = j.value("surface", 0);
      for (const auto& part : j.at("parts")) o.parts.push_back(shape_from_json(part, path, o.label));
      scene.objects.push_back(std::move(o));
    }
  } catch (const json::exception& e) {
    throw IoError(path + ": malformed ground truth (" + e.what() + ")");
  }
  return scene;
}

}  // namespace tablegrasp::io
