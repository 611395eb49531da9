#include "tablegrasp/io/json_file.hpp"

#include "tablegrasp/io/json_util.hpp"

namespace tablegrasp::io {

nlohmann::json read_json_file(const std::string& path) { return detail::parse_json_file(path); }
void write_json_file(const std::string& path, const nlohmann::json& document) {
  detail::write_text_file(path, document.dump(1) + "\n");
}
nlohmann::json pose_to_json(const Pose& T) { return detail::pose_to_json(T); }
Pose pose_from_json(const nlohmann::json& object, const std::string& where) { return detail::pose_from_json(object, where); }

}  // namespace tablegrasp::io
