// The run's output sinks, made once from the command line's OutputOptions (output_options.h);
// the main thread (app/main_thread.h) feeds them.
#pragma once

#include <memory>
#include <vector>

#include "app/outputs/output_options.h"
#include "app/outputs/pose_sink.h"
#include "core/error.h"

namespace mimic::app {

// Fails (naming the option and what is wrong) when an output cannot be opened: a malformed
// --vmc address, a CSV file that cannot be created.
core::Result<std::vector<std::unique_ptr<PoseSink>>> makeSinks(const OutputOptions& options);

}  // namespace mimic::app
