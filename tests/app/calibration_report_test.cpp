// The calibration report pictures (issue 3, item 9), on a small synthetic person model.
//
// The model is built from synthetic faces (the generic 68-point face with four planted
// expressions: joy, surprise, anger, sadness, at random intensities) over a fixed textured
// background, through the same steps as calibratePerson (AAM, corpus projection, dominant
// directions, 2D fan, control map, labels), so no video has to be tracked. What is checked is
// what a reader of each picture relies on: a frame's dot has its nearest direction's colour,
// the faces shown are exactly the model's faces, the mean face is the middle column.
#include "app/calibration_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "analysis/aam/aam_model.h"
#include "analysis/aam/synthetic_face.h"
#include "analysis/manifold/control_map.h"
#include "analysis/manifold/expression_labels.h"
#include "analysis/manifold/expression_manifold.h"
#include "synthetic_person.h"

namespace mimic::app {
namespace {

using analysis::Shape68;
using testing::syntheticPersonModel;

cv::Mat renderBgr(const analysis::AamModel& aam, const Eigen::VectorXf& c, cv::Size size) {
  cv::Mat bgr;
  cv::cvtColor(aam.renderFace(c, size), bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Point2f centreOf(const cv::Rect& r) { return {r.x + r.width / 2.f, r.y + r.height / 2.f}; }

bool sameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Pixels of two same-size BGR images that differ by more than 10 grey levels (a difference
// one sees). The synthetic expressions move only a few landmarks (mouth corners, brows, jaw),
// so a mode changes a thin band of the face: ~20 to 140 of the 10000 pixels of a 100 px cell.
int visiblyDifferentPixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, grey;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey > 10);
}

cv::Vec3b bgr(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<uchar>(s[0]), static_cast<uchar>(s[1]), static_cast<uchar>(s[2]));
}

class CalibrationReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new analysis::PersonModel(syntheticPersonModel()); }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static inline analysis::PersonModel* model_ = nullptr;
};

TEST_F(CalibrationReportTest, SyntheticModelHasADiskWithLabelledDirections) {
  const analysis::PersonModel& m = *model_;
  ASSERT_EQ(m.manifold.dimension, 2);
  ASSERT_GE(m.directions.numDirections(), 3);
  ASSERT_EQ(m.labels.size(), static_cast<size_t>(m.directions.numDirections()));
  EXPECT_GE(m.aam.appearance.numModes(), 3);
}

TEST_F(CalibrationReportTest, ProjectCorpusMatchesTheManifold) {
  const analysis::PersonModel& m = *model_;
  const std::vector<CorpusProjection> ps = projectCorpus(m);
  ASSERT_EQ(ps.size(), static_cast<size_t>(m.corpus.cols()));
  const analysis::ExpressionManifold manifold(m.manifold);
  for (const CorpusProjection& p : ps) {
    const analysis::ManifoldProjection q = manifold.project(m.corpus.col(p.corpusIndex));
    EXPECT_EQ(p.frame, m.corpusSeq[p.corpusIndex]);
    EXPECT_EQ(p.nearestDirection, q.nearestDirection);
    EXPECT_FLOAT_EQ(p.x, q.point(0));
    EXPECT_FLOAT_EQ(p.y, q.point(1));
    EXPECT_NEAR(p.radius, std::hypot(p.x, p.y), 1e-4f);
    if (p.radius > 1e-3f) {
      const float a = std::atan2(p.y, p.x) * 180.f / 3.14159265f;
      EXPECT_NEAR(p.angleDeg, a < 0 ? a + 360.f : a, 1e-3f);
    }
  }
  // The neutral frame projects onto the centre.
  EXPECT_EQ(ps[m.directions.neutralIndex].radius, 0.f);
  EXPECT_EQ(ps[m.directions.neutralIndex].nearestDirection, -1);
}

