// libFuzzer target: the pipeline-trace reader (analysis::readFitTrace), as `replay <session>
// --analysis recorded` reads a session's trace.jsonl (app/recorded_analysis.h) and
// eval-tracker its traces, through a file: torn last lines, every field's faults. What
// RecordedAnalysis checks on top (a seq once only, one appearance length) is plain bookkeeping
// over the decoded records and is not fuzzed here (it lives in the app, which this tree does
// not build).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "analysis/fitting/fit_trace.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mimic::fuzz::writeScratchFile(
      "trace.jsonl", std::string_view(reinterpret_cast<const char*>(data), size));
  for (const bool strict : {true, false}) {
    mimic::analysis::FitTraceOptions options;
    options.requireSeq = options.requirePose = strict;
    auto trace = mimic::analysis::readFitTrace(path, options);
    if (!trace && trace.error().message.empty()) __builtin_trap();
  }
  return 0;
}
