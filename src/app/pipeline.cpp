#include "app/pipeline.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <spdlog/spdlog.h>
#include <thread>

#include "core/channel.h"
#include "core/clock.h"
#include "core/display_policy.h"
#include "core/stage_timings.h"
#include "app/main_thread.h"

namespace mimic::app {
namespace {

std::atomic<bool> gInterrupt{false};

extern "C" void onSignal(int) { gInterrupt.store(true); }

struct CapturedFrame {
  capture::FramePtr frame;
  core::StageTimings timings;
};

template <class T>
std::unique_ptr<core::Channel<T>> makeChannel(bool live, int capacity) {
  if (live) return std::make_unique<core::LatestMailbox<T>>();
  return std::make_unique<core::BoundedQueue<T>>(static_cast<size_t>(capacity));
}

// Processing rate over the last kWindow frames. An average over a window (not a smoothed
// instantaneous rate) because frames arrive in bursts when a queue drains.
class RateMeter {
 public:
  double tick(int64_t nowUs) {
    const bool full = count_ == kWindow;
    const int64_t first = full ? times_[next_] : times_[0];  // oldest tick kept
    const int intervals = full ? kWindow : count_;
    times_[next_] = nowUs;
    next_ = (next_ + 1) % kWindow;
    if (!full) ++count_;
    return intervals > 0 && nowUs > first ? intervals * 1e6 / static_cast<double>(nowUs - first)
                                          : 0.0;
  }

