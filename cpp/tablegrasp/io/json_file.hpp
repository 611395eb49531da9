#pragma once
// JSON documents as files, and poses in JSON, for the tools (nlohmann-json in the interface).
#include <nlohmann/json.hpp>
#include <string>

#include "tablegrasp/core/types.hpp"

namespace tablegrasp::io {

nlohmann::json read_json_file(const std::string& path);               // IoError naming the file
void write_json_file(const std::string& path, const nlohmann::json& document);
nlohmann::json pose_to_json(const Pose& T);                           // {"position", "orientation_wxyz"}
Pose pose_from_json(const nlohmann::json& object, const std::string& where);  // checked: unit quaternion

}  // namespace tablegrasp::io
