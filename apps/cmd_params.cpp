// tablegrasp params: every parameter with its unit, default and meaning (docs/parameters.md).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "tablegrasp/io/params_file.hpp"

namespace tablegrasp::app {

std::function<int()> add_params_command(CLI::App& app) {
  auto options = std::make_shared<ParamOptions>();
  CLI::App* command =
      app.add_subcommand("params", "print every parameter as a Markdown table: name, unit, value, meaning");
  add_param_options(*command, *options);
  return [command, options] {
    if (!command->parsed()) return -1;
    return run_command("params", [&] {
      AppParams params;
      if (resolve_params(*options, params)) return;
      std::cout << io::params_to_markdown([&params](ParamVisitor& v) { params.visit(v); });
    });
  };
}

}  // namespace tablegrasp::app
