// `mimic live` through the fake_v4l2 LD_PRELOAD camera, run as a user runs it: end to end
// (exit 0, one trace line per frame, faces tracked, the video written), through a camera that
// vanishes mid-run, and on a camera with no usable format; where the frames go (captured =
// analysed + not analysed, analysed = shown + skipped) live and in a window, and a paced replay
// in a window that shows the newest frame while headless --out writes every one.
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>
#include <string>

#include "app/run_binary.h"
#include "fake_v4l2/fake_camera.h"

namespace mimic::capture::fakecam {
namespace {

// `mimic live` through the fake camera, as a user runs it.
class FakeCameraLive : public FakeCamera {
 protected:
  struct Trace {
    int lines = 0, ok = 0;
  };
  static Trace readTrace(const std::string& path) {
    Trace t;
    std::istringstream in(testing::readFile(path));
    for (std::string line; std::getline(in, line);) {
      ++t.lines;
      if (line.find("\"status\":\"ok\"") != std::string::npos) ++t.ok;
    }
    return t;
  }
};

// The run's "where the frames went" line and the trace's sequence numbers.
struct Counts {
  long long captured = -1, notAnalysed = -1, analysed = -1, shown = -1, skipped = -1;
  bool atDisplay = false;  // "skipped at the display": the window path
};
Counts readCounts(const std::string& err, const std::string& mode) {
  Counts c;
  for (size_t from = err.find(mode + ": "); from != std::string::npos; from = err.find(mode + ": ", from + 1)) {
    if (std::sscanf(err.c_str() + from + mode.size() + 2,
                    "%lld captured, %lld not analysed; %lld frames analysed: %lld shown, %lld skipped",
                    &c.captured, &c.notAnalysed, &c.analysed, &c.shown, &c.skipped) == 5) {
      const std::string line = err.substr(from, err.find('\n', from) - from);
      c.atDisplay = line.find(" skipped at the display") != std::string::npos;
      return c;
    }
  }
  return c;
}
std::vector<long long> traceSeqs(const std::string& path) {
  std::vector<long long> seqs;
  std::istringstream in(testing::readFile(path));
  for (std::string line; std::getline(in, line);) {
    long long seq = -1;
    if (std::sscanf(line.c_str(), "{\"seq\":%lld", &seq) == 1) seqs.push_back(seq);
  }
  return seqs;
}
bool hasDisplay() { return std::getenv("DISPLAY") != nullptr; }

TEST_F(FakeCameraLive, LiveRunsEndToEnd) {
  const std::string dir = testing::processTmp();
  const testing::RunResult r =
      testing::runMimic(std::string("live --device ") + kDevice + " --headless --out " + dir +
                            "/live.mp4 " + "--max-frames 40 --trace " + dir + "/live.jsonl",
                        "live");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("live: 40 frames processed"), std::string::npos) << r.err;
  const Trace t = readTrace(dir + "/live.jsonl");
  EXPECT_EQ(t.lines, 40);
  EXPECT_GE(t.ok, 36) << "a face is tracked on most frames";
  cv::VideoCapture video(dir + "/live.mp4");
  ASSERT_TRUE(video.isOpened());
  int written = 0;
  for (cv::Mat frame; video.read(frame);) ++written;
  EXPECT_EQ(written, 40);
}

TEST_F(FakeCameraLive, LiveSurvivesTheCameraVanishing) {
  setVar("DISCONNECT_AFTER", "15");
  setVar("GONE_MS", "800");
  const std::string dir = testing::processTmp();
  const testing::RunResult r = testing::runMimic(
      std::string("live --device ") + kDevice +
          " --format yuyv --headless --max-frames 40 --trace " + dir + "/vanish.jsonl",
      "vanish");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string log = r.out + r.err;  // spdlog writes to stdout
  EXPECT_NE(log.find("/dev/video-mimic-fake: camera lost"), std::string::npos) << log;
  EXPECT_NE(log.find("/dev/video-mimic-fake: camera back: /dev/video-mimic-fake 640x360 YUYV"),
            std::string::npos)
      << log;
  const Trace t = readTrace(dir + "/vanish.jsonl");
  EXPECT_EQ(t.lines, 40);
  EXPECT_GE(t.ok, 30);
}

// `mimic record` through the camera: every captured frame with its driver timestamp, replayed
// with the recorded timestamps; and a recorder killed with SIGKILL mid-run leaves a session
// that replays up to its last complete frame.
std::vector<std::pair<int64_t, int64_t>> sessionTimestamps(const std::string& dir) {
  std::vector<std::pair<int64_t, int64_t>> out;  // seq, capture_us
  std::istringstream in(testing::readFile(dir + "/timestamps.csv"));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    long long seq = 0, us = 0;
    if (std::sscanf(line.c_str(), "%lld,%lld", &seq, &us) == 2) out.emplace_back(seq, us);
  }
  return out;
}
std::vector<std::pair<int64_t, int64_t>> traceTimestamps(const std::string& path) {
  std::vector<std::pair<int64_t, int64_t>> out;
  std::istringstream in(testing::readFile(path));
  for (std::string line; std::getline(in, line);) {
    long long seq = 0, us = 0;
    if (std::sscanf(line.c_str(), "{\"seq\":%lld,\"ts_us\":%lld", &seq, &us) == 2) out.emplace_back(seq, us);
  }
  return out;
}

