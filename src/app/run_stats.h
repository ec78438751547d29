// Latency and frame-time statistics of one pipeline run, for its summary and for soak reports
// (mimic replay --loop N --report-every S).
//
// Fed once per displayed frame on the main thread with the frame's glass-to-display latency
// (capture timestamp -> shown; for files, the time the paced source delivered the frame stands
// for the capture), its analysis time (the tracker and the manifold reading) and its display
// time (motion models, avatar render, composition, sink). Keeps whole-run histograms and, when
// reporting, one window per period: each closed window is logged with the process's resident
// memory, and the first and last windows give the drift over the run. add() does not allocate.
// Not thread-safe: the main thread only.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/duration_histogram.h"

namespace mimic::app {

// What a window (or the run) looked like: medians and tails in ms, RSS in MiB.
struct RunWindow {
  double startS = 0, endS = 0;  // since the run started
  int64_t frames = 0;
  double fps = 0;
  double residentMiB = 0;
  double latencyP50Ms = -1, latencyP99Ms = -1;
  double analysisP50Ms = -1, displayP50Ms = -1, displayP99Ms = -1;
};

class RunStats {
 public:
  // reportEveryUs <= 0: no windows (whole-run histograms only).
  RunStats(int64_t startUs, int64_t reportEveryUs);

  void add(int64_t nowUs, int64_t latencyUs, int64_t analysisUs, int64_t displayUs);
  // Closes the last (partial) window; call once at the end of the run.
  void finish(int64_t nowUs);

  const core::DurationHistogram& latency() const { return latency_; }
  const core::DurationHistogram& analysis() const { return analysis_; }
  const core::DurationHistogram& display() const { return display_; }
  const std::optional<RunWindow>& firstWindow() const { return first_; }
  const std::optional<RunWindow>& lastWindow() const { return last_; }
  int windows() const { return windows_; }

  // "latency p50 41.2, p90 .., p99 .., max .. ms (capture to display); analysis p50 .. ms;
  // display p50 .. ms": the run summary's line; empty when no frame was displayed.
  std::string summaryLine() const;
  // "drift over 21.0 min: RSS 401.2 -> 402.0 MiB (+0.2%), display p50 30.1 -> 30.5 ms, ...";
  // empty with fewer than two windows.
  std::string driftLine() const;

  static std::string describe(const RunWindow& w);

 private:
  void closeWindow(int64_t nowUs);

  int64_t startUs_, reportEveryUs_, windowStartUs_;
  core::DurationHistogram latency_, analysis_, display_;     // the whole run
  core::DurationHistogram wLatency_, wAnalysis_, wDisplay_;  // the current window
  std::optional<RunWindow> first_, last_;
  int windows_ = 0;
};

// The process's resident set size in MiB (/proc/self/statm), or -1 when unreadable.
double residentMiB();

}  // namespace mimic::app
