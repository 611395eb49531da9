#pragma once
// Ray casting of a scene into a depth image with a Kinect-like sensor model.
#include <cstdint>
#include <vector>

#include "tablegrasp/core/depth_image.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/sim/scene.hpp"

namespace tablegrasp::sim {

struct SensorParams {
  bool noise_free = false;       // exact geometry: no noise, quantization, dropouts, shadows, grazing loss
  double min_range_m = 0.5;      // nearer depth is invalid
  double max_range_m = 4.5;      // farther depth is invalid
  double noise_base_m = 0.0012;  // axial sigma(z) = base + quadratic (z - noise_offset)^2 (Nguyen et al. 2012)
  double noise_quadratic_per_m = 0.0019;
  double noise_offset_m = 0.4;
  double baseline_m = 0.075;        // projector to IR camera, along the camera x axis
  double disparity_focal_px = 525;  // focal length at which disparity is quantized (native resolution)
  int disparity_subpixel = 8;       // disparity steps per pixel
  double dropout_fraction = 0.005;  // share of pixels lost at random
  double grazing_start_deg = 80;    // incidence angle where pixels start to drop out...
  double grazing_end_deg = 88;      // ...and where all are lost

  void visit(ParamVisitor& v);
  void validate() const;
};

struct Rendering {
  DepthImage depth;                   // uint16, the camera's depth scale
  std::vector<std::uint16_t> labels;  // label of the surface each ray hits (valid depth or not)
};

// Renders `scene` as seen by scene.camera, and fills the objects' pixel counts. `noise_seed` drives
// the sensor model only, so the same scene can be seen with different noise.
Rendering render(Scene& scene, const SensorParams& sensor, std::uint64_t noise_seed);

}  // namespace tablegrasp::sim
