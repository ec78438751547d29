// `mimic read`: expression reading on a person model, end to end. The trace's manifold point
// of a frame is checked against the ExpressionReader run directly on that frame (another route
// through the same model), and the video's disk panel against the trace.
#include <gtest/gtest.h>

#include <algorithm>
#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "analysis/fitting/aam_fitter.h"
#include "analysis/person_model/calibration.h"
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
    // --remove-pose: the reader must then remove the pose component itself (checked below).
    calibrate_ = runMimic("calibrate " + kVideo + " --remove-pose --out " + kTmp + "/read_person.model",
                          "read_cal");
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

// Another route to a frame's reading: the appearance vector rebuilt from the trace's landmarks
// alone (the person's 3D shape model fitted to them, the texture sampled under that shape), then
// read on the manifold; it must agree with the trace's appearance and manifold point.
TEST_F(ReadLaugh, TracePointsMatchTheReaderRunOnTheTracedLandmarks) {
  ASSERT_EQ(read_.exitCode, 0) << read_.err;
  auto model = analysis::loadPersonModel(kTmp + "/read_person.model");
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_TRUE(model->hasShapeModel());
  const analysis::AamModel aam(model->aam);
  const analysis::ShapeModel3D shape(model->shape3d);
  const analysis::AamFitter fitter(model->aam, shape);
  auto reader = analysis::ExpressionReader::create(
      std::make_shared<const analysis::PersonModel>(std::move(*model)));
  ASSERT_TRUE(reader) << reader.error().message;
  cv::VideoCapture cap(kVideo, cv::CAP_FFMPEG);
  cv::Mat frame;
  int checked = 0;
  analysis::ShapeFitScratch shapeScratch;
  analysis::AamFitScratch fitScratch;
  for (size_t i = 0; i < trace_.size() && cap.read(frame); ++i) {
    if (i % 10 != 0 || trace_[i]["status"] != "ok") continue;
    ASSERT_EQ(trace_[i]["fit"]["source"], "aam");
    analysis::Shape68 lm = analysis::zeroShape68();
    for (int k = 0; k < 68; ++k)
      lm[k] = {trace_[i]["landmarks"][k][0].get<float>(), trace_[i]["landmarks"][k][1].get<float>()};
    const Eigen::VectorXf points = analysis::toShapeVector(lm);
    analysis::ShapeState state = shape.similarityStart(points);
    analysis::ShapeFitOptions exact;
    exact.maxIterations = 100;
    exact.noiseFraction = 1e-4f;  // the traced points are the fitted shape's projection
    shape.fit(points, state, shapeScratch, exact);
    Eigen::VectorXf bt;
    fitter.residualAt(frame, state, fitScratch, &bt);
    Eigen::VectorXf c = analysis::poseFreeAppearance(aam, shape, state.params, bt);
    if (reader->model().poseToAppearance.size() != 0) {
      const Eigen::Vector2f pose(trace_[i]["pose"]["yaw"].get<float>(),
                                 trace_[i]["pose"]["pitch"].get<float>());
      c -= reader->model().poseToAppearance * (pose - reader->model().poseMean);
    }
    ASSERT_EQ(trace_[i]["appearance"].size(), static_cast<size_t>(c.size()));
    const analysis::ExpressionReading r = reader->readAppearance(c);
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

TEST_F(ReadLaugh, CorpusFramesAreReadWhereCalibrationPutThem) {
  // Calibration fitted its corpus frames (grey crops, each from dlib's landmarks); read fits full
  // colour frames frame to frame (warm-started). Both routes must put a corpus frame at about
  // the same place on the disk, and the pose component must be gone from the corpus.
  ASSERT_EQ(read_.exitCode, 0) << read_.err;
  auto model = analysis::loadPersonModel(kTmp + "/read_person.model");
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->poseToAppearance.rows(), model->corpus.rows()) << "pose component estimated";
  auto reader = analysis::ExpressionReader::create(
      std::make_shared<const analysis::PersonModel>(*model));
  ASSERT_TRUE(reader);
  const int n = static_cast<int>(model->corpus.cols());
  std::vector<double> distances;
  for (int i = 0; i < n; ++i) {
    const int64_t seq = model->corpusSeq[i];
    ASSERT_LT(static_cast<size_t>(seq), trace_.size());
    const auto& m = trace_[seq]["manifold"];
    ASSERT_FALSE(m.is_null()) << "corpus frame " << seq << " was not tracked by read";
    const analysis::ExpressionReading r = reader->readAppearance(model->corpus.col(i));
    distances.push_back(std::hypot(r.point.x - m["point"][0].get<double>(),
                                   r.point.y - m["point"][1].get<double>()));
  }
  ASSERT_GT(n, 100);
  std::vector<double> sorted = distances;
  std::sort(sorted.begin(), sorted.end());
  const auto within = [&](double bound) {
    return std::count_if(sorted.begin(), sorted.end(), [bound](double d) { return d < bound; });
  };
  // The old bound, +-0.05 on every frame, does not hold since read tracks with the fitter
  // (commit 50a23a0): measured on this clip, 149 corpus frames, median 0.015, 112 (75 %) within
  // 0.05, 90th percentile 0.35, max 0.99. The tail is two groups, looked at frame by frame:
  // frames 20-30, at the disk's rim on both routes (radius ~1), where a small appearance
  // difference crosses into the neighbouring direction's sector, far away on the disk; and
  // frames 209-215, where read's fit residual is twice the clip's median (0.12 against 0.052).
  // Bounds: twice the measured median, and 70 % within 0.05.
  EXPECT_LT(sorted[sorted.size() / 2], 0.03);
  EXPECT_GE(within(0.05), n * 7 / 10) << within(0.05) << " of " << n << " within 0.05";
  // What --remove-pose promised: the corpus no longer varies linearly with the head pose. The
  // pose here is read's (the tracker's fit of the same frames), not calibration's (its own fit,
  // which the corpus was made orthogonal to), so what is left is not 0: measured 0.61 of the
  // removed component's size (|left| 4.70, |poseToAppearance| 7.73). With the component added
  // back (the corpus as it was before the removal, on read's poses) it is 1.26. Bound: 0.8.
  Eigen::MatrixXf pose(2, n);
  for (int i = 0; i < n; ++i) {
    const auto& t = trace_[model->corpusSeq[i]];
    ASSERT_EQ(t["status"], "ok");
    pose.col(i) << t["pose"]["yaw"].get<float>(), t["pose"]["pitch"].get<float>();
  }
  pose.colwise() -= pose.rowwise().mean();
  const Eigen::MatrixXf centred = model->corpus.colwise() - model->corpus.rowwise().mean();
  const Eigen::Matrix2f gram = pose * pose.transpose();
  const Eigen::MatrixXf left = centred * pose.transpose() * gram.inverse();
  EXPECT_GT(model->poseToAppearance.norm(), 1.0f) << "a sizeable pose component was removed";
  EXPECT_LT(left.norm(), 0.8f * model->poseToAppearance.norm())
      << "|left| " << left.norm() << ", |poseToAppearance| " << model->poseToAppearance.norm();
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

namespace mimic::testing {
namespace {

// Issue 3: "sad and joyful frames of the Pexels clip project onto clearly different angular
// sectors of the disk". The clip (looked at frame by frame): 0-227 crying, 228-249 the change,
// 250-471 smiling and laughing.
TEST(PexelsSadToJoy, SadAndJoyfulFramesLandInDifferentSectors) {
  std::string err;  // the model AvatarDrive calibrates too: made once per build
  const std::string out = calibratedOnce(kShared + "/recordings/pexels_langer_sad_to_joy.mp4", "pexels", &err);
  ASSERT_FALSE(out.empty()) << err;
  auto model = analysis::loadPersonModel(out);
  ASSERT_TRUE(model) << model.error().message;
  auto reader = analysis::ExpressionReader::create(
      std::make_shared<const analysis::PersonModel>(*model));
  ASSERT_TRUE(reader);
  std::vector<float> sad, joyful;
  for (int i = 0; i < model->corpus.cols(); ++i) {
    const analysis::ExpressionReading p = reader->readAppearance(model->corpus.col(i));
    if (p.radius < 0.05f) continue;  // at the neutral: no angle
    const float angle = std::atan2(p.point.y, p.point.x);
    if (model->corpusSeq[i] < 228) sad.push_back(angle);
    else if (model->corpusSeq[i] >= 250) joyful.push_back(angle);
  }
  ASSERT_GT(sad.size(), 50u);
  ASSERT_GT(joyful.size(), 50u);
  auto circularMean = [](const std::vector<float>& a) {
    double s = 0, c = 0;
    for (float x : a) s += std::sin(x), c += std::cos(x);
    return std::atan2(s, c);
  };
  auto gap = [](double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); };
  const double ms = circularMean(sad), mj = circularMean(joyful);
  EXPECT_GT(gap(ms, mj), M_PI / 2) << "sector centres at least 90 degrees apart";
  // Each frame nearer its own class's centre than the other's, for most frames.
  int sadRight = 0, joyRight = 0;
  for (float a : sad) sadRight += gap(a, ms) < gap(a, mj);
  for (float a : joyful) joyRight += gap(a, mj) < gap(a, ms);
  EXPECT_GT(sadRight, 0.8 * sad.size()) << sadRight << " of " << sad.size();
  EXPECT_GT(joyRight, 0.8 * joyful.size()) << joyRight << " of " << joyful.size();
}

}  // namespace
}  // namespace mimic::testing
