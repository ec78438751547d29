// `mimic read`: expression reading on a person model, end to end. The trace's manifold point
// of a frame is checked against the ExpressionReader run directly on that frame (another route
// through the same model), and the video's disk panel against the trace.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "analysis/person_model/expression_reader.h"
#include "render/panels/manifold_widget.h"
#include "run_binary.h"

namespace mimic::testing {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;
const std::string kTmp = processTmp();
const std::string kVideo = kShared + "/recordings/lp_d18_mouth_laugh.mp4";

class ReadLaugh : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    calibrate_ = runMimic("calibrate " + kVideo + " --out " + kTmp + "/read_person.model", "read_cal");
    if (calibrate_.exitCode != 0) return;
    read_ = runMimic("read " + kVideo + " --person " + kTmp + "/read_person.model --headless --out " +
                         kTmp + "/read.mp4 --trace " + kTmp + "/read.jsonl",
                     "read");
    std::ifstream in(kTmp + "/read.jsonl");
    std::string line;
    while (std::getline(in, line)) trace_.push_back(nlohmann::json::parse(line));
  }
  static RunResult calibrate_, read_;
  static std::vector<nlohmann::json> trace_;
};
RunResult ReadLaugh::calibrate_, ReadLaugh::read_;
std::vector<nlohmann::json> ReadLaugh::trace_;

TEST_F(ReadLaugh, EveryTrackedFrameHasAManifoldReading) {
  ASSERT_EQ(calibrate_.exitCode, 0) << calibrate_.err;
  ASSERT_EQ(read_.exitCode, 0) << read_.err;
  ASSERT_GT(trace_.size(), 100u);
  std::set<int> nearest;
  for (const auto& t : trace_) {
    ASSERT_TRUE(t.contains("manifold"));
    if (t["status"] != "ok") {
      EXPECT_TRUE(t["manifold"].is_null());
      continue;
    }
    const auto& m = t["manifold"];
    const double x = m["point"][0], y = m["point"][1];
    EXPECT_LE(std::hypot(x, y), 1.0 + 1e-3);
    EXPECT_GE(m["radius"].get<double>(), 0.0);
    EXPECT_LE(m["radius"].get<double>(), 1.0 + 1e-3);
    EXPECT_GE(m["error"].get<double>(), 0.0);
    EXPECT_TRUE(m["label"].is_string());
    nearest.insert(m["nearest"].get<int>());
  }
  EXPECT_GE(nearest.size(), 2u) << "a laughing clip visits more than one direction";
  EXPECT_NE(read_.err.find("frames read on the manifold"), std::string::npos);
}

TEST_F(ReadLaugh, TracePointsMatchTheReaderRunDirectly) {
  ASSERT_EQ(read_.exitCode, 0) << read_.err;
  auto model = analysis::loadPersonModel(kTmp + "/read_person.model");
  ASSERT_TRUE(model) << model.error().message;
  auto reader = analysis::ExpressionReader::create(
      std::make_shared<const analysis::PersonModel>(std::move(*model)));
  ASSERT_TRUE(reader) << reader.error().message;
  cv::VideoCapture cap(kVideo, cv::CAP_FFMPEG);
  cv::Mat frame;
  int checked = 0;
  for (size_t i = 0; i < trace_.size() && cap.read(frame); ++i) {
    if (i % 10 != 0 || trace_[i]["status"] != "ok") continue;
    analysis::Landmarks lm;
    for (int k = 0; k < 68; ++k)
      lm[k] = {trace_[i]["landmarks"][k][0].get<float>(), trace_[i]["landmarks"][k][1].get<float>()};
    const analysis::ExpressionReading r = reader->read(frame, lm);
    const auto& m = trace_[i]["manifold"];
    // The trace's landmarks are rounded to 0.01 px: the readings agree to well under 0.05.
    EXPECT_NEAR(r.point.x, m["point"][0].get<double>(), 0.05) << "frame " << i;
    EXPECT_NEAR(r.point.y, m["point"][1].get<double>(), 0.05) << "frame " << i;
    EXPECT_NEAR(r.radius, m["radius"].get<double>(), 0.05) << "frame " << i;
    EXPECT_EQ(reader->label(m["nearest"].get<int>()), m["label"].get<std::string>());
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST_F(ReadLaugh, VideoShowsTheLivePointWhereTheTraceSaysOnTheDisk) {
  ASSERT_EQ(read_.exitCode, 0) << read_.err;
  cv::VideoCapture cap(kTmp + "/read.mp4", cv::CAP_FFMPEG);
  cv::Mat view;
  const cv::Rect disk(640, 0, 640, 720);  // the read layout: camera left, disk right
  const render::DiskGeometry g = render::diskGeometry(disk.size());
  int checked = 0, hits = 0;
  for (size_t i = 0; i < trace_.size() && cap.read(view); ++i) {
    ASSERT_EQ(view.size(), cv::Size(1280, 720));
    if (i % 7 != 0 || trace_[i]["status"] != "ok") continue;
    const auto& p = trace_[i]["manifold"]["point"];
    const cv::Point2f px = g.toPixel({p[0].get<float>(), p[1].get<float>()}) + cv::Point2f(640, 0);
    const cv::Vec3b c = view.at<cv::Vec3b>(cvRound(px.y), cvRound(px.x));
    ++checked;
    // The live point is yellow-orange (BGR 60,220,255); the disk background is dark grey.
    if (c[2] > 170 && c[1] > 150 && c[0] < 150) ++hits;
  }
  EXPECT_GT(checked, 10);
  EXPECT_GE(hits, checked * 9 / 10) << hits << " of " << checked;
}

}  // namespace
}  // namespace mimic::testing
