#include "app/pipeline.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <spdlog/spdlog.h>
#include <thread>

#include "app/trace_writer.h"
#include "core/channel.h"
#include "core/clock.h"
#include "core/stage_timings.h"
#include "app/presenter.h"

namespace mimic::app {
namespace {

std::atomic<bool> gInterrupt{false};

extern "C" void onSignal(int) { gInterrupt.store(true); }

struct CapturedFrame {
  capture::FramePtr frame;
  core::StageTimings timings;
};

struct AnalysedFrame {
  capture::FramePtr frame;
  analysis::FaceFit face;
  analysis::ExpressionReading reading;
  core::StageTimings timings;
  int64_t analysedUs = 0;  // monotonic: the analysis thread finished this frame
  int64_t analysisUs = 0;  // time spent tracking and reading it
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

// The trace's "avatar" field: the pose the presenter's driver shows after this frame.
const TraceWriter::Avatar* avatarTrace(const Presenter* presenter, TraceWriter::Avatar& out) {
  const avatar::AvatarDriver* driver = presenter ? presenter->driver() : nullptr;
  if (!driver) return nullptr;
  constexpr float kRadToDeg = 57.29577951f;
  out.drive = avatar::toString(driver->mode());
  out.weights = driver->weights();
  out.names = presenter->channelNames();
  out.yawDeg = driver->head().yawRad * kRadToDeg;
  out.pitchDeg = driver->head().pitchRad * kRadToDeg;
  out.rollDeg = driver->head().rollRad * kRadToDeg;
  return &out;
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

  PresenterOptions view;
  view.layout = options.readLayout ? render::ViewLayout::kRead : render::ViewLayout::kImitate;
  view.viewSize = options.viewSize;
  view.window = !options.headless;
  view.title = options.title;
  view.outPath = options.outPath;
  view.codec = config.output.codec;
  view.fps = source.nominalFps();
  view.avatarPath = options.avatarPath;
  view.avatarLandmarksPath = options.avatarLandmarksPath;
  view.dynamicsPath = options.dynamicsPath;
  view.seed = options.seed;
  view.source = source.describe();
  view.drive = options.drive;
  view.draw = !options.headless || !options.outPath.empty();
  std::unique_ptr<Presenter> presenter;
  // Headless with only a trace, the presenter still drives the avatar (the trace's "avatar").
  const bool wantPresenter = !options.headless || !options.outPath.empty() || trace;
  // A replay creates it (avatar loaded, window opened) before capture starts, so that its first
  // frames do not wait seconds in the blocking queues and carry the start-up as latency. A live
  // run starts capturing first: the mailboxes keep replacing the camera's stale start-up frames
  // while the presenter loads (a recording saves them all), and the first frame shown is fresh.
  if (wantPresenter && !options.live) {
    auto created = Presenter::create(view, options.reader);
    if (!created) return std::unexpected(created.error());
    presenter = std::move(*created);
  }

  auto captured = makeChannel<CapturedFrame>(options.live, config.pipeline.queueCapacity);
  auto analysed = makeChannel<AnalysedFrame>(options.live, config.pipeline.queueCapacity);
  std::optional<core::Error> sourceError;
  std::optional<core::Error> recordError;  // options.onCaptured failed
  std::atomic<int64_t> framesCaptured{0};
  // --max-frames counts captured frames where nothing is dropped (replay) or every captured frame
  // is kept (a recording), processed frames in live runs (the mailbox drops some).
  const bool countCaptured = !options.live || static_cast<bool>(options.onCaptured);
  const int64_t startUs = core::monotonicNowUs();

  std::thread captureThread([&] {
    for (;;) {
      // Live: the main thread counts (the mailboxes drop frames a slow stage has no time for).
      if (countCaptured && options.maxFrames >= 0 && framesCaptured.load() >= options.maxFrames)
        break;
      const int64_t t0 = core::monotonicNowUs();
      auto next = source.next();
      if (!next) {
        sourceError = next.error();
        break;
      }
      if (!next->has_value()) break;
      CapturedFrame item;
      item.timings.set("capture", core::monotonicNowUs() - t0);
      item.frame = std::make_shared<const capture::Frame>(std::move(**next));
      if (options.onCaptured) {
        if (auto recorded = options.onCaptured(*item.frame); !recorded) {
          recordError = recorded.error();
          break;
        }
      }
      ++framesCaptured;
      if (!captured->push(std::move(item))) break;
    }
    captured->close();
  });

  std::atomic<bool> trackerEnabled{true};  // the 't' shortcut
  std::atomic<int64_t> framesUnanalysed{0};  // recorded analysis: frames it has no line for
  std::thread analysisThread([&] {
    while (auto item = captured->pop()) {
      const int64_t t0 = core::monotonicNowUs();
      AnalysedFrame out;
      const analysis::FaceFit* recorded = nullptr;
      if (options.recorded) {
        recorded = options.recorded->find(item->frame->seq);
        if (!recorded) {  // the live run never analysed this frame
          ++framesUnanalysed;
          continue;
        }
      }
      if (!trackerEnabled.load(std::memory_order_relaxed)) {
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
      if (!analysed->push(std::move(out))) break;
    }
    analysed->close();
  });

  // Main thread: the presenter (GLFW needs the main thread) and the trace.
  auto stopUpstream = [&] {
    source.interrupt();
    captured->close();
    analysed->close();
  };
  core::Result<void> outcome;
  if (wantPresenter && options.live) {
    auto created = Presenter::create(view, options.reader);
    if (!created) {
      outcome = std::unexpected(created.error());
      stopUpstream();
    } else {
      presenter = std::move(*created);
    }
  }
  RateMeter rate;
  AnalysedFrame item;
  TraceWriter::Avatar avatar;
  auto stats = std::make_shared<RunStats>(startUs, options.reportEveryUs);
  double lastLatencyMs = -1;  // the HUD shows the previous frame's (this one is not shown yet)
  constexpr int64_t kMinRefreshUs = 16667;
  int64_t lastDrawEndUs = 0, lastRefreshCostUs = 0;  // the main thread's last draw
  while (outcome) {
    if (gInterrupt.load() || (presenter && presenter->closeRequested())) {
      summary.interrupted = true;
      stopUpstream();
      break;
    }
    const core::PopStatus status = analysed->popFor(item, std::chrono::milliseconds(10));
    if (status == core::PopStatus::kTimeout) {
      // In a window the avatar moves at display rate between analysis results: at most 60 times
      // a second, and never busier than half the time (a software renderer takes tens of ms a
      // panel, and the next frame and the analysis thread need the cores too).
      const int64_t now = core::monotonicNowUs();
      if (presenter && !options.headless &&
          now - lastDrawEndUs >= std::max<int64_t>(kMinRefreshUs, lastRefreshCostUs)) {
        if (auto shown = presenter->refresh(now); !shown) {
          outcome = shown;
          stopUpstream();
          break;
        }
        lastDrawEndUs = core::monotonicNowUs();
        lastRefreshCostUs = lastDrawEndUs - now;
      }
      continue;
    }
    if (status == core::PopStatus::kClosed) break;

    const int64_t t0 = core::monotonicNowUs();
    const double fps = rate.tick(t0);
    if (presenter) {
      if (auto shown = presenter->present(*item.frame, item.face, item.reading, fps, lastLatencyMs);
          !shown) {
        outcome = shown;
        stopUpstream();
        break;
      }
      trackerEnabled.store(presenter->trackerEnabled(), std::memory_order_relaxed);
    }
    const int64_t displayedUs = core::monotonicNowUs();
    lastDrawEndUs = displayedUs;
    item.timings.set("render", displayedUs - t0);
    // A camera's stamp is on the monotonic clock; a file's media time is not: its frames count
    // from when the source handed them out.
    const int64_t glassUs = options.live ? item.frame->timestampUs : item.frame->arrivalUs;
    const int64_t latencyUs = displayedUs - glassUs;
    lastLatencyMs = latencyUs / 1000.0;
    stats->add(displayedUs, latencyUs, item.analysisUs, displayedUs - t0);
    if (trace) {
      const TraceWriter::Times times{item.frame->timestampUs, item.frame->arrivalUs,
                                     item.analysedUs, displayedUs, latencyUs};
      if (options.reader) {
        const analysis::ExpressionReading& r = item.reading;
        TraceWriter::Manifold m{r.valid, r.point.x, r.point.y, r.radius, r.error,
                                r.nearestDirection, options.reader->label(r.nearestDirection)};
        trace->write(item.face, item.timings, &m, avatarTrace(presenter.get(), avatar), &times);
      } else {
        trace->write(item.face, item.timings, nullptr, avatarTrace(presenter.get(), avatar),
                     &times);
      }
    }
    ++summary.framesProcessed;
    if (item.face.ok()) ++summary.framesTracked;
    if (item.reading.valid) ++summary.framesRead;
    if (!countCaptured && options.maxFrames >= 0 && summary.framesProcessed >= options.maxFrames) {
      stopUpstream();
      break;
    }
  }
  captureThread.join();
  analysisThread.join();

  summary.framesCaptured = framesCaptured.load();
  summary.framesDropped = static_cast<int64_t>(captured->dropped() + analysed->dropped());
  summary.framesUnanalysed = framesUnanalysed.load();
  summary.seconds = (core::monotonicNowUs() - startUs) / 1e6;
  summary.sourceError = sourceError;
  stats->finish(core::monotonicNowUs());
  summary.stats = stats;
  if (!outcome) return std::unexpected(outcome.error());
  // Complete the outputs even after a broken source or Ctrl-C: what was processed is kept.
  if (presenter) {
    if (auto done = presenter->finish(); !done) return std::unexpected(done.error());
  }
  if (trace) {
    if (auto done = trace->finish(); !done) return std::unexpected(done.error());
  }
  if (recordError) return std::unexpected(*recordError);
  return summary;
}

}  // namespace mimic::app
