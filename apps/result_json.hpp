#pragma once
// The result JSON every subcommand writes (schema: docs/formats.md).
#include <nlohmann/json.hpp>

#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::app {

nlohmann::json segmentation_to_json(const SegmentationResult& result);

}  // namespace tablegrasp::app
