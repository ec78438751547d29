// Recording and replaying sessions through the app: the live pipeline hands every captured
// frame to the session writer (live mailboxes drop frames for the analysis, not for the
// recording), `mimic replay <session>` re-runs the analysis on the recorded frames and
// timestamps, a killed recording replays with a warning, and `mimic record` errors.
// (`mimic record` end to end needs a camera: it comes with the fake V4L2 device.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "analysis/fitting/fit_tracker.h"
#include "app/pipeline.h"
#include "capture/session_source.h"
#include "capture/session_writer.h"
#include "capture/video_file_source.h"
#include "core/atomic_file.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

namespace fs = std::filesystem;
using testing::runMimic;

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
constexpr int64_t kVideoFrames = 72;

std::vector<nlohmann::json> traceLines(const std::string& path) {
  std::vector<nlohmann::json> out;
  auto lines = core::readCompleteLines(path);
  EXPECT_TRUE(lines.has_value()) << path;
  if (lines)
    for (const std::string& l : lines->lines) out.push_back(nlohmann::json::parse(l));
  return out;
}

// The session's (seq, capture_us) pairs, from its own files.
std::vector<std::pair<int64_t, int64_t>> sessionTimes(const std::string& dir) {
  std::vector<std::pair<int64_t, int64_t>> out;
  auto session = capture::SessionSource::open(dir, capture::Pacing::kFast);
  EXPECT_TRUE(session.has_value()) << session.error().message;
  if (session)
    for (const auto& e : (*session)->entries()) out.emplace_back(e.seq, e.captureUs);
  return out;
}

capture::SessionInfo fileInfo() {
  capture::SessionInfo info;
  info.source = kVideo;
  info.width = 640;
  info.height = 360;
  info.fps = 30;
  return info;
}

class SessionRecord : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::processTmp() + "/session_live";
    fs::remove_all(dir_);
    auto source = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
    ASSERT_TRUE(source) << source.error().message;
    auto writer = capture::SessionWriter::create(dir_, fileInfo());
    ASSERT_TRUE(writer) << writer.error().message;
    auto tracker = analysis::FitTracker::create(core::TrackerConfig{}, nullptr);
    ASSERT_TRUE(tracker) << tracker.error().message;
    PipelineOptions options;
    options.live = true;  // latest-wins mailboxes: the analysis drops what it cannot keep up with
    options.headless = true;
    options.tracePath = writer->tracePath();
    options.traceAppend = true;
    capture::SessionWriter* w = &*writer;
    options.onCaptured = [w](const capture::Frame& f) { return w->write(f); };
    auto summary = runPipeline(**source, tracker->get(), core::Config{}, options);
    ASSERT_TRUE(summary) << summary.error().message;
    summary_ = *summary;
    ASSERT_TRUE(writer->finish().has_value());
  }
  static inline std::string dir_;
  static inline PipelineSummary summary_;
};

TEST_F(SessionRecord, EveryCapturedFrameIsRecordedAndEveryProcessedOneTraced) {
  EXPECT_EQ(summary_.framesCaptured, kVideoFrames);
  const auto times = sessionTimes(dir_);
  ASSERT_EQ(static_cast<int64_t>(times.size()), kVideoFrames)
      << "the recording keeps the frames the live analysis dropped (" << summary_.framesDropped
      << " dropped)";
  for (size_t i = 0; i < times.size(); ++i) EXPECT_EQ(times[i].first, static_cast<int64_t>(i));
  const auto trace = traceLines(dir_ + "/trace.jsonl");
  EXPECT_EQ(static_cast<int64_t>(trace.size()), summary_.framesProcessed);
  EXPECT_GT(trace.size(), 0u);
  for (const auto& t : trace) {
    const auto seq = t["seq"].get<int64_t>();
    ASSERT_LT(seq, kVideoFrames);
    EXPECT_EQ(t["ts_us"].get<int64_t>(), times[static_cast<size_t>(seq)].second);
  }
  RecordProperty("dropped_by_live_analysis", static_cast<int>(summary_.framesDropped));
}

