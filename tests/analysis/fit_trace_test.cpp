// The trace reader (analysis/fitting/fit_trace.h) shared by the recorded analysis and the
// motion learning: what a line decodes to, the two options, the per-record check, torn lines.
#include "analysis/fitting/fit_trace.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace mimic::analysis {
namespace {

std::string okLine(int seq, bool pose = true) {
  std::string s = "{\"seq\":" + std::to_string(seq) + ",\"ts_us\":" + std::to_string(40 * seq) +
                  ",\"status\":\"ok\",\"detector_ran\":true,\"landmarks\":[";
  for (int i = 0; i < kNumLandmarks; ++i) s += std::string(i ? "," : "") + "[10.1," + std::to_string(i) + "]";
  s += "]";
  if (pose) s += ",\"pose\":{\"yaw\":1.5,\"pitch\":-2,\"roll\":0.25}";
  return s + ",\"appearance\":[0.5,-1],\"fit\":{\"residual\":0.125,\"iterations\":3,\"source\":\"aam\"}}";
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/fit_trace";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(FitTrace, DecodesEveryFieldKeepingTheWrittenLandmarksInDouble) {
  auto rec = parseFitTraceLine(okLine(2), {});
  ASSERT_TRUE(rec) << rec.error().message();
  EXPECT_TRUE(rec->hasSeq);
  EXPECT_EQ(rec->fit.seq, 2);
  EXPECT_EQ(rec->fit.timestampUs, 80);
  EXPECT_TRUE(rec->fit.ok());
  EXPECT_TRUE(rec->fit.detectorRan);
  EXPECT_EQ(rec->fit.source, FitSource::kAam);
  EXPECT_FLOAT_EQ(rec->fit.residual, 0.125f);
  EXPECT_EQ(rec->fit.iterations, 3);
  EXPECT_FLOAT_EQ(rec->fit.headPose.pitchDeg, -2.f);
  ASSERT_EQ(rec->fit.appearance.size(), 2);
  EXPECT_EQ(rec->landmarks[0].x(), 10.1);  // the double 10.1, not the float 10.1f widened
  EXPECT_EQ(rec->fit.landmarksPx[0].x(), static_cast<double>(10.1f));  // a float, as the analysis has it
  EXPECT_EQ(rec->landmarks[67].y(), 67.0);
}

TEST(FitTrace, SeqAndPoseAreRequiredUnlessTheOptionsSayNot) {
  std::string noSeq = okLine(1, /*pose=*/false);
  noSeq.erase(0, noSeq.find("\"ts_us\""));
  noSeq.insert(0, "{");
  auto strict = parseFitTraceLine(noSeq, {});
  ASSERT_FALSE(strict);
  EXPECT_EQ(strict.error().message(), "seq: missing or not an integer");
  const FitTraceOptions lax{.requireSeq = false, .requirePose = false};
  auto rec = parseFitTraceLine(noSeq, lax);
  ASSERT_TRUE(rec) << rec.error().message();
  EXPECT_FALSE(rec->hasSeq);
  auto noPose = parseFitTraceLine(okLine(1, /*pose=*/false), {});
  ASSERT_FALSE(noPose);
  EXPECT_EQ(noPose.error().message(), "pose: missing or not an object");
}

TEST(FitTrace, ReadsCompleteLinesAndNamesTheLineOfAFailedCheck) {
  const std::string path =
      writeText("trace.jsonl", okLine(0) + "\n" + okLine(1) + "\n" + okLine(2) + "\n{\"seq\":3,");
  auto trace = readFitTrace(path);
  ASSERT_TRUE(trace) << trace.error().message;
  EXPECT_EQ(trace->records.size(), 3u);
  EXPECT_EQ(trace->tornBytes, 9);  // {"seq":3,
  auto checked = readFitTrace(path, {}, [](const FitTraceRecord& r, size_t) {
    return r.fit.seq == 1 ? std::string("seq 1 is not wanted") : std::string();
  });
  ASSERT_FALSE(checked);
  EXPECT_EQ(checked.error().message, path + ": line 2: seq 1 is not wanted");
}

}  // namespace
}  // namespace mimic::analysis
