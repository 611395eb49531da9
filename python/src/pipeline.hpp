#pragma once
// The Python side's pipeline and result: a result keeps its pipeline, so the grasp planner can take
// the frame it came from (as long as the pipeline has not segmented another since).
#include <cstdint>
#include <memory>

#include "convert.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::python {

struct PyPipeline {
  explicit PyPipeline(const PipelineParams& params) : pipeline(params) {}
  Pipeline pipeline;
  std::uint64_t frames = 0;  // segment calls so far
};

struct PySegmentation {
  SegmentationResult result;             // a copy: the pipeline reuses its own
  std::shared_ptr<PyPipeline> pipeline;  // the pipeline that segmented it...
  std::uint64_t frame = 0;               // ...as its frame-th call
  std::uintptr_t depth_address = 0;      // where the depth pixels it read were (the caller's array)
  // The pipeline's frame this result came from, for the grasp planner; InvalidArgument once the
  // pipeline has segmented another frame.
  grasping::Frame grasp_frame(int surface = 0) const;  // see Pipeline::grasp_frame
};

}  // namespace tablegrasp::python
