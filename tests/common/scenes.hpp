#pragma once
// Test fixtures shared by the module tests: generated scenes rendered with their ground truth
// (the sim module depends on core only, so any module's tests may use it), and error messages.
#include <cstdint>
#include <functional>
#include <string>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

namespace tablegrasp::test {

struct RenderedScene {
  sim::Scene scene;
  sim::Rendering rendering;
};

inline RenderedScene render_scene(sim::Family family, std::uint64_t seed, int index, bool noise_free = false,
                                  int width = 640) {
  sim::SceneParams params;
  params.image_width_px = width;
  params.image_height_px = width * 3 / 4;
  RenderedScene f;
  f.scene = sim::generate_scene(family, seed, index, params);
  sim::SensorParams sensor;
  sensor.noise_free = noise_free;
  f.rendering = sim::render(f.scene, sensor, seed * 31 + std::uint64_t(index));
  return f;
}

// The message of the InvalidArgument `f` throws, or "" when it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace tablegrasp::test