TEST_F(CalibrationReportTest, CorpusDiskColoursEachFrameByItsNearestDirection) {
  const analysis::PersonModel& m = *model_;
  const int nd = m.directions.numDirections();
  for (int a = 0; a < nd; ++a)
    for (int b = a + 1; b < nd; ++b)
      ASSERT_NE(bgr(directionColour(a)), bgr(directionColour(b))) << a << " " << b;
  const std::vector<CorpusProjection> ps = projectCorpus(m);
  const CorpusDiskPicture pic = drawCorpusDisk(m, ps);
  ASSERT_EQ(pic.image.type(), CV_8UC3);
  // Independent placement: disk centre and radius from the picture, position from the manifold.
  const analysis::ExpressionManifold manifold(m.manifold);
  int checked = 0, matching = 0;
  std::vector<int> seen(static_cast<size_t>(nd), 0);
  for (Eigen::Index i = 0; i < m.corpus.cols(); ++i) {
    const analysis::ManifoldProjection q = manifold.project(m.corpus.col(i));
    const cv::Point px(cvRound(pic.disk.centrePx.x + pic.disk.radiusPx * q.point(0)),
                       cvRound(pic.disk.centrePx.y - pic.disk.radiusPx * q.point(1)));
    if (cv::norm(cv::Point2f(px) - pic.disk.centrePx) <= pic.neutralMarkPx + 1) continue;
    // Later frames overlap earlier ones: only frames whose dot no later dot covers are checked.
    bool covered = false;
    for (Eigen::Index j = i + 1; j < m.corpus.cols() && !covered; ++j) {
      const analysis::ManifoldProjection r = manifold.project(m.corpus.col(j));
      const cv::Point pj(cvRound(pic.disk.centrePx.x + pic.disk.radiusPx * r.point(0)),
                         cvRound(pic.disk.centrePx.y - pic.disk.radiusPx * r.point(1)));
      covered =
          r.nearestDirection != q.nearestDirection && cv::norm(pj - px) <= pic.pointRadiusPx + 0.5;
    }
    if (covered) continue;
    ++checked;
    const cv::Vec3b got = pic.image.at<cv::Vec3b>(px);
    if (got == bgr(directionColour(q.nearestDirection))) {
      ++matching;
      if (q.nearestDirection >= 0) ++seen[q.nearestDirection];
    } else {
      ADD_FAILURE() << "corpus frame " << i << " at " << px << " has colour " << got
                    << ", its nearest direction " << q.nearestDirection << " is "
                    << bgr(directionColour(q.nearestDirection));
    }
  }
  EXPECT_GE(checked, m.corpus.cols() / 2);
  EXPECT_EQ(matching, checked);
  int directionsShown = 0;
  for (int s : seen) directionsShown += s > 0;
  EXPECT_GE(directionsShown, 3) << "frames of at least three directions are visible";
  // Each direction's marker sits on the rim at its embedding, in its colour.
  for (int k = 0; k < nd; ++k) {
    const cv::Point2f rim =
        pic.disk.toPixel(m.manifold.embedding(0, k), m.manifold.embedding(1, k));
    EXPECT_NEAR(cv::norm(rim - pic.disk.centrePx), pic.disk.radiusPx, 1e-3);
    EXPECT_EQ(pic.image.at<cv::Vec3b>(cv::Point(cvRound(rim.x), cvRound(rim.y))),
              bgr(directionColour(k)))
        << "direction " << k;
  }
  // The neutral mark: a white centre in a black ring.
  const cv::Point c(cvRound(pic.disk.centrePx.x), cvRound(pic.disk.centrePx.y));
  EXPECT_EQ(pic.image.at<cv::Vec3b>(c), cv::Vec3b(255, 255, 255));
}

