// The pipeline: capture thread -> analysis thread (FitTracker: the 2.5D AAM fit, or dlib,
// -> FaceFit; with a person model the manifold reading of its appearance vector) -> main thread
// (app/main_thread.h: AvatarDriver -> AvatarPose -> {Presenter: composed view, sinks; trace}).
//
// Live runs use latest-wins mailboxes (a slow stage drops frames, never adds latency);
// replay runs use blocking bounded queues (nothing dropped, deterministic output). In a window
// fed in real time (live, or a paced replay) with no video written, the main thread draws only
// the newest analysed frame and skips the stale ones waiting behind it, as a player drops frames
// (core/display_policy.h), so a draw slower than the frame period costs frames shown, not
// latency; headless, and with --out, every analysed frame is drawn and written. Every
// datum keeps its frame's capture timestamp and sequence number; per-stage timings go to the
// trace. No exception crosses a thread: a failing stage closes its channels and reports.
//
// Every frame carries four timestamps on the monotonic clock (core/clock.h): capture (the
// driver's stamp; a file's media time is not on this clock), arrival (handed out by the source:
// for a paced file, when it was due), analysed (the analysis thread finished it) and displayed
// (the main thread showed it: window swap, video write, or the avatar step of a trace-only run).
// Latency is displayed minus capture in live runs, minus arrival for files; the trace has all
// four, the HUD the last frame's latency, the summary its percentiles (RunStats).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "analysis/fitting/fit_tracker.h"
#include "analysis/person_model/expression_reader.h"
#include "app/outputs/output_options.h"
#include "app/recorded_analysis.h"
#include "app/run_stats.h"
#include "avatar/drive/avatar_spec.h"
#include "capture/frame_source.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::app {

struct PipelineOptions {
  bool live = false;          // mailboxes (drop) instead of blocking queues
  bool paced = false;         // frames come in real time (a camera, a paced replay): in a window
                              // without --out, stale frames are skipped at the display
  bool headless = false;      // no window
  std::string outPath;        // overlay video, optional
  std::string tracePath;      // JSONL trace, optional
  int64_t maxFrames = -1;     // stop after this many frames (-1 = all): captured (replay, where
                              // all are processed, and recordings, where all are saved),
                              // processed (live, where mailboxes drop some)
  std::string title = "mimic";
  const analysis::ExpressionReader* reader = nullptr;  // person model: read expressions
  bool readLayout = false;    // camera + large disk (mimic read) instead of camera + avatar
  cv::Size viewSize{1280, 720};
  avatar::AvatarSpec avatar;  // as the CLI parsed it (avatar/drive/avatar_spec.h)
  OutputOptions outputs;      // --vmc, --export-csv (app/outputs/): the pose stream sent on
  // Recording (mimic record): called on the capture thread with every captured frame before it
  // enters the analysis mailbox, so it sees the frames live mode drops; an error stops the run
  // and is returned after the outputs are completed.
  std::function<core::Result<void>(const capture::Frame&)> onCaptured;
  bool traceAppend = false;   // trace lines on disk as written (a session's trace.jsonl)
  // Soak reports: every this many microseconds of run, log a window of latency, frame times and
  // resident memory (RunStats); 0 = none.
  int64_t reportEveryUs = 0;
  // A session's recorded analysis (replay --analysis recorded): each frame's FaceFit comes from
  // it instead of the tracker (runPipeline's tracker may then be null); frames it has no line
  // for (the live run dropped them) are skipped and counted. The reading is still computed from
  // the recorded appearance when there is a person model.
  const RecordedAnalysis* recorded = nullptr;
};

struct PipelineSummary {
  int64_t framesCaptured = 0;
  int64_t framesProcessed = 0;  // frames the main thread drew (trace lines): shown
  int64_t framesAnalysed = 0;   // frames the analysis thread handed to the main thread
  // Analysed but not shown: replaced in the live mailbox, skipped at the display for a newer one
  // (a window fed in real time), or left when the run stopped. framesAnalysed =
  // framesProcessed + framesSkipped.
  int64_t framesSkipped = 0;
  // Captured but never analysed: replaced in the live capture mailbox, or left when the run
  // stopped. framesCaptured = framesAnalysed + framesNotAnalysed + framesUnanalysed.
  int64_t framesNotAnalysed = 0;
  bool skipStale = false;       // the run skipped stale frames at the display
  int64_t framesTracked = 0;    // of those, status ok
  int64_t framesRead = 0;       // of those, read on the manifold (person model)
  int64_t framesDropped = 0;    // live only: replaced in a mailbox (either) before being used
  int64_t framesUnanalysed = 0; // with a recorded analysis: frames it has no line for (skipped)
  double seconds = 0;
  bool interrupted = false;     // Ctrl-C or window closed
  std::optional<core::Error> sourceError;  // the source broke (after the frames it gave)
  // Latency (capture to display) and frame times of the displayed frames; soak windows.
  std::shared_ptr<const RunStats> stats;
};

// `tracker` analyses each frame; it may be null only with options.recorded.
// Runs until the source ends, breaks, or the user interrupts. Returns an error only when the
// run could not start or an output could not be written; a broken source is reported in the
// summary, after every frame it delivered was processed and the outputs were completed.
core::Result<PipelineSummary> runPipeline(capture::FrameSource& source,
                                          analysis::FitTracker* tracker,
                                          const core::Config& config,
                                          const PipelineOptions& options);

// Installs SIGINT/SIGTERM handlers that request a clean stop of runPipeline().
void installInterruptHandlers();

}  // namespace mimic::app
