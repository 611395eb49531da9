#pragma once
// The segmentation picture: depth in false colour, the plane tinted with its hull, objects coloured
// with their boxes and ids.
#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/core/image.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"

namespace tablegrasp::app {

Image8 segmentation_picture(const OrganizedCloud& cloud, const CameraIntrinsics& intrinsics, const SegmentationResult& result);

}  // namespace tablegrasp::app
