#pragma once
// The parameters every subcommand reads with --params and prints with --dump-params: the
// library's own structs, nested by section. Nothing here repeats a default.
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/sim/generator.hpp"

namespace tablegrasp::app {

struct AppParams {
  sim::SynthParams synth;

  void visit(ParamVisitor& v) {
    v.section("synth", "synthetic scenes (tablegrasp synth)", [this](ParamVisitor& s) { synth.visit(s); });
  }
  void validate() const { synth.validate(); }
};

}  // namespace tablegrasp::app
