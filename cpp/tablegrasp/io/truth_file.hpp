#pragma once
// Ground truth of a synthetic scene as JSON (NAME_truth.json beside NAME_depth.png), written by
// `tablegrasp synth` and read back by the evaluators. Schema: docs/formats.md.
#include <string>

#include "tablegrasp/sim/scene.hpp"

namespace tablegrasp::io {

std::string truth_to_json_string(const sim::Scene& scene);
void write_truth_json(const std::string& path, const sim::Scene& scene);
// Fills family, seed, index, support and objects (camera and environment stay empty).
sim::Scene read_truth_json(const std::string& path);

}  // namespace tablegrasp::io
