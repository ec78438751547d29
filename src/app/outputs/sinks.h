// The run's output sinks, made once from the command line's OutputOptions (output_options.h)
// and the avatar's morph channels; the main thread (app/main_thread.h) feeds them.
#pragma once

#include <memory>
#include <vector>

#include "analysis/person_model/expression_reader.h"
#include "app/outputs/output_options.h"
#include "app/outputs/pose_sink.h"
#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::app {

// Fails (naming the option and what is wrong) when an output cannot be opened: a malformed
// --vmc address, a CSV file that cannot be created. `reader` may be null (no person model).
core::Result<std::vector<std::unique_ptr<PoseSink>>> makeSinks(
    const OutputOptions& options, const avatar::AvatarModel& avatar,
    const analysis::ExpressionReader* reader);

}  // namespace mimic::app
