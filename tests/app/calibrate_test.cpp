// `mimic calibrate` and `mimic inspect`, driven in-process through their register function.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "analysis/aam/aam_model.h"
#include "analysis/landmarks/face_tracker.h"
#include "analysis/manifold/expression_labels.h"
#include "analysis/person_model/person_model.h"
#include "app/command.h"
#include "app/direction_labels.h"
#include "app/person_dynamics.h"
#include "avatar/learning/dynamics_training.h"
#include "avatar/model/default_head.h"
#include "capture/video_file_source.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

int runCli(std::vector<std::string> args) {
  CLI::App app("mimic");
  CommandContext context;
  app.add_option("--config", context.configPath);
  registerCalibrateCommands(app, context);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return context.exitCode;
}

TEST(CalibrateCommandTest, CalibratesAndInspectsARecording) {
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/lp_d18_mouth_laugh.mp4";
  const std::string out = std::string(MIMIC_TEST_TMP) + "/calibrate_cli.model";
  const std::string report = std::string(MIMIC_TEST_TMP) + "/calibrate_cli_report";
  std::filesystem::remove(out);
  ASSERT_EQ(runCli({"calibrate", video, "--out", out, "--report", report}), 0);
  auto model = analysis::loadPersonModel(out);
  ASSERT_TRUE(model.has_value()) << model.error().message;
  EXPECT_GT(model->corpus.cols(), 100);
  ASSERT_TRUE(std::filesystem::exists(report + "/calibration.json"));
  EXPECT_GT(std::filesystem::file_size(report + "/projection_error.png"), 1000u);
  std::ifstream in(report + "/calibration.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["corpus_size"].get<int>(), model->corpus.cols());
  EXPECT_EQ(j["dominant_directions"].get<int>(), model->directions.numDirections());
  EXPECT_EQ(j["projection_error"].size(), model->dimensionality.size());
  EXPECT_EQ(j["directions"].size(), static_cast<size_t>(model->directions.numDirections()));
  for (const char* name : {"corpus_disk.png", "disk_faces.png", "aam_modes.png"}) {
    const cv::Mat picture = cv::imread(report + "/" + name, cv::IMREAD_COLOR);
    EXPECT_GT(picture.cols, 300) << name;
    EXPECT_GT(picture.rows, 300) << name;
  }
  std::ifstream csv(report + "/corpus_projection.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, model->corpus.cols() + 1) << "header + one line per corpus frame";
  EXPECT_EQ(runCli({"inspect", out, "--json"}), 0);

  // Direction names: the EMFACS reading of the default head's pose where it has one, else the
  // landmark geometry's (recomputed here from the stored AAM and directions). A laughing
  // recording has a joy direction, and both routes call it joy.
  auto readings = readDirections(*model, avatar::toAvatarModel(avatar::buildDefaultHead()));
  ASSERT_TRUE(readings) << readings.error().message;
  const analysis::AamModel aam(model->aam);
  const std::vector<analysis::ExpressionLabel> geometry =
      analysis::labelDirections(aam, model->directions);
  ASSERT_EQ(model->labels.size(), readings->size());
  ASSERT_EQ(geometry.size(), readings->size());
  int fromEmfacs = 0, joyBoth = 0;
  for (size_t d = 0; d < readings->size(); ++d) {
    const std::string& emfacs = (*readings)[d].emfacs;
    EXPECT_EQ(model->labels[d], emfacs.empty() ? geometry[d].label : emfacs) << "d" << d;
    fromEmfacs += !emfacs.empty();
    joyBoth += emfacs == "joy" && geometry[d].label == "joy";
  }
  EXPECT_GT(fromEmfacs, 0);
  EXPECT_GE(joyBoth, 1) << "the laugh";

  // The shipped motion dynamics, adapted to this person's amplitude scales, are in the model:
  // every axis's N scales moved by exactly its amplitude-scale ratio, nothing else changed.
  ASSERT_FALSE(model->motionDynamics.empty());
  auto own = chooseDynamics("", &*model);
  auto shipped = chooseDynamics(shippedDynamicsPath(), nullptr);
  ASSERT_TRUE(own) << own.error().message;
  ASSERT_TRUE(shipped) << shipped.error().message;
  ASSERT_EQ(own->params.axes.size(), shipped->params.axes.size());
  int moved = 0;
  for (size_t a = 0; a < own->params.axes.size(); ++a) {
    const avatar::AxisDynamics &p = own->params.axes[a], &s = shipped->params.axes[a];
    const double ratio = p.amplitudeScale / s.amplitudeScale;
    ASSERT_EQ(p.model.n.scales.size(), s.model.n.scales.size());
    for (size_t i = 0; i < p.model.n.scales.size(); ++i)
      EXPECT_NEAR(p.model.n.scales[i], ratio * s.model.n.scales[i], 1e-9 * s.model.n.scales[i]);
    EXPECT_EQ(p.model.b, s.model.b);
    EXPECT_EQ(p.model.n.coeffs, s.model.n.coeffs);
    moved += std::abs(ratio - 1) > 0.05;
  }
  EXPECT_GT(moved, 10) << "a laughing person's scales differ from the training pool's";

  // The person's scales, measured here by another route: track the video again, project on the
  // shipped axes, and take each axis's median |amplitude| by sorting. Axes with 5 or more
  // transitions must carry exactly that scale.
  auto source = capture::VideoFileSource::open(video, capture::Pacing::kFast);
  auto tracker = analysis::FaceTracker::create(core::TrackerConfig{});
  ASSERT_TRUE(source && tracker);
  avatar::LandmarkTrack track;
  track.name = "check";
  for (;;) {
    auto next = (*source)->next();
    ASSERT_TRUE(next) << next.error().message;
    if (!next->has_value()) break;
    const capture::Frame& f = **next;
    const analysis::FaceObservation obs = (*tracker)->track(f.bgr, f.seq, f.timestampUs);
    avatar::Shape68 s;
    for (int i = 0; i < avatar::kMarkers; ++i)
      s[i] = obs.status == analysis::TrackStatus::kOk
                 ? obs.landmarksPx[i]
                 : Eigen::Vector2d::Zero();
    track.timestampsUs.push_back(f.timestampUs);
    track.ok.push_back(obs.status == analysis::TrackStatus::kOk);
    track.landmarksPx.push_back(s);
  }
  const avatar::MarkerAxes axes = shipped->params.markerAxes();
  auto data = avatar::prepareMotionData(std::span<const avatar::LandmarkTrack>(&track, 1),
                                        avatar::TrainOptions{}, &axes);
  ASSERT_TRUE(data) << data.error().message;
  std::vector<std::vector<double>> amps(axes.size());
  for (const avatar::Transition& t : data->transitions)
    amps[t.axis].push_back(std::abs(t.amplitude()));
  int checked = 0;
  for (size_t a = 0; a < amps.size(); ++a) {
    if (amps[a].size() < 5) continue;
    std::sort(amps[a].begin(), amps[a].end());
    EXPECT_NEAR(own->params.axes[a].amplitudeScale, amps[a][amps[a].size() / 2], 1e-12) << a;
    ++checked;
  }
  EXPECT_GE(checked, 10);
  EXPECT_EQ(j["motion_dynamics"]["person_adaptation"]["transitions"].get<int>(),
            static_cast<int>(data->transitions.size()));
  const auto& adaptation = j["motion_dynamics"]["person_adaptation"];
  EXPECT_GT(adaptation["transitions"].get<int>(), 50);
  EXPECT_EQ(adaptation["base"], "dynamics_default.json");

  const std::string bare = std::string(MIMIC_TEST_TMP) + "/calibrate_cli_bare.model";
  ASSERT_EQ(runCli({"calibrate", video, "--max-frames", "120", "--no-dynamics", "--out", bare}), 0);
  auto bareModel = analysis::loadPersonModel(bare);
  ASSERT_TRUE(bareModel.has_value()) << bareModel.error().message;
  EXPECT_TRUE(bareModel->motionDynamics.empty());
}

TEST(CalibrateCommandTest, MaxFramesReadsOnlyTheStartOfTheVideo) {
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/lp_d18_mouth_laugh.mp4";
  const std::string out = std::string(MIMIC_TEST_TMP) + "/calibrate_first120.model";
  ASSERT_EQ(runCli({"calibrate", video, "--max-frames", "120", "--out", out}), 0);
  auto model = analysis::loadPersonModel(out);
  ASSERT_TRUE(model.has_value()) << model.error().message;
  EXPECT_EQ(model->framesRead, 120);
  for (int64_t seq : model->corpusSeq) EXPECT_LT(seq, 120);
}

TEST(CalibrateCommandTest, InspectReportsAMissingModel) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(runCli({"inspect", "/nonexistent/x.model", "--json"}), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "mimic: error: /nonexistent/x.model: no such file\n");
}

}  // namespace
}  // namespace mimic::app

namespace mimic::testing {
namespace {

TEST(InspectDynamics, ShippedDefaultsShowPerMarkerModelsAndClusters) {
  RunResult r = runMimic(std::string("inspect ") + MIMIC_SOURCE_DIR +
                             "/config/dynamics_default.json --json",
                         "inspect_dynamics");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("markers")) << r.out.substr(0, 400);
  EXPECT_EQ(j["markers"].size(), 68u);
  ASSERT_TRUE(j.contains("clusters"));
  EXPECT_GE(j["clusters"].size(), 2u);
  for (const auto& c : j["clusters"]) EXPECT_EQ(c["ar_phi"].size(), 3u) << "AR(3) per cluster";
}

}  // namespace
}  // namespace mimic::testing
