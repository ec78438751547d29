// How subcommands plug into the `mimic` CLI (CLI11).
//
// Each command group lives in its own cmd_<name>.cpp and exposes one register function that
// adds its subcommands to the root app. A subcommand's callback does its work and stores the
// process exit code in `context.exitCode` (0 success, non-zero failure after printing a
// one-line "mimic: error: ..." message to stderr). Config is loaded lazily through
// `context.config()` so `--config` (a root option) is honoured.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "core/config.h"

namespace mimic::app {

struct CommandContext {
  std::string configPath;  // --config; empty = config/mimic.toml if present, else defaults
  int exitCode = 0;

  // The effective config, loaded once; prints the error and returns nullopt when invalid.
  const core::Config* config();

  // Prints "mimic: error: <message>" to stderr and sets exitCode = code.
  void fail(const std::string& message, int code = 1);

 private:
  std::optional<core::Config> loaded_;
};

void registerReplayCommands(CLI::App& app, CommandContext& context);    // replay, live, stubs
void registerConfigCommands(CLI::App& app, CommandContext& context);    // config --print
void registerDynamicsCommands(CLI::App& app, CommandContext& context);  // train/eval-dynamics
void registerCalibrateCommands(CLI::App& app, CommandContext& context); // calibrate, inspect
void registerTrackerCommands(CLI::App& app, CommandContext& context);   // eval-tracker
void registerLabelCommands(CLI::App& app, CommandContext& context);     // label
void registerExportCommands(CLI::App& app, CommandContext& context);    // export-gltf

}  // namespace mimic::app
