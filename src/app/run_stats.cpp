#include "app/run_stats.h"

#include <cstdio>
#include <spdlog/spdlog.h>
#include <unistd.h>

namespace mimic::app {

double residentMiB() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long long sizePages = 0, residentPages = 0;
  const int read = std::fscanf(f, "%lld %lld", &sizePages, &residentPages);
  std::fclose(f);
  if (read != 2) return -1;
  return static_cast<double>(residentPages) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

RunStats::RunStats(int64_t startUs, int64_t reportEveryUs)
    : startUs_(startUs), reportEveryUs_(reportEveryUs), windowStartUs_(startUs) {}

void RunStats::add(int64_t nowUs, int64_t latencyUs, int64_t analysisUs, int64_t displayUs) {
  latency_.add(latencyUs);
  if (analysisUs >= 0) analysis_.add(analysisUs);
  display_.add(displayUs);
  if (reportEveryUs_ <= 0) return;
  wLatency_.add(latencyUs);
  if (analysisUs >= 0) wAnalysis_.add(analysisUs);
  wDisplay_.add(displayUs);
  if (nowUs - windowStartUs_ >= reportEveryUs_) closeWindow(nowUs);
}

void RunStats::finish(int64_t nowUs) {
  if (reportEveryUs_ > 0 && wDisplay_.count() > 0) closeWindow(nowUs);
}

void RunStats::closeWindow(int64_t nowUs) {
  RunWindow w;
  w.startS = (windowStartUs_ - startUs_) / 1e6;
  w.endS = (nowUs - startUs_) / 1e6;
  w.frames = wDisplay_.count();
  w.fps = w.endS > w.startS ? static_cast<double>(w.frames) / (w.endS - w.startS) : 0;
  w.residentMiB = residentMiB();
  w.latencyP50Ms = wLatency_.percentileMs(50);
  w.latencyP99Ms = wLatency_.percentileMs(99);
  w.analysisP50Ms = wAnalysis_.percentileMs(50);
  w.displayP50Ms = wDisplay_.percentileMs(50);
  w.displayP99Ms = wDisplay_.percentileMs(99);
  if (!first_) first_ = w;
  last_ = w;
  ++windows_;
  spdlog::info("{}", describe(w));
  wLatency_.clear();
  wAnalysis_.clear();
  wDisplay_.clear();
  windowStartUs_ = nowUs;
}

std::string RunStats::describe(const RunWindow& w) {
  char text[320];
  std::snprintf(text, sizeof text,
                "run %.1f-%.1f min: %lld frames (%.1f fps), RSS %.1f MiB, latency p50 %.1f p99 "
                "%.1f ms, analysis p50 %.1f ms, display p50 %.1f p99 %.1f ms",
                w.startS / 60, w.endS / 60, static_cast<long long>(w.frames), w.fps, w.residentMiB,
                w.latencyP50Ms, w.latencyP99Ms, w.analysisP50Ms, w.displayP50Ms, w.displayP99Ms);
  return text;
}

std::string RunStats::summaryLine() const {
  if (latency_.count() == 0) return {};
  char text[320];
  std::snprintf(text, sizeof text,
                "latency p50 %.1f, p90 %.1f, p99 %.1f, max %.1f ms (capture to display); "
                "analysis p50 %.1f ms; display p50 %.1f ms",
                latency_.percentileMs(50), latency_.percentileMs(90), latency_.percentileMs(99),
                latency_.maxMs(), analysis_.percentileMs(50), display_.percentileMs(50));
  return text;
}

std::string RunStats::driftLine() const {
  if (windows_ < 2 || !first_ || !last_) return {};
  const RunWindow& a = *first_;
  const RunWindow& b = *last_;
  auto pct = [](double from, double to) { return from > 0 ? (to - from) / from * 100 : 0.0; };
  char text[400];
  std::snprintf(text, sizeof text,
                "drift over %.1f min (first window -> last): RSS %.1f -> %.1f MiB (%+.1f%%), "
                "display p50 %.1f -> %.1f ms (%+.1f%%), analysis p50 %.1f -> %.1f ms (%+.1f%%), "
                "latency p50 %.1f -> %.1f ms, fps %.1f -> %.1f",
                b.endS / 60, a.residentMiB, b.residentMiB, pct(a.residentMiB, b.residentMiB),
                a.displayP50Ms, b.displayP50Ms, pct(a.displayP50Ms, b.displayP50Ms),
                a.analysisP50Ms, b.analysisP50Ms, pct(a.analysisP50Ms, b.analysisP50Ms),
                a.latencyP50Ms, b.latencyP50Ms, a.fps, b.fps);
  return text;
}

}  // namespace mimic::app
