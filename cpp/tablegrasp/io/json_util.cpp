#include "tablegrasp/io/detail/json_util.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::io::detail {
namespace {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

json yaml_to_json(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Sequence: {
      json array = json::array();
      for (const auto& item : node) array.push_back(yaml_to_json(item));
      return array;
    }
    case YAML::NodeType::Map: {
      json object = json::object();
      for (const auto& item : node) object[item.first.as<std::string>()] = yaml_to_json(item.second);
      return object;
    }
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      if (node.Tag() == "!") return text;  // quoted: a string
      if (text == "true" || text == "True") return true;
      if (text == "false" || text == "False") return false;
      try {
        std::size_t used = 0;
        const long long integer = std::stoll(text, &used);
        if (used == text.size()) return integer;
      } catch (...) {
      }
      try {
        std::size_t used = 0;
        const double number = std::stod(text, &used);
        if (used == text.size()) return number;
      } catch (...) {
      }
      return text;
    }
  }
  return nullptr;
}

}  // namespace

json parse_json_text(const std::string& text, const std::string& where) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // a syntax error, or a number out of range (1e400)
    throw IoError(where + ": invalid JSON (" + e.what() + ")");
  }
}

json parse_json_file(const std::string& path) { return parse_json_text(read_text_file(path), path); }

json yaml_text_to_json(const std::string& text, const std::string& where) {
  try {
    return yaml_to_json(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    throw IoError(where + ": invalid YAML (" + e.what() + ")");
  }
}

json parse_json_or_yaml_file(const std::string& path) {
  if (ends_with(path, ".yaml") || ends_with(path, ".yml")) return yaml_text_to_json(read_text_file(path), path);
  return parse_json_file(path);
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  out << text;
  if (!out) throw IoError(path + ": write failed");
}

double get_number(const json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw IoError(where + ": missing \"" + key + "\"");
  if (!it->is_number()) throw IoError(where + ": \"" + key + "\" must be a number");
  return it->get<double>();
}

template <int N>
Eigen::Matrix<double, N, 1> get_vector(const json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw IoError(where + ": missing \"" + key + "\"");
  if (!it->is_array() || it->size() != N)
    throw IoError(where + ": \"" + key + "\" must be an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    if (!(*it)[i].is_number()) throw IoError(where + ": \"" + key + "\" must hold numbers only");
    v[i] = (*it)[i].get<double>();
  }
  return v;
}

Vec3d get_vec3(const json& object, const char* key, const std::string& where) {
  return get_vector<3>(object, key, where);
}
Eigen::Vector4d get_vec4(const json& object, const char* key, const std::string& where) {
  return get_vector<4>(object, key, where);
}

json to_json(const Vec3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json to_json(const Vec3f& v) { return json::array({v.x(), v.y(), v.z()}); }

json pose_to_json(const Pose& T) {
  const Quatd q(T.linear());
  return {{"position", to_json(Vec3d(T.translation()))},
          {"orientation_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})}};
}

Pose pose_from_json(const json& object, const std::string& where) {
  if (!object.is_object()) throw IoError(where + " must be an object with position and orientation_wxyz");
  return make_pose(get_vec3(object, "position", where), get_vec4(object, "orientation_wxyz", where), where.c_str());
}

}  // namespace tablegrasp::io::detail