TEST_F(FakeCameraLive, RecordSavesEveryFrameAndReplaysWithItsTimestamps) {
  const std::string dir = testing::processTmp() + "/session";
  const testing::RunResult r = testing::runMimic(
      std::string("record --device ") + kDevice + " --headless --max-frames 40 --out " + dir, "record");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto recorded = sessionTimestamps(dir);
  ASSERT_EQ(recorded.size(), 40u);
  for (size_t i = 1; i < recorded.size(); ++i) {
    EXPECT_GT(recorded[i].first, recorded[i - 1].first);
    EXPECT_GT(recorded[i].second, recorded[i - 1].second);
  }
  EXPECT_NE(testing::readFile(dir + "/session.json").find("\"complete\": true"), std::string::npos);
  const testing::RunResult replay = testing::runMimic(
      "replay " + dir + " --headless --pace fast --trace " + dir + "_replay.jsonl", "replay_session");
  ASSERT_EQ(replay.exitCode, 0) << replay.err;
  EXPECT_EQ(traceTimestamps(dir + "_replay.jsonl"), recorded)
      << "the replay carries each frame's recorded sequence number and capture time";
}

// Live latency through the camera path: the driver's buffer stamp (CLOCK_MONOTONIC) is the
// capture time, so every frame's capture <= arrival <= analysed <= displayed on one clock, the
// latency is displayed minus capture, and the summary prints its percentiles.
TEST_F(FakeCameraLive, LiveFramesCarryCaptureToDisplayTimesOnOneClock) {
  const std::string trace = testing::processTmp() + "/latency_live.jsonl";
  const testing::RunResult r = testing::runMimic(
      std::string("live --device ") + kDevice + " --headless --max-frames 30 --trace " + trace,
      "latency_live");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("live: latency p50 "), std::string::npos) << r.err;
  std::istringstream in(testing::readFile(trace));
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const size_t at = line.find("\"times_us\":");
    ASSERT_NE(at, std::string::npos) << line;
    long long capture = 0, arrival = 0, analysed = 0, displayed = 0, latency = 0;
    ASSERT_EQ(std::sscanf(line.c_str() + at,
                          "\"times_us\":{\"capture\":%lld,\"arrival\":%lld,\"analysed\":%lld,"
                          "\"displayed\":%lld},\"latency_us\":%lld",
                          &capture, &arrival, &analysed, &displayed, &latency),
              5)
        << line;
    EXPECT_LE(capture, arrival) << line;
    EXPECT_LE(arrival, analysed) << line;
    EXPECT_LE(analysed, displayed) << line;
    EXPECT_EQ(latency, displayed - capture) << line;
    // One clock: a driver stamp on another clock (CLOCK_REALTIME) would be decades away.
    EXPECT_LT(arrival - capture, 5'000'000) << line;
  }
  EXPECT_EQ(lines, 30);
}

TEST_F(FakeCameraLive, RecordWithACorruptPersonModelFailsAndLeavesNoSession) {
  const std::string dir = testing::processTmp() + "/bad_person_session";
  const std::string model = testing::processTmp() + "/corrupt.model";
  {
    std::ofstream f(model, std::ios::binary);
    f << "not a person model";
  }
  const testing::RunResult r = testing::runMimic(std::string("record --device ") + kDevice +
                                                     " --headless --max-frames 5 --person " +
                                                     model + " --out " + dir,
                                                 "record_bad_person");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find(model), std::string::npos) << "the error names the model file: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir)) << "no empty session folder is left behind";
}

