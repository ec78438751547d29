#include <cstdio>

#include "app/command.h"

namespace mimic::app {

void registerConfigCommands(CLI::App& app, CommandContext& context) {
  CLI::App* cmd = app.add_subcommand("config", "Show or check the configuration");
  auto print = std::make_shared<bool>(false);
  cmd->add_flag("--print", *print, "Print the effective configuration (defaults + file) as TOML");
  cmd->callback([&context, print] {
    const core::Config* config = context.config();
    if (!config) return;  // error already printed
    if (*print) std::fputs(core::toToml(*config).c_str(), stdout);
    else std::puts("configuration is valid (use --print to show it)");
  });
}

}  // namespace mimic::app