 private:
  static constexpr int kWindow = 30;
  std::array<int64_t, kWindow> times_{};
  int next_ = 0;
  int count_ = 0;
};

// What the three threads share for one run.
struct Run {
  std::unique_ptr<core::Channel<CapturedFrame>> captured;
  std::unique_ptr<core::Channel<AnalysedFrame>> analysed;
  std::optional<core::Error> sourceError;
  std::optional<core::Error> recordError;  // options.onCaptured failed
  std::atomic<int64_t> framesCaptured{0};
  std::atomic<int64_t> framesAnalysed{0};
  // Frames a stage held when the run stopped (its push found the next channel closed).
  std::atomic<int64_t> capturedAtStop{0}, analysedAtStop{0};
  std::atomic<int64_t> framesUnanalysed{0};  // recorded analysis: frames it has no line for
  std::atomic<bool> trackerEnabled{true};    // the 't' shortcut
  core::DisplayPolicy display{false, 0};
  // --max-frames counts captured frames where nothing is dropped (replay) or every captured
  // frame is kept (a recording), processed frames in live runs (the mailbox drops some).
  bool countCaptured = true;
};

// The capture thread: the source's frames into the analysis channel (and to onCaptured first).
void captureLoop(capture::FrameSource& source, const PipelineOptions& options, Run& run) {
  for (;;) {
    // Live: the main thread counts (the mailboxes drop frames a slow stage has no time for).
    if (run.countCaptured && options.maxFrames >= 0 &&
        run.framesCaptured.load() >= options.maxFrames)
      break;
    const int64_t t0 = core::monotonicNowUs();
    auto next = source.next();
    if (!next) {
      run.sourceError = next.error();
      break;
    }
    if (!next->has_value()) break;
    CapturedFrame item;
    item.timings.set("capture", core::monotonicNowUs() - t0);
    item.frame = std::make_shared<const capture::Frame>(std::move(**next));
    if (options.onCaptured) {
      if (auto recorded = options.onCaptured(*item.frame); !recorded) {
        run.recordError = recorded.error();
        break;
      }
    }
    ++run.framesCaptured;
    if (!run.captured->push(std::move(item))) {
      ++run.capturedAtStop;
      break;
    }
  }
  run.captured->close();
}

// The analysis thread: each frame tracked (or its recorded analysis looked up) and read.
void analysisLoop(analysis::FitTracker* tracker, const PipelineOptions& options, Run& run) {
  while (auto item = run.captured->pop()) {
    const int64_t t0 = core::monotonicNowUs();
    AnalysedFrame out;
    const analysis::FaceFit* recorded = nullptr;
    if (options.recorded) {
      recorded = options.recorded->find(item->frame->seq);
      if (!recorded) {  // the live run never analysed this frame
        ++run.framesUnanalysed;
        continue;
      }
    }
    if (!run.trackerEnabled.load(std::memory_order_relaxed)) {
      out.face.seq = item->frame->seq;
      out.face.timestampUs = item->frame->timestampUs;
    } else if (recorded) {
      out.face = *recorded;
    } else {
      out.face = tracker->track(item->frame->bgr, item->frame->seq, item->frame->timestampUs);
    }
    out.timings = item->timings;
    out.timings.set(recorded ? "recorded" : "track", core::monotonicNowUs() - t0);
    if (options.reader && out.face.ok() &&
        out.face.appearance.size() == options.reader->model().aam.appearance.numModes()) {
      const int64_t t1 = core::monotonicNowUs();
      out.reading = options.reader->readAppearance(out.face.appearance);
      out.timings.set("read", core::monotonicNowUs() - t1);
    }
    out.frame = std::move(item->frame);
    out.analysedUs = core::monotonicNowUs();
    out.analysisUs = out.analysedUs - t0;
    ++run.framesAnalysed;
    if (!run.analysed->push(std::move(out))) {
      ++run.analysedAtStop;
      break;
    }
  }
  run.analysed->close();
}

MainThreadOptions mainThreadOptions(capture::FrameSource& source, const core::Config& config,
                                    const PipelineOptions& options, bool trace) {
  MainThreadOptions m;
  PresenterOptions& view = m.view;
  view.layout = options.readLayout ? render::ViewLayout::kRead : render::ViewLayout::kImitate;
  view.viewSize = options.viewSize;
  view.window = !options.headless;
  view.title = options.title;
  view.outPath = options.outPath;
  view.codec = config.output.codec;
  view.fps = source.nominalFps();
  view.source = source.describe();
  m.draw = !options.headless || !options.outPath.empty();
  // Headless with only a trace, the avatar is still driven (the trace's "avatar"); in read, for
  // the outputs and for --react (the HUD and the trace say which rule fires).
  m.avatar = (!options.readLayout && (m.draw || trace)) || options.outputs.any() ||
             !options.avatar.reactPath.empty();
  m.spec = options.avatar;
  m.outputs = options.outputs;
  m.live = options.live;
  return m;
}

// The main thread until the analysis ends, the user interrupts, or an output fails: each
// analysed frame through the main thread's stages, the avatar at display rate in between.
core::Result<void> mainLoop(MainThread& main, const PipelineOptions& options, Run& run,
                            RunStats& stats, PipelineSummary& summary,
                            const std::function<void()>& stopUpstream) {
  RateMeter rate;
  AnalysedFrame item;
  core::DisplayPolicy& policy = run.display;
  for (;;) {
    if (gInterrupt.load() || main.closeRequested()) {
      summary.interrupted = true;
      stopUpstream();
      return {};
    }
    // A window fed in real time shows the newest frame waiting (the older ones are skipped).
    const core::PopStatus status =
        policy.skipStale() ? run.analysed->popNewestFor(item, std::chrono::milliseconds(10))
                           : run.analysed->popFor(item, std::chrono::milliseconds(10));
    if (status == core::PopStatus::kTimeout) {
      // In a window the avatar moves at display rate between analysis results: at most 60 times
      // a second, never busier than half the time (a software renderer takes tens of ms a
      // panel, and the next frame and the analysis thread need the cores too), and not into the
      // next frame's due time (core/display_policy.h).
      const int64_t now = core::monotonicNowUs();
      if (!options.headless && policy.refreshDue(now)) {
        if (auto shown = main.idle(now); !shown) return shown;
        policy.refreshed(now, core::monotonicNowUs());
      }
      continue;
    }
    if (status == core::PopStatus::kClosed) return {};

    const int64_t t0 = core::monotonicNowUs();
    const double fps = rate.tick(t0);
    policy.frameTaken(options.live ? item.frame->timestampUs : item.frame->arrivalUs);
    int64_t displayedUs = 0, latencyUs = 0;
    if (auto shown = main.frame(item, fps, displayedUs, latencyUs); !shown) return shown;
    policy.frameDrawn(t0, displayedUs);
    stats.add(displayedUs, latencyUs, item.analysisUs, displayedUs - t0);
    ++summary.framesProcessed;
    if (item.face.ok()) ++summary.framesTracked;
    if (item.reading.valid) ++summary.framesRead;
    if (!run.countCaptured && options.maxFrames >= 0 &&
        summary.framesProcessed >= options.maxFrames) {
      stopUpstream();
      return {};
    }
  }
}

}  // namespace

void installInterruptHandlers() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

core::Result<PipelineSummary> runPipeline(capture::FrameSource& source,
                                          analysis::FitTracker* tracker,
                                          const core::Config& config,
                                          const PipelineOptions& options) {
  if (!tracker && !options.recorded)
    return core::fail("runPipeline: no tracker and no recorded analysis");
  gInterrupt.store(false);
  PipelineSummary summary;
  std::optional<TraceWriter> trace;
  if (!options.tracePath.empty()) {
    auto opened = options.traceAppend ? TraceWriter::openAppend(options.tracePath)
                                      : TraceWriter::open(options.tracePath);
    if (!opened) return std::unexpected(opened.error());
    trace.emplace(std::move(*opened));
  }
  Run run;
  MainThread main(mainThreadOptions(source, config, options, trace.has_value()), options.reader,
                  trace ? &*trace : nullptr, run.trackerEnabled);
  // A replay opens the main thread's stages (avatar loaded, window opened) before capture
  // starts, so that its first frames do not wait seconds in the blocking queues and carry the
  // start-up as latency. A live run starts capturing first: the mailboxes keep replacing the
  // camera's stale start-up frames while the avatar loads (a recording saves them all), and the
  // first frame shown is fresh.
  if (!options.live) {
    if (auto opened = main.open(); !opened) return std::unexpected(opened.error());
  }
  run.captured = makeChannel<CapturedFrame>(options.live, config.pipeline.queueCapacity);
  run.analysed = makeChannel<AnalysedFrame>(options.live, config.pipeline.queueCapacity);
  run.countCaptured = !options.live || static_cast<bool>(options.onCaptured);
  // A window fed in real time, with no video to write every frame to, skips stale frames.
  const bool skipStale = !options.headless && options.outPath.empty() && options.paced;
  const double fps = source.nominalFps();
  run.display = core::DisplayPolicy(
      skipStale, skipStale && fps > 0 ? static_cast<int64_t>(1e6 / fps) : 0);
  const int64_t startUs = core::monotonicNowUs();
  std::thread captureThread([&] { captureLoop(source, options, run); });
  std::thread analysisThread([&] { analysisLoop(tracker, options, run); });

  // Main thread: the avatar, the presenter (GLFW needs the main thread) and the trace.
  auto stopUpstream = [&] {
    source.interrupt();
    run.captured->close();
    run.analysed->close();
  };
  auto stats = std::make_shared<RunStats>(startUs, options.reportEveryUs);
  core::Result<void> outcome;
  if (options.live) outcome = main.open();
  if (outcome) outcome = mainLoop(main, options, run, *stats, summary, stopUpstream);
  if (!outcome) stopUpstream();
  captureThread.join();
  analysisThread.join();

  summary.framesCaptured = run.framesCaptured.load();
  summary.framesDropped = static_cast<int64_t>(run.captured->dropped() + run.analysed->dropped());
  summary.framesAnalysed = run.framesAnalysed.load();
  summary.framesSkipped = static_cast<int64_t>(run.analysed->dropped() + run.analysed->skipped() +
                                               run.analysed->size()) +
                          run.analysedAtStop.load();
  summary.framesNotAnalysed =
      static_cast<int64_t>(run.captured->dropped() + run.captured->size()) +
      run.capturedAtStop.load();
  summary.skipStale = skipStale;
  summary.framesUnanalysed = run.framesUnanalysed.load();
  summary.seconds = (core::monotonicNowUs() - startUs) / 1e6;
  summary.sourceError = run.sourceError;
  stats->finish(core::monotonicNowUs());
  summary.stats = stats;
  if (!outcome) return std::unexpected(outcome.error());
  // Complete the outputs even after a broken source or Ctrl-C: what was processed is kept.
  if (auto done = main.finish(); !done) return std::unexpected(done.error());
  if (trace) {
    if (auto done = trace->finish(); !done) return std::unexpected(done.error());
  }
  if (run.recordError) return std::unexpected(*run.recordError);
  return summary;
}

}  // namespace mimic::app
