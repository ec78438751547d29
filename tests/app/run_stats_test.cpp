// Latency and soak statistics: RunStats's windows and drift on synthetic times, and a paced
// replay through the binary whose trace timestamps, printed percentiles and soak windows are
// checked against each other.
#include "app/run_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/duration_histogram.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

TEST(RunStats, WindowsCloseEachPeriodAndGiveTheDrift) {
  const int64_t start = 1'000'000;
  RunStats stats(start, /*reportEveryUs=*/1'000'000);
  // 25 fps for 3.5 s; the display time grows from 10 ms to 20 ms after 2 s (a slow leak would
  // look like this), latency is display time + 5 ms, analysis a constant 7 ms.
  int64_t t = start;
  for (int i = 0; i < 88; ++i) {
    t += 40'000;
    const int64_t display = t - start < 2'000'000 ? 10'000 : 20'000;
    stats.add(t, display + 5'000, 7'000, display);
  }
  EXPECT_EQ(stats.windows(), 3);  // closed at 1, 2 and 3 s
  stats.finish(t);
  EXPECT_EQ(stats.windows(), 4);  // and the partial last one
  ASSERT_TRUE(stats.firstWindow());
  ASSERT_TRUE(stats.lastWindow());
  const RunWindow& a = *stats.firstWindow();
  const RunWindow& b = *stats.lastWindow();
  EXPECT_EQ(a.frames, 25);
  EXPECT_NEAR(a.fps, 25.0, 1e-9);
  EXPECT_NEAR(a.startS, 0.0, 1e-9);
  EXPECT_NEAR(a.endS, 1.0, 1e-9);
  // All samples of a window equal: the percentile is the value itself (DurationHistogram reports
  // a bin's upper edge, but never more than the maximum).
  EXPECT_NEAR(a.displayP50Ms, 10.0, 1e-9);
  EXPECT_NEAR(a.latencyP50Ms, 15.0, 1e-9);
  EXPECT_NEAR(a.analysisP50Ms, 7.0, 1e-9);
  EXPECT_NEAR(b.displayP50Ms, 20.0, 1e-9);
  EXPECT_EQ(b.frames, 88 - 75);
  EXPECT_GT(a.residentMiB, 1.0);  // this test process's own memory
  EXPECT_EQ(stats.display().count(), 88);
  const std::string drift = stats.driftLine();
  EXPECT_NE(drift.find("display p50 10.0 -> 20.0 ms (+100.0%)"), std::string::npos) << drift;
  EXPECT_NE(drift.find("analysis p50 7.0 -> 7.0 ms (+0.0%)"), std::string::npos) << drift;
}

