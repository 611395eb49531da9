#pragma once
// Synthetic sequences for the tracker: the robot drives and turns in front of a table with objects
// that stand still, except one moved by hand; objects leave and enter the view as the robot
// turns; a box put down in front of one object hides it for a while; one frame has no depth. The
// true motion is kept beside the noisy, drifting odometry.
#include <cstdint>
#include <vector>

#include "tablegrasp/core/params.hpp"
#include "tablegrasp/sim/generator.hpp"

namespace tablegrasp::sim {

struct SequenceParams {
  int frames = 100;
  double frame_period_s = 0.1;
  double drive_amplitude_m = 0.15;     // back and forth along x
  double sidestep_amplitude_m = 0.15;  // along y
  double turn_amplitude_deg = 20;      // yaw swing
  double odometry_noise_m = 0.002;     // per frame, each axis
  double odometry_noise_deg = 0.2;     // per frame, heading
  double odometry_scale_error = 0.01;  // drift: odometry overestimates travel by this fraction
  double moved_object_shift_m = 0.12;  // one object is moved this far by hand mid-sequence (0: none)
  int hide_frames = 30;                // a box stands in front of one object this many frames (0: none)
  bool blank_frame = true;             // one frame without any depth

  void visit(ParamVisitor& v);
  void validate() const;
};

struct SequenceFrame {
  Scene scene;                // in this frame's base frame; objects keep their label across frames
  Pose T_world_base;          // true robot pose (world = the base frame of frame 0)
  Pose odometry_T_prev_curr;  // measured base motion since the previous frame (identity at 0)
  double time_s = 0;
  bool blank = false;     // the sensor returned nothing
  int moved_label = -1;   // label of the object moved by hand before this frame, or -1
  int hidden_label = -1;  // label of the object a box put in front of it hides in this frame, or -1
};

// Everything `tablegrasp synth` reads from its parameters.
struct SynthParams {
  SceneParams scene;
  SensorParams sensor;
  SequenceParams sequence;
  void visit(ParamVisitor& v);
  void validate() const;
};

// A sequence at a table of `family` (one with objects on a table: not empty_table or no_table;
// InvalidArgument for those).
std::vector<SequenceFrame> generate_sequence(std::uint64_t seed, const SceneParams& scene, const SequenceParams& params,
                                             Family family = Family::kTabletop);

}  // namespace tablegrasp::sim
