#pragma once
// From segmented objects to the tracker's detections: the glue every front end (CLI, Python, ROS)
// needs between Pipeline::segment and Tracker::update.
#include <vector>

#include "tablegrasp/perception/objects.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::tracking {

// One detection per object (its box), in the objects' order: detection i is objects[i], so a
// track's `detection` index names the object that updated it. `out` is reused.
void detections_of(const std::vector<perception::ObjectSegment>& objects, std::vector<Detection>& out);
std::vector<Detection> detections_of(const std::vector<perception::ObjectSegment>& objects);

}  // namespace tablegrasp::tracking