TEST_F(CalibrationReportTest, DiskFacesAreTheModelsFacesAtTheirDiskPositions) {
  const analysis::PersonModel& m = *model_;
  const analysis::AamModel aam(m.aam);
  const int thumb = 96;
  const DiskFacesPicture pic = drawDiskFaces(m, thumb);
  // The neutral, at the centre.
  ASSERT_EQ(pic.neutral.rectPx.size(), cv::Size(thumb, thumb));
  const cv::Point2f nc = centreOf(pic.neutral.rectPx);
  EXPECT_LE(cv::norm(nc - pic.disk.centrePx), 1.0);
  EXPECT_EQ(pic.neutral.appearance, m.manifold.neutral);
  EXPECT_TRUE(
      sameImage(pic.image(pic.neutral.rectPx), renderBgr(aam, m.manifold.neutral, {thumb, thumb})));
  // One face per direction, on the rim where the direction is embedded.
  const int nd = m.directions.numDirections();
  ASSERT_EQ(pic.directions.size(), static_cast<size_t>(nd));
  for (int k = 0; k < nd; ++k) {
    const PlacedFace& f = pic.directions[k];
    const Eigen::VectorXf c = m.directions.neutral + m.directions.directions.col(k);
    EXPECT_TRUE(f.appearance.isApprox(c)) << k;
    const cv::Point2f at = pic.disk.toPixel(m.manifold.embedding(0, k), m.manifold.embedding(1, k));
    EXPECT_LE(cv::norm(centreOf(f.rectPx) - at), 1.0) << k;
    EXPECT_TRUE(sameImage(pic.image(f.rectPx), renderBgr(aam, c, f.rectPx.size()))) << k;
    EXPECT_EQ(f.caption, "d" + std::to_string(k) + " " + m.labels[k]);
  }
  // The ring: the control map halfway out, between neighbouring directions; the faces
  // neither overlap each other nor the centre or rim faces.
  ASSERT_EQ(pic.ring.size(), static_cast<size_t>(nd));
  const analysis::ThinPlateSpline tps(m.controlMap);
  std::vector<cv::Rect> all{pic.neutral.rectPx};
  for (const PlacedFace& f : pic.directions) all.push_back(f.rectPx);
  for (const PlacedFace& f : pic.ring) {
    const cv::Point2f mid = centreOf(f.rectPx);
    Eigen::VectorXf p(2);
    p << (mid.x - pic.disk.centrePx.x) / pic.disk.radiusPx,
        (pic.disk.centrePx.y - mid.y) / pic.disk.radiusPx;
    EXPECT_NEAR(p.norm(), pic.ringRadius, 0.01f);
    EXPECT_LT((f.appearance - tps.evaluate(p)).norm(), 0.05f * f.appearance.norm() + 1e-3f);
    EXPECT_TRUE(sameImage(pic.image(f.rectPx), renderBgr(aam, f.appearance, f.rectPx.size())));
    all.push_back(f.rectPx);
  }
  for (size_t a = 0; a < all.size(); ++a)
    for (size_t b = a + 1; b < all.size(); ++b)
      EXPECT_EQ((all[a] & all[b]).area(), 0) << "faces " << a << " and " << b << " overlap";
}

TEST_F(CalibrationReportTest, AamModesShowTheMeanInTheMiddleAndTwoStdEitherSide) {
  const analysis::PersonModel& m = *model_;
  const analysis::AamModel aam(m.aam);
  const AamModesPicture pic = drawAamModes(m, 4, 100);
  const int rows = std::min(4, m.aam.appearance.numModes());
  ASSERT_EQ(pic.cells.size(), static_cast<size_t>(rows));
  const cv::Mat mean =
      renderBgr(aam, Eigen::VectorXf::Zero(m.aam.appearance.numModes()), {100, 100});
  for (int r = 0; r < rows; ++r) {
    ASSERT_EQ(pic.cells[r].size(), 3u);
    EXPECT_TRUE(sameImage(pic.image(pic.cells[r][1].rectPx), mean)) << "row " << r;
    const float twoSd = 2.f * std::sqrt(m.aam.appearance.variances(r));
    for (int j : {0, 2}) {
      const PlacedFace& f = pic.cells[r][j];
      EXPECT_FLOAT_EQ(f.appearance(r), j == 0 ? -twoSd : twoSd);
      EXPECT_FLOAT_EQ(f.appearance.norm(), twoSd) << "only mode " << r << " moves";
      const cv::Mat cell = pic.image(f.rectPx);
      EXPECT_TRUE(sameImage(cell, renderBgr(aam, f.appearance, f.rectPx.size())));
      EXPECT_GE(visiblyDifferentPixels(cell, mean), 10)
          << "row " << r << " column " << j << " looks like the mean";
    }
    EXPECT_GE(visiblyDifferentPixels(pic.image(pic.cells[r][0].rectPx),
                                     pic.image(pic.cells[r][2].rectPx)),
              10)
        << "row " << r << ": -2 std and +2 std look the same";
  }
  // Cells do not overlap and lie inside the picture.
  const cv::Rect whole(0, 0, pic.image.cols, pic.image.rows);
  for (int r = 0; r < rows; ++r)
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ((pic.cells[r][j].rectPx & whole), pic.cells[r][j].rectPx);
      if (j > 0) {
        EXPECT_EQ((pic.cells[r][j].rectPx & pic.cells[r][j - 1].rectPx).area(), 0);
      }
      if (r > 0) {
        EXPECT_EQ((pic.cells[r][j].rectPx & pic.cells[r - 1][j].rectPx).area(), 0);
      }
    }
}

