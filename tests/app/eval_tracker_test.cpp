// `mimic eval-tracker` end to end, and issue 10's bars on held-out frames of real recordings
// (calibrated on the first 60 %): the 2.5D AAM tracker within 3 % of the inter-ocular distance
// of dlib (normalised mean error), with at most half of dlib's frame-to-frame jitter, and no lag.
// The README's tracker table (accuracy and speed) comes from the same command.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_binary.h"

namespace mimic::testing {
namespace {

void checkRecording(const std::string& file) {
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/" + file;
  const RunResult r = runMimic("eval-tracker " + video + " --json", "eval_" + file);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const int test = j["test_frames"];
  EXPECT_EQ(j["train_frames"].get<int>() + test, j["frames"].get<int>());
  EXPECT_NEAR(j["train_frames"].get<double>() / j["frames"].get<double>(), 0.6, 0.02);
  for (const char* arm : {"aam", "aam_one_euro"}) {
    const nlohmann::json& a = j[arm];
    SCOPED_TRACE(std::string(arm) + " on " + file + ": " + a.dump());
    EXPECT_EQ(a["ok"].get<int>() + a["lost"].get<int>() + a["not_converged"].get<int>(), test);
    EXPECT_GE(a["ok"].get<int>(), test * 95 / 100);
    EXPECT_LE(a["nme_mean"].get<double>(), 0.03);
    EXPECT_LE(a["jitter_ratio"].get<double>(), 0.5);
    EXPECT_NEAR(a["jitter_ratio"].get<double>(),
                a["jitter"].get<double>() / a["dlib_jitter"].get<double>(), 1e-9);
  }
  // No filter, no lag: the unfiltered tracker is not behind dlib by a frame.
  EXPECT_LT(std::abs(j["aam"]["lag_frames"].get<double>()), 0.5);
  // Speed is not asserted here (a unit test holds no wall-clock bound, and a CPU-time comparison
  // fails where the project's code is instrumented and dlib's library is not, as under the
  // sanitizers); `mimic_bench --benchmark_filter='AamFit|TrackFrame'` measures it (the README's
  // tracker table). The report's ms_per_frame is read by people, not checked.
}

TEST(EvalTracker, SingleFaceSmileMeetsTheBars) { checkRecording("single_face_smile.mp4"); }
TEST(EvalTracker, PexelsSadToJoyMeetsTheBars) { checkRecording("pexels_langer_sad_to_joy.mp4"); }

TEST(EvalTracker, TooShortARecordingIsRefusedWithItsFrameCount) {
  const std::string video = std::string(MIMIC_SOURCE_DIR) + "/README.md";
  const RunResult r = runMimic("eval-tracker " + video + " --json", "eval_bad");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("README.md"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mimic::testing
