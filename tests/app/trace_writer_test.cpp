#include "app/trace_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace mimic::app {
namespace {

namespace fs = std::filesystem;

analysis::FaceFit sampleFace(int64_t seq, bool ok) {
  analysis::FaceFit face;
  face.seq = seq;
  face.timestampUs = 1000 * seq + 7;
  face.status = ok ? analysis::FitStatus::kOk : analysis::FitStatus::kLost;
  for (int i = 0; i < analysis::kNumLandmarks; ++i)
    face.landmarksPx[i] = analysis::toVector2d(cv::Point2f(i * 1.25f, 100.5f - i));
  face.source = analysis::FitSource::kAam;
  face.headPose.yawDeg = 12.5f;
  face.headPose.pitchDeg = -3.25f;
  face.headPose.rollDeg = 1.5f;
  face.appearance = Eigen::Vector3f(0.5f, -1.25f, 2.0f);
  face.residual = 0.125f;
  face.iterations = 7;
  return face;
}

TEST(TraceWriter, WritesValidJsonLinesAndAppearsOnlyWhenFinished) {
  const std::string path = std::string(MIMIC_TEST_TMP) + "/writer.jsonl";
  fs::remove(path);
  auto writer = TraceWriter::open(path);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;
  core::StageTimings timings;
  timings.set("capture", 12);
  timings.set("track", 3456);
  writer->write(sampleFace(0, true), timings);
  writer->write(sampleFace(1, false), timings);
  analysis::FaceFit notConverged = sampleFace(2, true);
  notConverged.status = analysis::FitStatus::kNotConverged;
  writer->write(notConverged, timings);
  EXPECT_FALSE(fs::exists(path)) << "the trace is only renamed into place by finish()";
  ASSERT_TRUE(writer->finish().has_value());
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));

  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  auto first = nlohmann::json::parse(line);
  EXPECT_EQ(first["seq"], 0);
  EXPECT_EQ(first["ts_us"], 7);
  EXPECT_EQ(first["status"], "ok");
  ASSERT_EQ(first["landmarks"].size(), 68u);
  EXPECT_DOUBLE_EQ(first["landmarks"][4][0].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(first["landmarks"][4][1].get<double>(), 96.5);
  EXPECT_EQ(first["timings_us"]["capture"], 12);
  EXPECT_EQ(first["timings_us"]["track"], 3456);
  EXPECT_DOUBLE_EQ(first["pose"]["yaw"].get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(first["pose"]["pitch"].get<double>(), -3.25);
  EXPECT_DOUBLE_EQ(first["pose"]["roll"].get<double>(), 1.5);
  ASSERT_EQ(first["appearance"].size(), 3u);
  EXPECT_DOUBLE_EQ(first["appearance"][1].get<double>(), -1.25);
  EXPECT_DOUBLE_EQ(first["fit"]["residual"].get<double>(), 0.125);
  EXPECT_EQ(first["fit"]["iterations"], 7);
  EXPECT_EQ(first["fit"]["source"], "aam");
  ASSERT_TRUE(std::getline(in, line));
  auto second = nlohmann::json::parse(line);
  EXPECT_EQ(second["status"], "lost");
  EXPECT_TRUE(second["landmarks"].empty());
  EXPECT_FALSE(second.contains("pose"));
  EXPECT_FALSE(second.contains("appearance"));
  ASSERT_TRUE(std::getline(in, line));
  auto third = nlohmann::json::parse(line);
  EXPECT_EQ(third["status"], "not_converged");
  EXPECT_TRUE(third["landmarks"].empty()) << "only ok frames carry landmarks";
  EXPECT_FALSE(std::getline(in, line));
}

TEST(TraceWriter, AbandonedTraceLeavesNothingBehind) {
  const std::string path = std::string(MIMIC_TEST_TMP) + "/abandoned.jsonl";
  {
    auto writer = TraceWriter::open(path);
    ASSERT_TRUE(writer.has_value());
    writer->write(sampleFace(0, true), core::StageTimings{});
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(TraceWriter, UnwritableFolderIsNamed) {
  auto writer = TraceWriter::open("/nonexistent/dir/t.jsonl");
  ASSERT_FALSE(writer.has_value());
  EXPECT_EQ(writer.error().message,
            "/nonexistent/dir/t.jsonl: cannot write (No such file or directory)");
  auto append = TraceWriter::openAppend("/nonexistent/dir/t.jsonl");
  ASSERT_FALSE(append.has_value());
  EXPECT_EQ(append.error().message,
            "/nonexistent/dir/t.jsonl: cannot write (No such file or directory)");
}

TEST(TraceWriter, AppendTraceHasEveryLineOnDiskAsItIsWritten) {
  // Session traces: a process killed after write() returns has lost nothing.
  const std::string path = std::string(MIMIC_TEST_TMP) + "/append.jsonl";
  std::ofstream(path) << "stale content of an earlier run\n";
  auto writer = TraceWriter::openAppend(path);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;
  writer->write(sampleFace(0, true), core::StageTimings{});
  writer->write(sampleFace(1, false), core::StageTimings{});
  auto lines = core::readCompleteLines(path);
  ASSERT_TRUE(lines.has_value());
  ASSERT_EQ(lines->lines.size(), 2u) << "the old content is gone, both lines are there";
  EXPECT_EQ(lines->tornBytes, 0);
  EXPECT_EQ(nlohmann::json::parse(lines->lines[1])["seq"], 1);
  ASSERT_TRUE(writer->finish().has_value());
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_EQ(core::readCompleteLines(path)->lines.size(), 2u);
}

}  // namespace
}  // namespace mimic::app