TEST_F(CalibrationReportTest, WritesEveryFileAndTheyDecodeToThePictures) {
  const analysis::PersonModel& m = *model_;
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/calibration_report";
  std::filesystem::remove_all(dir);
  analysis::CalibrationStats stats;
  stats.framesTracked = 55;
  auto written = writeCalibrationReport(m, stats, dir);
  ASSERT_TRUE(written.has_value()) << written.error().message;

  const std::vector<CorpusProjection> ps = projectCorpus(m);
  const std::pair<const char*, cv::Mat> pictures[] = {
      {"projection_error.png", projectionErrorPlot(m.dimensionality)},
      {"corpus_disk.png", drawCorpusDisk(m, ps).image},
      {"disk_faces.png", drawDiskFaces(m).image},
      {"aam_modes.png", drawAamModes(m).image}};
  for (const auto& [name, expected] : pictures) {
    const cv::Mat decoded = cv::imread(dir + "/" + name, cv::IMREAD_COLOR);
    ASSERT_FALSE(decoded.empty()) << name;
    EXPECT_TRUE(sameImage(decoded, expected)) << name;
  }

  std::ifstream jin(dir + "/calibration.json");
  const nlohmann::json j = nlohmann::json::parse(jin);
  EXPECT_EQ(j["corpus_size"].get<int>(), m.corpus.cols());
  EXPECT_EQ(j["stats"]["frames_tracked"].get<int>(), 55);
  ASSERT_EQ(j["directions"].size(), static_cast<size_t>(m.directions.numDirections()));
  int nearest = 0;
  for (const auto& d : j["directions"]) nearest += d["nearest_frames"].get<int>();
  int atNeutral = 0;
  for (const CorpusProjection& p : ps) atNeutral += p.nearestDirection < 0;
  EXPECT_EQ(nearest + atNeutral, m.corpus.cols());
  EXPECT_EQ(j["directions"][0]["label"].get<std::string>(), m.labels[0]);

  std::ifstream cin(dir + "/corpus_projection.csv");
  std::string line;
  ASSERT_TRUE(std::getline(cin, line));
  EXPECT_EQ(line, "frame,corpus_index,angle_deg,radius,nearest_direction,label,error");
  int lines = 0;
  while (std::getline(cin, line)) {
    const CorpusProjection& p = ps[static_cast<size_t>(lines)];
    std::stringstream expected;
    expected << p.frame << "," << p.corpusIndex << ",";
    EXPECT_EQ(line.rfind(expected.str(), 0), 0u) << line;
    const std::string label = p.nearestDirection < 0 ? "neutral" : m.labels[p.nearestDirection];
    EXPECT_NE(line.find("," + std::to_string(p.nearestDirection) + "," + label + ","),
              std::string::npos)
        << line;
    ++lines;
  }
  EXPECT_EQ(lines, m.corpus.cols());

  // Nothing half-written is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
}

TEST_F(CalibrationReportTest, FailuresNameTheFile) {
  const analysis::PersonModel& m = *model_;
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/calibration_report_blocked";
  std::filesystem::remove_all(dir);
  // A non-empty directory where the picture should go: the rename into place must fail.
  std::filesystem::create_directories(dir + "/corpus_disk.png/x");
  auto written = writeCalibrationReport(m, {}, dir);
  ASSERT_FALSE(written.has_value());
  EXPECT_EQ(written.error().message,
            dir + "/corpus_disk.png: cannot move into place (Is a directory)");
  EXPECT_FALSE(std::filesystem::exists(dir + "/corpus_disk.png.partial"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/calibration.json")) << "earlier files are written";

  auto missing = writeFileAtomically("/nonexistent-dir/x.csv", "a\n");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().message,
            "/nonexistent-dir/x.csv: cannot write (No such file or directory)");

  const std::string file = std::string(MIMIC_TEST_TMP) + "/calibration_report_file";
  std::ofstream(file) << "x";
  auto underFile = writeCalibrationReport(m, {}, file + "/report");
  ASSERT_FALSE(underFile.has_value());
  EXPECT_EQ(underFile.error().message.rfind(file + "/report: cannot create directory (", 0), 0u)
      << underFile.error().message;
}

}  // namespace
}  // namespace mimic::app