TEST_F(SessionRecord, ReplayOfTheSessionHasItsFramesAndTimestamps) {
  const std::string trace = testing::processTmp() + "/session_replay.jsonl";
  auto r =
      runMimic("replay " + dir_ + " --headless --pace fast --trace " + trace, "replay_session");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ((r.out + r.err).find("[warning]"), std::string::npos)
      << "a complete session: " << r.out;
  const auto times = sessionTimes(dir_);
  const auto lines = traceLines(trace);
  ASSERT_EQ(lines.size(), times.size());
  int ok = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["seq"].get<int64_t>(), times[i].first);
    EXPECT_EQ(lines[i]["ts_us"].get<int64_t>(), times[i].second);
    ok += lines[i]["status"] == "ok";
  }
  EXPECT_GT(ok, 60) << "the face is tracked in the recorded frames";
}

// --analysis recorded: the replay shows exactly the frames the live run analysed, with the live
// run's landmarks, status and pose (not a second tracking of the re-encoded frames).
TEST_F(SessionRecord, ReplayReusingTheRecordedAnalysisShowsWhatTheLiveRunSaw) {
  const std::string trace = testing::processTmp() + "/session_replay_recorded.jsonl";
  auto r = runMimic("replay " + dir_ + " --headless --pace fast --analysis recorded --trace " + trace,
                    "replay_session_recorded");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto live = traceLines(dir_ + "/trace.jsonl");
  const auto again = traceLines(trace);
  ASSERT_EQ(again.size(), live.size());
  for (size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(again[i]["seq"], live[i]["seq"]);
    EXPECT_EQ(again[i]["ts_us"], live[i]["ts_us"]);
    EXPECT_EQ(again[i]["status"], live[i]["status"]);
    EXPECT_EQ(again[i]["landmarks"], live[i]["landmarks"]) << "seq " << live[i]["seq"];
    EXPECT_EQ(again[i]["pose"], live[i]["pose"]);
    EXPECT_EQ(again[i]["fit"], live[i]["fit"]);
  }
  const int64_t skipped = kVideoFrames - static_cast<int64_t>(live.size());
  if (skipped > 0)
    EXPECT_NE(r.err.find("replay: " + std::to_string(skipped) + " frames have no recorded analysis"),
              std::string::npos)
        << r.err;
}

TEST(SessionReplay, KilledRecordingReplaysItsFramesWithAWarning) {
  const std::string dir = testing::processTmp() + "/session_killed";
  fs::remove_all(dir);
  {
    auto source = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
    ASSERT_TRUE(source);
    auto writer = capture::SessionWriter::create(dir, fileInfo());
    ASSERT_TRUE(writer);
    for (int i = 0; i < 15; ++i) ASSERT_TRUE(writer->write(**(*source)->next()).has_value());
  }  // never finished, as after a SIGKILL; plus a torn timestamps line
  std::ofstream(dir + "/timestamps.csv", std::ios::app) << "15,99";
  const std::string trace = testing::processTmp() + "/session_killed.jsonl";
  auto r = runMimic("replay " + dir + " --headless --pace fast --trace " + trace, "replay_killed");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // spdlog's default logger (warnings) writes to stdout.
  EXPECT_NE((r.out + r.err)
                .find("[warning] " + dir +
                      ": the recording was not finished (killed?): recovered 15 frames; "
                      "ignored a torn timestamps.csv line"),
            std::string::npos)
      << r.out << r.err;
  EXPECT_EQ(traceLines(trace).size(), 15u);
}

TEST(SessionReplay, FolderWithoutSessionJsonIsNamed) {
  const std::string dir = testing::processTmp() + "/not_a_session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/frames.mjpeg") << "x";
  auto r = runMimic("replay " + dir + " --headless --pace fast", "replay_not_session");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "mimic: error: " + dir +
                       ": no images (.png, .jpg, .jpeg, .ppm, .bmp) in the directory; not a "
                       "recorded session either (no session.json)\n");
}

TEST(RecordCli, MissingCameraFailsNamingTheDeviceAndCreatesNoSession) {
  const std::string dir = testing::processTmp() + "/record_missing";
  fs::remove_all(dir);
  auto r = runMimic("record --device /dev/video99 --out " + dir + " --headless", "record99");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err.rfind("mimic: error: /dev/video99: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  auto noOut = runMimic("record --device /dev/video99 --headless", "record_no_out");
  EXPECT_NE(noOut.exitCode, 0);
  EXPECT_NE(noOut.err.find("--out is required"), std::string::npos) << noOut.err;
}

}  // namespace
}  // namespace mimic::app
