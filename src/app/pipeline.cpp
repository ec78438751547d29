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
#include "render/frame_sink.h"
#include "render/overlay.h"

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
  analysis::FaceObservation face;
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

}  // namespace

void installInterruptHandlers() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

core::Result<PipelineSummary> runPipeline(capture::FrameSource& source,
                                          analysis::FaceTracker& tracker,
                                          const core::Config& config,
                                          const PipelineOptions& options) {
  gInterrupt.store(false);
  PipelineSummary summary;
  std::optional<TraceWriter> trace;
  if (!options.tracePath.empty()) {
    auto opened = TraceWriter::open(options.tracePath);
    if (!opened) return std::unexpected(opened.error());
    trace.emplace(std::move(*opened));
  }

  auto captured = makeChannel<CapturedFrame>(options.live, config.pipeline.queueCapacity);
  auto analysed = makeChannel<AnalysedFrame>(options.live, config.pipeline.queueCapacity);
  std::optional<core::Error> sourceError;
  std::atomic<int64_t> framesCaptured{0};
  const int64_t startUs = core::monotonicNowUs();

  std::thread captureThread([&] {
    for (;;) {
      if (options.maxFrames >= 0 && framesCaptured.load() >= options.maxFrames) break;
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
      ++framesCaptured;
      if (!captured->push(std::move(item))) break;
    }
    captured->close();
  });

  std::thread analysisThread([&] {
    while (auto item = captured->pop()) {
      const int64_t t0 = core::monotonicNowUs();
      AnalysedFrame out;
      out.face = tracker.track(item->frame->bgr, item->frame->seq, item->frame->timestampUs);
      out.timings = item->timings;
      out.timings.set("track", core::monotonicNowUs() - t0);
      out.frame = std::move(item->frame);
      if (!analysed->push(std::move(out))) break;
    }
    analysed->close();
  });

  // Main thread: sinks (GLFW needs the main thread) and the trace.
  auto stopUpstream = [&] {
    source.interrupt();
    captured->close();
    analysed->close();
  };
  core::Result<void> outcome;
  std::unique_ptr<render::FrameSink> video, window;
  render::HudInfo hud;
  hud.source = source.describe();
  RateMeter rate;
  cv::Mat canvas;
  AnalysedFrame item;
  for (;;) {
    if (gInterrupt.load() || (window && window->closeRequested())) {
      summary.interrupted = true;
      stopUpstream();
      break;
    }
    const core::PopStatus status = analysed->popFor(item, std::chrono::milliseconds(20));
    if (status == core::PopStatus::kTimeout) continue;
    if (status == core::PopStatus::kClosed) break;

    const int64_t t0 = core::monotonicNowUs();
    hud.fps = rate.tick(t0);
    // Latency only means something when timestamps are on the monotonic clock (live).
    hud.latencyMs = options.live ? (t0 - item.frame->timestampUs) / 1000.0 : -1;
    render::drawLandmarkOverlay(item.frame->bgr, item.face, hud, canvas);
    if (!video && !options.outPath.empty()) {
      auto opened = render::openVideoFileSink(options.outPath, config.output.codec,
                                              source.nominalFps(), canvas.size());
      if (!opened) { outcome = std::unexpected(opened.error()); stopUpstream(); break; }
      video = std::move(*opened);
    }
    if (!window && !options.headless) {
      auto opened = render::openWindowSink(options.title, canvas.size());
      if (!opened) { outcome = std::unexpected(opened.error()); stopUpstream(); break; }
      window = std::move(*opened);
    }
    if (video) {
      if (auto shown = video->show(canvas); !shown) { outcome = shown; stopUpstream(); break; }
    }
    if (window) {
      if (auto shown = window->show(canvas); !shown) { outcome = shown; stopUpstream(); break; }
    }
    item.timings.set("render", core::monotonicNowUs() - t0);
    if (trace) trace->write(item.face, item.timings);
    ++summary.framesProcessed;
    if (item.face.status == analysis::TrackStatus::kOk) ++summary.framesTracked;
  }
  captureThread.join();
  analysisThread.join();

  summary.framesCaptured = framesCaptured.load();
  summary.framesDropped = static_cast<int64_t>(captured->dropped() + analysed->dropped());
  summary.seconds = (core::monotonicNowUs() - startUs) / 1e6;
  summary.sourceError = sourceError;
  if (!outcome) return std::unexpected(outcome.error());
  // Complete the outputs even after a broken source or Ctrl-C: what was processed is kept.
  if (video) {
    if (auto done = video->finish(); !done) return std::unexpected(done.error());
  }
  if (trace) {
    if (auto done = trace->finish(); !done) return std::unexpected(done.error());
  }
  return summary;
}

}  // namespace mimic::app