TEST_F(FakeCameraLive, KilledRecordingReplaysUpToItsLastCompleteFrame) {
  const std::string dir = testing::processTmp() + "/killed";
  // No --max-frames: the recorder runs until it is SIGKILLed, once it has saved 30 frames (a
  // fixed delay would depend on how long start-up takes on a loaded machine; 60 s at most).
  const std::string record = std::string(MIMIC_BINARY) + " record --device " + kDevice +
                             " --headless --out " + dir;
  const std::string script =
      record + " >" + dir + ".out 2>" + dir + ".err </dev/null & pid=$!; " +
      "for i in $(seq 600); do n=$(cat " + dir + "/timestamps.csv 2>/dev/null | wc -l); " +
      "[ \"$n\" -gt 31 ] && break; sleep 0.1; done; kill -9 $pid; wait $pid";
  const int status = std::system(("sh -c '" + script + "'").c_str());
  EXPECT_NE(status, 0) << "killed: " << testing::readFile(dir + ".err");
  EXPECT_NE(testing::readFile(dir + "/session.json").find("\"complete\": false"), std::string::npos);
  const auto recorded = sessionTimestamps(dir);
  ASSERT_GT(recorded.size(), 20u) << "about 30 fps for several seconds";
  const testing::RunResult replay = testing::runMimic(
      "replay " + dir + " --headless --pace fast --trace " + dir + "_replay.jsonl", "replay_killed");
  ASSERT_EQ(replay.exitCode, 0) << replay.err;
  EXPECT_NE((replay.out + replay.err).find("the recording was not finished (killed?): recovered"),
            std::string::npos) << replay.out + replay.err;
  EXPECT_EQ(traceTimestamps(dir + "_replay.jsonl"), recorded)
      << "every complete frame, and only those, replays";
}

