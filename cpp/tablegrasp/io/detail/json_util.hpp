#pragma once
// Internal helpers shared by the io sources (not installed): typed access into nlohmann::json
// with errors that name the file and key.
#include <nlohmann/json.hpp>
#include <string>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp::io::detail {

using nlohmann::json;

// Text as JSON; IoError naming `where` for malformed JSON or a number out of range.
json parse_json_text(const std::string& text, const std::string& where);
json parse_json_file(const std::string& path);
json parse_json_or_yaml_file(const std::string& path);  // by extension: .yaml/.yml is YAML
json yaml_text_to_json(const std::string& text, const std::string& where);
void write_text_file(const std::string& path, const std::string& text);

double get_number(const json& object, const char* key, const std::string& where);
Vec3d get_vec3(const json& object, const char* key, const std::string& where);
Eigen::Vector4d get_vec4(const json& object, const char* key, const std::string& where);

json to_json(const Vec3d& v);
json to_json(const Vec3f& v);
json pose_to_json(const Pose& T);  // {"position": [...], "orientation_wxyz": [...]}
Pose pose_from_json(const json& object, const std::string& where);

}  // namespace tablegrasp::io::detail
