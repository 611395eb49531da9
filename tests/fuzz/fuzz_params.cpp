// Parameter files (YAML and JSON) and --set overrides on any text, into every parameter struct the
// CLI reads; what is accepted must then pass or fail validation with a typed error.
#include "../../apps/app_params.hpp"
#include "fuzz_common.hpp"
#include "tablegrasp/io/params_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tablegrasp;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  app::AppParams params;
  const io::VisitParams visit = [&params](ParamVisitor& v) { params.visit(v); };
  fuzz::refused_or_done([&] {
    switch (data[0] % 3) {
      case 0: io::load_params_text(text, true, visit, "fuzz.yaml"); break;
      case 1: io::load_params_text(text, false, visit, "fuzz.json"); break;
      default:  // one --set per line
        for (std::size_t start = 0; start <= text.size();) {
          const std::size_t end = std::min(text.find('\n', start), text.size());
          io::apply_param_assignment(text.substr(start, end - start), visit);
          start = end + 1;
        }
    }
    params.validate();
    io::load_params_text(io::params_to_json(visit), false, visit, "round trip");  // what was read writes back
  });
  return 0;
}
