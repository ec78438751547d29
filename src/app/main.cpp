// mimic: real-time facial-expression imitation (N. Stoiber's 2010 thesis). main() only wires
// the command groups together; each lives in src/app/cmd_*.cpp.
#include <CLI/CLI.hpp>

#include "app/command.h"

int main(int argc, char** argv) {
  CLI::App app{"mimic - reads your facial expression and an avatar imitates it"};
  app.set_version_flag("--version", MIMIC_VERSION_STRING);
  app.require_subcommand(1);
  mimic::app::CommandContext context;
  app.add_option("--config", context.configPath,
                 "Config file (default: $MIMIC_CONFIG, else ./config/mimic.toml, else built-in "
                 "defaults)");
  mimic::app::registerReplayCommands(app, context);
  mimic::app::registerConfigCommands(app, context);
  mimic::app::registerDynamicsCommands(app, context);
  mimic::app::registerCalibrateCommands(app, context);
  mimic::app::registerTrackerCommands(app, context);
  mimic::app::registerLabelCommands(app, context);
  mimic::app::registerExportCommands(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return context.exitCode;
}