TEST_F(FakeCameraLive, LiveOnAnUnsupportedCameraSaysWhy) {
  setVar("FORMATS", "h264");
  const testing::RunResult r =
      testing::runMimic(std::string("live --device ") + kDevice + " --headless", "h264");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("/dev/video-mimic-fake: offers neither MJPEG nor YUYV (the device "
                       "offers: H264 \"H.264\")"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace mimic::capture::fakecam

namespace mimic::capture::fakecam {
namespace {

// Live drop policy (#27): a camera faster than the tracker, with slow and jittery frames. Every
// captured frame is analysed or counted as not analysed (replaced in the capture mailbox);
// every analysed frame is shown or counted as skipped; the frames shown keep their order.
TEST_F(FakeCameraLive, LiveCountsEveryCapturedFrameAsAnalysedOrDropped) {
  setVar("FPS", "120");
  setVar("JITTER_MS", "6");
  setVar("SLOW_EVERY", "7");
  setVar("SLOW_MS", "60");
  const std::string trace = testing::processTmp() + "/drops.jsonl";
  const testing::RunResult r = testing::runMimic(
      std::string("live --device ") + kDevice + " --headless --max-frames 40 --trace " + trace,
      "drops");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Counts c = readCounts(r.err, "live");
  ASSERT_GE(c.captured, 0) << "no 'captured ... shown ... skipped' line: " << r.err;
  EXPECT_EQ(c.captured, c.analysed + c.notAnalysed) << r.err;
  EXPECT_EQ(c.analysed, c.shown + c.skipped) << r.err;
  EXPECT_EQ(c.shown, 40);
  EXPECT_FALSE(c.atDisplay) << "headless: no display skipping";
  EXPECT_GT(c.notAnalysed + c.skipped, 0) << "120 fps is faster than the tracker: frames drop";
  const std::vector<long long> seqs = traceSeqs(trace);
  ASSERT_EQ(static_cast<long long>(seqs.size()), c.shown);
  for (size_t i = 1; i < seqs.size(); ++i) EXPECT_LT(seqs[i - 1], seqs[i]);
  // Bounded, newest first: a mailbox holds one frame, so when the run stops at most five
  // captured frames come after the last one shown (one the capture thread holds, one in each
  // mailbox, one in analysis, one drawn but not yet traced). Sequence numbers rise by at least
  // one a captured frame, so the last shown is at least the (captured - 5)th. A queue that
  // kept a backlog would show the 40th of the far more frames a 120 fps camera delivers.
  EXPECT_GE(seqs.back(), c.captured - 1 - 5) << r.err;
}

// A live window with a camera faster than the draw: the newest analysed frame is shown, the
// older are skipped at the display and counted.
TEST_F(FakeCameraLive, LiveInAWindowCountsShownAndSkippedFrames) {
  if (!hasDisplay()) GTEST_SKIP() << "no DISPLAY (scripts/test runs under xvfb-run)";
  setVar("FPS", "100");
  const std::string trace = testing::processTmp() + "/window_live.jsonl";
  const testing::RunResult r = testing::runMimic(
      std::string("live --device ") + kDevice + " --max-frames 30 --trace " + trace,
      "window_live");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Counts c = readCounts(r.err, "live");
  ASSERT_GE(c.captured, 0) << r.err;
  EXPECT_TRUE(c.atDisplay) << r.err;
  EXPECT_EQ(c.captured, c.analysed + c.notAnalysed) << r.err;
  EXPECT_EQ(c.analysed, c.shown + c.skipped) << r.err;
  EXPECT_EQ(c.shown, 30);
  // Drawing a 1280x720 view into a window takes well over the camera's 10 ms period.
  EXPECT_GT(c.skipped, 0) << r.err;
  EXPECT_EQ(static_cast<long long>(traceSeqs(trace).size()), c.shown);
}

// A paced replay in a window: nothing is lost before the analysis; the display shows the newest
// frame and skips the stale ones (the trace's gaps are exactly the skipped frames), and the
// last frame, which nothing replaces, is shown.
TEST(WindowReplay, PacedReplayShowsTheNewestFrameAndCountsTheSkipped) {
  if (!hasDisplay()) GTEST_SKIP() << "no DISPLAY (scripts/test runs under xvfb-run)";
  const std::string trace = testing::processTmp() + "/window_replay.jsonl";
  const testing::RunResult r = testing::runMimic(
      "replay " + kVideo + " --pace realtime --max-frames 50 --view-size 1920 1080 --trace " + trace,
      "window_replay");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Counts c = readCounts(r.err, "replay");
  ASSERT_GE(c.captured, 0) << r.err;
  EXPECT_TRUE(c.atDisplay) << r.err;
  EXPECT_EQ(c.captured, 50);
  EXPECT_EQ(c.notAnalysed, 0);
  EXPECT_EQ(c.analysed, 50);
  EXPECT_EQ(c.analysed, c.shown + c.skipped) << r.err;
  const std::vector<long long> seqs = traceSeqs(trace);
  ASSERT_EQ(static_cast<long long>(seqs.size()), c.shown);
  ASSERT_FALSE(seqs.empty());
  long long gaps = seqs.front();
  for (size_t i = 1; i < seqs.size(); ++i) {
    ASSERT_LT(seqs[i - 1], seqs[i]);
    gaps += seqs[i] - seqs[i - 1] - 1;
  }
  EXPECT_EQ(gaps, c.skipped);
  // Under Xvfb (llvmpipe) composing and showing a 1920x1080 view takes longer than the 40 ms
  // frame period, so stale frames are there to skip.
  EXPECT_GT(c.skipped, 0) << r.err;
  EXPECT_EQ(seqs.back(), 49) << "the newest (last) frame is shown";
}

// Headless, a paced replay with --out still writes every frame: no display skipping.
TEST(WindowReplay, HeadlessPacedReplayWritesEveryFrameToTheVideo) {
  const std::string dir = testing::processTmp();
  const testing::RunResult r = testing::runMimic(
      "replay " + kVideo + " --headless --pace realtime --max-frames 30 --out " + dir +
          "/paced.mp4 --trace " + dir + "/paced.jsonl",
      "paced_out");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("replay: 30 frames processed"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("skipped at the display"), std::string::npos) << r.err;
  EXPECT_EQ(traceSeqs(dir + "/paced.jsonl").size(), 30u);
  cv::VideoCapture video(dir + "/paced.mp4");
  ASSERT_TRUE(video.isOpened());
  int written = 0;
  for (cv::Mat frame; video.read(frame);) ++written;
  EXPECT_EQ(written, 30);
}

}  // namespace
}  // namespace mimic::capture::fakecam