TEST(RunStats, NoReportingKeepsOnlyTheRun) {
  RunStats stats(0, 0);
  EXPECT_EQ(stats.summaryLine(), "");
  for (int i = 1; i <= 100; ++i) stats.add(i * 100'000, i * 1000, 2000, 3000);
  stats.finish(10'000'000);
  EXPECT_EQ(stats.windows(), 0);
  EXPECT_EQ(stats.driftLine(), "");
  // Latencies 1..100 ms: p50 50, p90 90, p99 99 (each its bin's upper edge), max 100; the
  // constant analysis and display times are themselves.
  EXPECT_EQ(stats.summaryLine(),
            "latency p50 50.1, p90 90.1, p99 99.1, max 100.0 ms (capture to display); "
            "analysis p50 2.0 ms; display p50 3.0 ms");
}

TEST(ResidentMemory, GrowsWhenThePageIsTouched) {
  const double before = residentMiB();
  std::vector<char> block(64 << 20);
  for (size_t i = 0; i < block.size(); i += 4096) block[i] = 1;  // fault every page in
  const double after = residentMiB();
  EXPECT_GT(after - before, 60.0) << before << " -> " << after;
  EXPECT_EQ(block[4096], 1);
}

// The nearest-rank percentile of the trace's own latency_us values (an independent route to the
// number the summary prints).
double tracePercentileMs(std::vector<int64_t> us, double p) {
  std::sort(us.begin(), us.end());
  const size_t rank = std::max<size_t>(1, static_cast<size_t>(std::ceil(p / 100.0 * us.size())));
  return us[rank - 1] / 1000.0;
}

double printedValue(const std::string& err, const std::string& key) {
  const size_t at = err.find(key);
  if (at == std::string::npos) return -1;
  return std::stod(err.substr(at + key.size()));
}

// A paced replay played twice (--loop 2): every frame's four timestamps are ordered, its latency
// is displayed minus arrival, no frame arrives before its media time is due, sequence and media
// time continue across the seam, and the printed percentiles are those of the trace's latencies.
TEST(LatencyReplay, PacedLoopCarriesOrderedTimesAndPrintsItsPercentiles) {
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
  const std::string trace = testing::processTmp() + "/latency.jsonl";
  const testing::RunResult r =
      testing::runMimic("replay " + video + " --headless --pace realtime --loop 2 " +
                            "--report-every 1 --trace " + trace,
                        "latency");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto lines = core::readCompleteLines(trace);
  ASSERT_TRUE(lines) << lines.error().message;
  ASSERT_EQ(lines->lines.size(), 144u);  // 72 frames, twice
  std::vector<int64_t> latencies;
  int64_t firstArrival = 0, firstTs = 0, lastTs = -1;
  for (size_t i = 0; i < lines->lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines->lines[i]);
    ASSERT_EQ(j["seq"].get<int64_t>(), static_cast<int64_t>(i));
    const auto& t = j["times_us"];
    const int64_t ts = j["ts_us"], capture = t["capture"], arrival = t["arrival"],
                  analysed = t["analysed"], displayed = t["displayed"];
    EXPECT_EQ(capture, ts);
    EXPECT_LE(arrival, analysed) << i;
    EXPECT_LE(analysed, displayed) << i;
    EXPECT_EQ(j["latency_us"].get<int64_t>(), displayed - arrival) << i;
    EXPECT_GT(ts, lastTs) << "media time continues across the loop's seam, frame " << i;
    lastTs = ts;
    if (i % 72 == 0) {  // each pass is paced from its own start (LoopingSource)
      firstArrival = arrival;
      firstTs = ts;
    }
    // Pacing: never early (1 ms for the clock's rounding).
    EXPECT_GE(arrival - firstArrival, ts - firstTs - 1000) << i;
    latencies.push_back(j["latency_us"]);
  }
  // The summary's percentiles are the trace's, to the histogram's bin: 0.1 ms below 2 s, 10 ms
  // above (latencies pass 2 s under the sanitizers).
  for (auto [key, p] : {std::pair{"latency p50 ", 50.0}, {", p90 ", 90.0}, {", p99 ", 99.0}}) {
    const double printed = printedValue(r.err, key);
    const double exact = tracePercentileMs(latencies, p);
    using core::DurationHistogram;
    const double bin = (exact * 1000 < DurationHistogram::kFineEndUs ? DurationHistogram::kBinUs
                                                                      : DurationHistogram::kCoarseBinUs) / 1000.0;
    EXPECT_GE(printed, exact - 0.05) << key << r.err;
    EXPECT_LE(printed, exact + bin + 0.05) << key << r.err;
  }
  // A window reported each second (--report-every 1), then the drift between the first and
  // last. The windows together hold every displayed frame; each but the last spans at least the
  // period (it closes on the first frame after it) and not much more (a paced frame comes every
  // 1/fps); so a paced run of lastTs seconds of media has at least floor(lastTs) windows.
  int windows = 0;
  long long framesInWindows = 0;
  std::vector<double> spans;
  for (size_t at = r.out.find("] run "); at != std::string::npos; at = r.out.find("] run ", at + 1)) {
    long long frames = 0;
    double fps = 0;
    const size_t colon = r.out.find(" min: ", at);
    ASSERT_NE(colon, std::string::npos) << r.out;
    ASSERT_EQ(std::sscanf(r.out.c_str() + colon, " min: %lld frames (%lf fps)", &frames, &fps), 2)
        << r.out.substr(at, 120);
    ++windows;
    framesInWindows += frames;
    spans.push_back(fps > 0 ? frames / fps : 0);
  }
  EXPECT_EQ(framesInWindows, 144) << r.out;
  EXPECT_GE(windows, static_cast<int>(lastTs / 1'000'000)) << r.out;
  for (size_t w = 0; w + 1 < spans.size(); ++w) {
    EXPECT_GE(spans[w], 0.95) << "window " << w << "\n" << r.out;  // fps is printed to 0.1
    EXPECT_LE(spans[w], 1.5) << "window " << w << "\n" << r.out;
  }
  EXPECT_NE(r.err.find("replay: drift over "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("RSS "), std::string::npos) << r.err;
}

TEST(LatencyReplay, LoopOfAMissingFileFailsNamingIt) {
  const testing::RunResult r =
      testing::runMimic("replay /nonexistent/clip.webm --headless --loop 3", "loop_missing");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/nonexistent/clip.webm"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mimic::app
