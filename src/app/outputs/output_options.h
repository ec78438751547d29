// What the user asked to send or write beyond the window (--vmc, --export-csv), parsed once by
// the CLI (app/run_modes.h addRunOptions) and turned into sinks by makeSinks (sinks.h).
#pragma once

#include <string>

namespace mimic::app {

struct OutputOptions {
  std::string vmc;      // "HOST:PORT" or "HOST" (port 39539): VMC protocol over OSC/UDP; "" = off
  std::string csvPath;  // Live Link Face CSV, one row per displayed frame; "" = off
  bool any() const { return !vmc.empty() || !csvPath.empty(); }
};

}  // namespace mimic::app
