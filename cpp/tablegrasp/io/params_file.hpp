#pragma once
// Parameter files (YAML or JSON) read into and written from the parameter structs, through the
// structs' own `visit` lists. An unknown key, or a value of the wrong type, is an error naming the key.
#include <functional>
#include <string>

#include "tablegrasp/core/params.hpp"

namespace tablegrasp::io {

using VisitParams = std::function<void(ParamVisitor&)>;

// Reads `path` (.yaml/.yml as YAML, otherwise JSON) into the fields `visit` lists. Fields the file
// does not name keep their current values.
void load_params_file(const std::string& path, const VisitParams& visit);
// The same from text: JSON, or YAML when `yaml` is true.
void load_params_text(const std::string& text, bool yaml, const VisitParams& visit, const std::string& where);
// One override `section.name=value` (the value in JSON, e.g. `objects.min_points=12`), as the
// CLI's --set gives it; InvalidArgument for a malformed one, the loader's errors for the rest.
void apply_param_assignment(const std::string& assignment, const VisitParams& visit);
// The current values as indented JSON.
std::string params_to_json(const VisitParams& visit);
// The current values as YAML, each field with its doc string as a comment.
std::string params_to_yaml(const VisitParams& visit);
// One Markdown table row per field: name, unit (from the name's suffix), default, meaning.
std::string params_to_markdown(const VisitParams& visit);

}  // namespace tablegrasp::io
