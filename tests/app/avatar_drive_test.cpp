// The avatar's expression space, the map A and the mimic / retarget drives (thesis 4.1.2, 4.2.2,
// 4.3, ch. 5), on a person calibrated from a real recording (Pexels, sad then joyful) and the
// generated default head; then both drives end to end on replays of that recording and of
// franck.webm. No GL: the weights are checked, not the pixels.
//
// Ground truth by another route: the avatar pose of a face is solved directly with
// solveAvatarPose (the landmark correspondence), and the map A, CMa and the drives must agree
// with it; the adjusted R^2 has a hand-computed case.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include "analysis/person_model/expression_reader.h"
#include "avatar/drive/avatar_driver.h"
#include "avatar/model/default_head.h"
#include "avatar/motion/dynamics_params.h"
#include "analysis/person_model/person_model.h"
#include "app/retarget_report.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;

TEST(AdjustedR2, HandComputedCase) {
  // R^2 = 1 - 2/10 = 0.8; 11 samples, 2 regressors: 1 - 0.2 * 10 / 8 = 0.75.
  EXPECT_NEAR(avatar::adjustedR2(2.0, 10.0, 11, 2), 0.75, 1e-12);
  // A perfect fit stays 1 whatever the regressors; more regressors cost an imperfect fit more.
  EXPECT_NEAR(avatar::adjustedR2(0.0, 10.0, 11, 5), 1.0, 1e-12);
  EXPECT_LT(avatar::adjustedR2(2.0, 10.0, 11, 5), avatar::adjustedR2(2.0, 10.0, 11, 2));
}

// A person model calibrated from a real recording (Pexels, sad then joyful: frames before 228
// are sad, from 250 on joyful), made once per build and shared by the test processes.
std::string calibratedPexels() {
  std::string err;
  const std::string model = mimic::testing::calibratedOnce(
      kShared + "/recordings/pexels_langer_sad_to_joy.mp4", "pexels", &err);
  EXPECT_FALSE(model.empty()) << err;
  return model;
}

class AvatarDrive : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    modelPath_ = new std::string(calibratedPexels());
    auto m = analysis::loadPersonModel(*modelPath_);
    ASSERT_TRUE(m) << m.error().message;
    auto reader = analysis::ExpressionReader::create(
        std::make_shared<const analysis::PersonModel>(std::move(*m)));
    ASSERT_TRUE(reader) << reader.error().message;
    reader_ = new analysis::ExpressionReader(std::move(*reader));
    model_ = new avatar::AvatarModel(avatar::toAvatarModel(avatar::buildDefaultHead()));
    auto dynamics = avatar::loadDynamics(std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json");
    ASSERT_TRUE(dynamics) << dynamics.error().message;
    dynamics_ = new avatar::DynamicsParams(*dynamics);
  }
  static void TearDownTestSuite() {
    delete reader_;
    delete model_;
    delete dynamics_;
    delete modelPath_;
  }
  void SetUp() override {
    ASSERT_TRUE(reader_) << "no person model";
  }

  avatar::AvatarDriver driver() {
    auto d = avatar::AvatarDriver::create(*model_, *dynamics_, 5, reader_);
    EXPECT_TRUE(d) << d.error().message;
    EXPECT_TRUE(d->retargetMap()) << d->expressionNote();
    return std::move(*d);
  }
  float smile(std::span<const float> w) const {
    return 0.5f * (w[*model_->findChannel("mouthSmileLeft")] + w[*model_->findChannel("mouthSmileRight")]);
  }
  // The avatar pose of appearance c, solved directly from its AAM shape.
  std::vector<float> solved(const Eigen::VectorXf& c, avatar::LandmarkRetargeter& r) const {
    std::vector<float> w(model_->channels.size(), 0.f);
    r.resetWarmStart();
    for (int pass = 0; pass < 6; ++pass)
      avatar::solveAvatarPose(reader_->aam().synthesizeShape(c), reader_->neutralShape(), r, w);
    return w;
  }
  static analysis::FaceFit trackedWith(const Eigen::VectorXf& c) {
    analysis::FaceFit f;
    f.status = analysis::FitStatus::kOk;
    f.appearance = c;
    return f;
  }
  // The mean appearance of the joyful corpus frames.
  static Eigen::VectorXf joyfulAppearance() {
    const analysis::PersonModel& m = reader_->model();
    Eigen::VectorXf sum = Eigen::VectorXf::Zero(m.corpus.rows());
    int n = 0;
    for (Eigen::Index i = 0; i < m.corpus.cols(); ++i)
      if (m.corpusSeq[static_cast<size_t>(i)] >= 250) sum += m.corpus.col(i), ++n;
    EXPECT_GT(n, 50);
    return sum / static_cast<float>(std::max(n, 1));
  }

  static std::string* modelPath_;
  static analysis::ExpressionReader* reader_;
  static avatar::AvatarModel* model_;
  static avatar::DynamicsParams* dynamics_;
};
std::string* AvatarDrive::modelPath_ = nullptr;
analysis::ExpressionReader* AvatarDrive::reader_ = nullptr;
avatar::AvatarModel* AvatarDrive::model_ = nullptr;
avatar::DynamicsParams* AvatarDrive::dynamics_ = nullptr;

TEST_F(AvatarDrive, MapAPredictsTheSolvedPosesOfHeldOutFaces) {
  avatar::AvatarDriver d = driver();
  const avatar::RetargetMap& map = *d.retargetMap();
  const analysis::PersonModel& person = reader_->model();
  auto r = avatar::LandmarkRetargeter::create(*model_);
  ASSERT_TRUE(r);
  std::vector<char> inDb(static_cast<size_t>(person.corpus.cols()), 0);
  for (int f : person.reducedDatabase.frames) inDb[static_cast<size_t>(f)] = 1;
  double se = 0, seNeutral = 0;
  int faces = 0;
  std::vector<float> predicted(model_->channels.size());
  for (int f = 0; f < person.corpus.cols(); ++f) {
    if (inDb[static_cast<size_t>(f)]) continue;
    const std::vector<float> truth = solved(person.corpus.col(f), *r);
    map.apply(person.corpus.col(f), predicted);
    for (size_t k = 0; k < truth.size(); ++k) {
      se += std::pow(predicted[k] - truth[k], 2);
      seNeutral += std::pow(truth[k], 2);  // the neutral's pose is no morph at all
    }
    ++faces;
  }
  ASSERT_GT(faces, 5);
  const double rmse = std::sqrt(se / (faces * predicted.size()));
  const double neutral = std::sqrt(seNeutral / (faces * predicted.size()));
  EXPECT_LT(rmse, 0.35 * neutral) << "A: " << rmse << ", predicting the neutral: " << neutral;
  // The map's own report agrees with this independent computation.
  EXPECT_NEAR(map.heldOutRmse(), rmse, 0.1 * rmse + 1e-3);
}

TEST_F(AvatarDrive, AcdCurveIsKeptAndTheChosenRegressorsAreWhereItSaturates) {
  avatar::AvatarDriver d = driver();
  const avatar::RetargetMap& map = *d.retargetMap();
  const int m = map.databaseSize();
  const int na = static_cast<int>(reader_->model().corpus.rows());
  ASSERT_EQ(static_cast<int>(map.acdCurve().size()), std::min(na, m - 2));
  for (size_t i = 0; i < map.acdCurve().size(); ++i) {
    EXPECT_EQ(map.acdCurve()[i].regressors, static_cast<int>(i) + 1);
    EXPECT_EQ(static_cast<int>(map.acdCurve()[i].acd.size()), map.avatarModes());
    EXPECT_LE(map.acdCurve()[i].meanAcd, 1.0 + 1e-9);
  }
  const int n = map.regressors();
  ASSERT_GE(n, 1);
  const auto& curve = map.acdCurve();
  // Saturated at n: none of the next three regressors adds 0.02 ...
  for (int j = n; j < std::min<int>(n + 3, static_cast<int>(curve.size())); ++j)
    EXPECT_LT(curve[j].meanAcd - curve[n - 1].meanAcd, 0.02) << "n " << n << " j " << j + 1;
  // ... and before n it was still rising.
  if (n > 1) {
    double gain = -1;
    for (int j = n - 1; j < std::min<int>(n + 2, static_cast<int>(curve.size())); ++j)
      gain = std::max(gain, curve[j].meanAcd - curve[n - 2].meanAcd);
    EXPECT_GE(gain, 0.02);
  }
  // At saturation the regression explains most of the avatar poses' variance.
  EXPECT_GT(curve[n - 1].meanAcd, 0.5);
  EXPECT_LT(n, m - 2) << "no saturation found";
}

TEST_F(AvatarDrive, ControlMapCmaGivesEachDirectionItsOwnSolvedPose) {
  // CMa is fitted on the directions' avatar poses (projected on the avatar space, smoothed by
  // the TPS's lambda): at each direction's disk point it must give a pose nearer that
  // direction's directly solved pose than any other direction's or the neutral.
  avatar::AvatarDriver d = driver();
  const avatar::RetargetMap& map = *d.retargetMap();
  const analysis::SimplexFanData& fan = reader_->model().manifold;
  auto r = avatar::LandmarkRetargeter::create(*model_);
  ASSERT_TRUE(r);
  const Eigen::Index nd = fan.directions.cols();
  ASSERT_GE(nd, 3);
  std::vector<std::vector<float>> truth;
  for (Eigen::Index i = 0; i < nd; ++i) truth.push_back(solved(fan.neutral + fan.directions.col(i), *r));
  truth.push_back(std::vector<float>(model_->channels.size(), 0.f));  // the neutral: no morph
  auto distance = [](const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (size_t k = 0; k < a.size(); ++k) s += std::pow(a[k] - b[k], 2);
    return std::sqrt(s);
  };
  std::vector<float> w(model_->channels.size());
  for (Eigen::Index i = 0; i < nd; ++i) {
    map.atDisk(fan.embedding(0, i), fan.embedding(1, i), w);
    for (size_t j = 0; j < truth.size(); ++j) {
      if (static_cast<Eigen::Index>(j) != i) {
        EXPECT_LT(distance(w, truth[i]), distance(w, truth[j])) << "direction " << i << " vs " << j;
      }
    }
  }
  map.atDisk(0, 0, w);
  EXPECT_LT(distance(w, truth.back()), 0.3 * distance(truth[0], truth.back()));
}

TEST_F(AvatarDrive, MimicMovesTowardsTheReadPointWithDynamicsAndRelaxesWhenLost) {
  avatar::AvatarDriver d = driver();
  ASSERT_EQ(d.mode(), avatar::DriveMode::kMimic);
  d.setNoise(false);
  const Eigen::VectorXf joyC = joyfulAppearance();
  const analysis::ExpressionReading joy = reader_->readAppearance(joyC);
  ASSERT_TRUE(joy.valid);
  std::vector<float> target(model_->channels.size());
  d.retargetMap()->atDisk(joy.point.x, joy.point.y, target);
  ASSERT_GT(smile(target), 0.1f) << "the joyful point's avatar pose smiles";
  auto total = [](std::span<const float> w) { double s = 0; for (float v : w) s += v; return s; };

  // One analysis result, then the display steps at 60 Hz: the avatar keeps moving between
  // results (never frozen) and reaches the pose through the dynamics, not in one jump.
  d.observe(trackedWith(joyC), joy);
  std::vector<double> smiles, sums;
  for (int i = 0; i < 120; ++i) {
    d.step(1.0 / 60);
    smiles.push_back(smile(d.weights()));
    sums.push_back(total(d.weights()));
  }
  EXPECT_LT(smiles[2], 0.5 * smile(target)) << "a jump, not a motion";
  // (The models' dead time holds the face still for about 0.1 s; from then on it moves at every
  // display step, 2.4 steps per 25 Hz model tick.)
  int changed = 0;
  for (int i = 9; i < 41; ++i) changed += sums[i] != sums[i - 1];
  EXPECT_EQ(changed, 32) << "the avatar froze between analysis results";
  EXPECT_NEAR(smiles.back(), smile(target), 0.35 * smile(target));
  // Face lost: relaxes to the neutral through its dynamics.
  d.observeLost();
  for (int i = 0; i < 180; ++i) d.step(1.0 / 60);
  EXPECT_LT(smile(d.weights()), 0.1 * smiles.back());
}

TEST_F(AvatarDrive, MimicFiltersAppearanceNoiseThatRetargetCopies) {
  // The same jittery joyful face in both drives: retarget follows every frame's appearance,
  // mimic goes through the manifold point and the motion models (noise off: the avatar's own
  // variability is not what is measured here).
  avatar::AvatarDriver mimic = driver(), retarget = driver();
  retarget.setMode(avatar::DriveMode::kRetarget);
  ASSERT_EQ(retarget.mode(), avatar::DriveMode::kRetarget);
  mimic.setNoise(false);
  const Eigen::VectorXf joyC = joyfulAppearance();
  // Jitter: a tenth of the corpus spread per component.
  const analysis::PersonModel& person = reader_->model();
  const Eigen::VectorXf spread =
      ((person.corpus.colwise() - person.corpus.rowwise().mean()).array().square().rowwise().mean()).sqrt();
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 1.f);
  std::vector<float> sm, sr;
  for (int t = 0; t < 150; ++t) {
    Eigen::VectorXf c = joyC;
    for (Eigen::Index k = 0; k < c.size(); ++k) c(k) += 0.1f * spread(k) * noise(rng);
    const analysis::FaceFit face = trackedWith(c);
    mimic.observe(face, reader_->readAppearance(c));
    retarget.observe(face, {});
    mimic.step(0.04);
    retarget.step(0.04);
    sm.push_back(smile(mimic.weights()));
    sr.push_back(smile(retarget.weights()));
  }
  auto hf = [](const std::vector<float>& x) {
    double e = 0;
    for (size_t t = 52; t < x.size(); ++t) e += std::pow(x[t] - 2 * x[t - 1] + x[t - 2], 2);
    return e;
  };
  EXPECT_LT(hf(sm), 0.5 * hf(sr)) << "mimic " << hf(sm) << " retarget " << hf(sr);
  double meanM = 0, meanR = 0;
  for (size_t t = 50; t < sm.size(); ++t) meanM += sm[t], meanR += sr[t];
  EXPECT_GT(meanM / 100, 0.1) << "mimic smiles on a joyful face";
  EXPECT_GT(meanR / 100, 0.1) << "retarget smiles on a joyful face";
}

TEST_F(AvatarDrive, RetargetCopiesEveryFrameAndRelaxesWhenLost) {
  avatar::AvatarDriver d = driver();
  d.setMode(avatar::DriveMode::kRetarget);
  const Eigen::VectorXf c = joyfulAppearance();
  d.observe(trackedWith(c), {});
  d.step(0.0);
  std::vector<float> expected(model_->channels.size());
  d.retargetMap()->apply(c, expected);
  for (size_t k = 0; k < expected.size(); ++k) EXPECT_FLOAT_EQ(d.weights()[k], expected[k]);
  EXPECT_GT(smile(d.weights()), 0.1f);
  d.observeLost();
  for (int i = 0; i < 60; ++i) d.step(1.0 / 60);  // 1 s with tau 0.3 s
  EXPECT_NEAR(smile(d.weights()), smile(expected) * std::exp(-1.0 / 0.3), 1e-3);
}

// Both drives end to end: `mimic replay --drive ... --trace` (trace-only: the avatar is driven,
// not drawn), the trace's "avatar" weights compared on the same frames.
struct DriveTrace {
  std::vector<int64_t> seq;
  std::vector<std::string> names;
  std::vector<std::vector<double>> weights;  // per frame
  std::string drive;
  std::string err;  // the run's log
};

DriveTrace replayDrive(const std::string& video, const std::string& model, const std::string& drive,
                       const std::string& extra, const std::string& tag = "") {
  const std::string trace = mimic::testing::processTmp() + "/drive_" + drive + tag + ".jsonl";
  // Landmarks found automatically on third-party avatars are cached in the build tree, not in
  // the user's ~/.cache.
  const mimic::testing::RunResult r = mimic::testing::runMimic(
      "replay " + video + " --person " + model + " --headless --drive " + drive + " --trace " +
          trace + " " + extra, "replay_" + drive + tag,
      "XDG_CACHE_HOME=" + std::string(MIMIC_TEST_TMP) + "/xdg_cache ");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  DriveTrace out;
  out.err = r.err;
  std::ifstream in(trace);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const nlohmann::json& a = j.at("avatar");
    out.drive = a.at("drive").get<std::string>();
    if (out.names.empty())
      for (const auto& [name, value] : a.at("weights").items()) out.names.push_back(name);
    std::vector<double> w;
    for (const std::string& name : out.names) w.push_back(a.at("weights").at(name).get<double>());
    out.weights.push_back(std::move(w));
    out.seq.push_back(j.at("seq").get<int64_t>());
  }
  return out;
}

// Mean over frames of the squared second difference of all weights: the high-frequency energy.
double highFrequencyEnergy(const DriveTrace& t) {
  double e = 0;
  for (size_t f = 2; f < t.weights.size(); ++f)
    for (size_t k = 0; k < t.names.size(); ++k)
      e += std::pow(t.weights[f][k] - 2 * t.weights[f - 1][k] + t.weights[f - 2][k], 2);
  return e / std::max<size_t>(1, t.weights.size() - 2);
}

double meanOf(const DriveTrace& t, const std::string& part, int64_t from, int64_t to) {
  double s = 0;
  int n = 0;
  for (size_t f = 0; f < t.weights.size(); ++f)
    if (t.seq[f] >= from && t.seq[f] < to)
      for (size_t k = 0; k < t.names.size(); ++k)
        if (t.names[k].find(part) != std::string::npos) s += t.weights[f][k], ++n;
  return n ? s / n : 0.0;
}

TEST_F(AvatarDrive, PexelsReplayMimicIsSmootherThanRetargetAndBothSmileOnlyWhenJoyful) {
  const std::string video = kShared + "/recordings/pexels_langer_sad_to_joy.mp4";
  const DriveTrace mimic = replayDrive(video, *modelPath_, "mimic", "");
  const DriveTrace retarget = replayDrive(video, *modelPath_, "retarget", "");
  ASSERT_EQ(mimic.drive, "mimic");
  ASSERT_EQ(retarget.drive, "retarget");
  ASSERT_GT(mimic.weights.size(), 400u);
  ASSERT_EQ(mimic.seq, retarget.seq);
  ASSERT_EQ(mimic.names.size(), model_->channels.size());
  EXPECT_LE(highFrequencyEnergy(mimic), 0.5 * highFrequencyEnergy(retarget))
      << "mimic " << highFrequencyEnergy(mimic) << " retarget " << highFrequencyEnergy(retarget);
  for (const DriveTrace* t : {&mimic, &retarget}) {
    const double sad = meanOf(*t, "mouthSmile", 0, 228), joy = meanOf(*t, "mouthSmile", 250, 1 << 30);
    EXPECT_GT(joy, sad + 0.04) << t->drive << ": smile sad " << sad << " joyful " << joy;
    const double frownSad = meanOf(*t, "mouthFrown", 0, 228), frownJoy = meanOf(*t, "mouthFrown", 250, 1 << 30);
    EXPECT_GT(frownSad, frownJoy + 0.1) << t->drive << ": frown sad " << frownSad << " joyful " << frownJoy;
  }
}

TEST_F(AvatarDrive, CalibrationReportCarriesTheAcdCurveAndTheHeldOutError) {
  auto map = defaultHeadRetargetMap(reader_->model());
  ASSERT_TRUE(map) << map.error().message;
  avatar::AvatarDriver d = driver();  // built the same way inside the driver
  const nlohmann::json j = describeRetargetMap(*map);
  EXPECT_EQ(j.at("regressors").get<int>(), d.retargetMap()->regressors());
  EXPECT_DOUBLE_EQ(j.at("held_out_rmse").get<double>(), d.retargetMap()->heldOutRmse());
  EXPECT_LT(j.at("held_out_rmse").get<double>(), 0.5 * j.at("held_out_neutral_rmse").get<double>());
  ASSERT_EQ(j.at("acd_curve").size(), map->acdCurve().size());
  for (size_t i = 0; i < map->acdCurve().size(); ++i)
    EXPECT_DOUBLE_EQ(j.at("acd_curve")[i].at("mean_acd").get<double>(), map->acdCurve()[i].meanAcd);
  // The plot marks the chosen n in red (the only red in it).
  const cv::Mat plot = acdCurvePlot(*map);
  int red = 0;
  for (int y = 0; y < plot.rows; ++y)
    for (int x = 0; x < plot.cols; ++x) {
      const cv::Vec3b p = plot.at<cv::Vec3b>(y, x);
      red += p[2] > 180 && p[0] < 60 && p[1] < 60;
    }
  EXPECT_GT(red, 50);
}

TEST_F(AvatarDrive, LabelCommandReadsDirectionsThroughEmfacsAndRenamesThem) {
  const std::string copy = mimic::testing::processTmp() + "/label.model";
  std::filesystem::copy_file(*modelPath_, copy, std::filesystem::copy_options::overwrite_existing);
  const mimic::testing::RunResult list = mimic::testing::runMimic("label " + copy, "label_list");
  ASSERT_EQ(list.exitCode, 0) << list.err;
  // The directions the landmark measurements call sadness and joy (expression_labels.h) read
  // as the same emotions through the avatar's ARKit weights and EMFACS: two routes agree.
  const auto& labels = reader_->model().labels;
  for (const char* emotion : {"sadness", "joy"}) {
    const auto it = std::find(labels.begin(), labels.end(), emotion);
    ASSERT_NE(it, labels.end()) << emotion;
    const std::string line = "d" + std::to_string(it - labels.begin()) + " ";
    const size_t at = list.out.find(line);
    ASSERT_NE(at, std::string::npos) << list.out;
    const std::string row = list.out.substr(at, list.out.find('\n', at) - at);
    EXPECT_NE(row.find(std::string("EMFACS: ") + emotion), std::string::npos) << row;
  }
  const mimic::testing::RunResult renamed = mimic::testing::runMimic("label " + copy + " d1=contempt", "label_set");
  ASSERT_EQ(renamed.exitCode, 0) << renamed.err;
  auto m = analysis::loadPersonModel(copy);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->labels[1], "contempt");
  auto r = analysis::ExpressionReader::create(std::make_shared<const analysis::PersonModel>(std::move(*m)));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->label(1), "contempt") << "what read, replay and the trace show";
  const mimic::testing::RunResult bad = mimic::testing::runMimic("label " + copy + " d99=x", "label_bad");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("no direction 99"), std::string::npos) << bad.err;
  const mimic::testing::RunResult noEq = mimic::testing::runMimic("label " + copy + " surprise", "label_noeq");
  EXPECT_EQ(noEq.exitCode, 2);
  EXPECT_NE(noEq.err.find("expected dN=name"), std::string::npos) << noEq.err;
}

TEST(AvatarDriveFranck, BothDrivesSmileOnTheLaughsAndMimicIsSmoother) {
  // franck.webm (fetched by scripts/setup): Franck laughs around frames 40-100, then talks
  // calmly. A person model from its first 600 frames; the first 300 frames replayed.
  const std::string video = std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm";
  ASSERT_TRUE(std::filesystem::exists(video)) << video << ": run scripts/setup";
  std::string err;
  const std::string model = mimic::testing::calibratedOnce(video + " --max-frames 600", "franck600", &err);
  ASSERT_FALSE(model.empty()) << err;
  const DriveTrace mimic = replayDrive(video, model, "mimic", "--max-frames 300");
  const DriveTrace retarget = replayDrive(video, model, "retarget", "--max-frames 300");
  ASSERT_EQ(mimic.weights.size(), 300u);
  ASSERT_EQ(mimic.seq, retarget.seq);
  EXPECT_LE(highFrequencyEnergy(mimic), 0.5 * highFrequencyEnergy(retarget))
      << "mimic " << highFrequencyEnergy(mimic) << " retarget " << highFrequencyEnergy(retarget);
  for (const DriveTrace* t : {&mimic, &retarget}) {
    const double laugh = meanOf(*t, "mouthSmile", 60, 85), calm = meanOf(*t, "mouthSmile", 140, 300);
    EXPECT_GT(laugh, 0.6) << t->drive;
    EXPECT_GT(laugh, calm + 0.4) << t->drive << ": smile laughing " << laugh << ", calm " << calm;
  }
  // Third-party ARKit avatars, whose files record no landmark vertices: their landmarks are
  // found automatically (and cached), yet they take the default head's weights by name (the name
  // route, avatar_driver.h says why); given the same landmarks as a sidecar (the cache file is
  // one), they are solved on their own vertices (the landmark route). Both show the laughs, in
  // the avatars' own channel names (facecap spells them mouthSmile_L).
  for (const char* avatar : {"rpm_brunette_arkit", "facecap_meshopt"}) {
    std::string cacheFile;
    for (const std::string route : {"ARKit names (default head)", "landmark vertices"}) {
      const bool byName = route != "landmark vertices";
      const std::string tag = std::string(avatar) + (byName ? "_names" : "_landmarks");
      ASSERT_TRUE(byName || !cacheFile.empty()) << avatar << ": no cache file named in the log";
      const DriveTrace t = replayDrive(video, model, "mimic",
                                       "--max-frames 300 --avatar " + kShared + "/avatars/" + avatar + ".glb" +
                                           (byName ? "" : " --avatar-landmarks " + cacheFile),
                                       tag);
      EXPECT_NE(t.err.find("(expressions through: " + route + ")"), std::string::npos) << tag << ":\n" << t.err;
      if (byName) {
        // "... found automatically ..., cached in <file>" or "... read from the cache <file>".
        for (const std::string key : {", cached in ", "read from the cache "})
          if (const size_t at = t.err.find(key); at != std::string::npos)
            cacheFile = t.err.substr(at + key.size(), t.err.find('\n', at) - at - key.size());
      }
      ASSERT_EQ(t.weights.size(), 300u) << tag;
      const double laugh = meanOf(t, "mouthSmile", 60, 85), calm = meanOf(t, "mouthSmile", 140, 300);
      EXPECT_GT(laugh, calm + 0.4) << tag << ": smile laughing " << laugh << ", calm " << calm;
      // The landmark route solves on the avatar's own vertices over all its channels, and on
      // RPM it opens the mouth with the viseme viseme_aa rather than jawOpen (README, "Which
      // route drives an ARKit avatar"): the opening is jawOpen plus viseme_aa (absent on facecap).
      const double jaw = meanOf(t, "jawOpen", 60, 85) + meanOf(t, "viseme_aa", 60, 85);
      const double jawCalm = meanOf(t, "jawOpen", 140, 300) + meanOf(t, "viseme_aa", 140, 300);
      std::printf("%s: mouth opening laughing %.4f, calm %.4f\n", tag.c_str(), jaw, jawCalm);
      EXPECT_GT(jaw, jawCalm) << tag << ": the laughing mouth opens";
    }
  }
  EXPECT_NE(std::find_if(mimic.names.begin(), mimic.names.end(),
                         [](const std::string& n) { return n == "mouthSmileLeft"; }),
            mimic.names.end());
}

TEST_F(AvatarDrive, FaceLostMidRecordingTheAvatarRelaxesThenImitatesAgain) {
  // The Pexels clip with frames 300-359 blacked out (the face leaves), replayed in the mimic
  // drive: while the face is gone the avatar relaxes to the neutral through its motion models
  // (no jump), and a few frames after it returns the tracker has it and the avatar moves again.
  const std::string video = mimic::testing::processTmp() + "/blanked.mp4";
  const std::string command = "ffmpeg -nostdin -y -loglevel error -i " + kShared +
                              "/recordings/pexels_langer_sad_to_joy.mp4 -an -vf "
                              "\"drawbox=enable='between(n,300,359)':x=0:y=0:w=iw:h=ih:color=black:t=fill\" " +
                              video;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const DriveTrace t = replayDrive(video, *modelPath_, "mimic", "", "blanked");
  ASSERT_GT(t.weights.size(), 420u);
  auto norm = [&](size_t f) {
    double s = 0;
    for (double w : t.weights[f]) s += w * w;
    return std::sqrt(s);
  };
  std::vector<std::string> status;
  {
    std::ifstream in(mimic::testing::processTmp() + "/drive_mimicblanked.jsonl");
    for (std::string line; std::getline(in, line);)
      status.push_back(nlohmann::json::parse(line).at("status").get<std::string>());
  }
  ASSERT_EQ(status.size(), t.weights.size());
  for (size_t f = 300; f < 360; ++f) EXPECT_EQ(status[f], "lost") << "frame " << f;
  const double before = norm(299);
  ASSERT_GT(before, 0.3) << "the avatar shows an expression before the face goes";
  EXPECT_LT(norm(359), 0.1 * before) << "relaxed to the neutral while the face is gone";
  // No jump: the weights change little from one frame to the next while relaxing.
  double step = 0;
  for (size_t f = 301; f < 360; ++f) {
    double d = 0;
    for (size_t k = 0; k < t.names.size(); ++k) d += std::pow(t.weights[f][k] - t.weights[f - 1][k], 2);
    step = std::max(step, std::sqrt(d));
  }
  EXPECT_LT(step, 0.35 * before);
  int back = -1;
  for (size_t f = 360; f < status.size() && back < 0; ++f)
    if (status[f] == "ok") back = static_cast<int>(f) - 360;
  EXPECT_GE(back, 0);
  EXPECT_LE(back, 3) << "re-acquired within 3 frames";
  EXPECT_GT(norm(std::min<size_t>(400, t.weights.size() - 1)), 0.3 * before) << "imitating again";
}

TEST_F(AvatarDrive, EmotionMorphAvatarShowsSadOnTheSadFrames) {
  // RobotExpressive has only Angry, Surprised and Sad morphs: driven from the reading's label.
  const std::string video = kShared + "/recordings/pexels_langer_sad_to_joy.mp4";
  const auto& labels = reader_->model().labels;
  ASSERT_NE(std::find(labels.begin(), labels.end(), "sadness"), labels.end())
      << "the Pexels person has a direction labelled sadness";
  const DriveTrace t = replayDrive(video, *modelPath_, "mimic",
                                   "--avatar " + kShared + "/avatars/robot_expressive_cc0.glb", "robot");
  ASSERT_EQ(t.names.size(), 3u);
  // No human face on its render: the automatic correspondence says so, the emotion morphs drive.
  EXPECT_NE(t.err.find("avatar landmarks: robot_expressive_cc0.glb: the 68-point face detector finds no "
                       "face on a frontal render of the avatar"),
            std::string::npos)
      << t.err;
  EXPECT_NE(t.err.find("(expressions through: emotion morphs)"), std::string::npos) << t.err;
  const double sad = meanOf(t, "Sad", 0, 228), joyful = meanOf(t, "Sad", 250, 1 << 30);
  EXPECT_GT(sad, joyful + 0.1) << "Sad on the sad frames " << sad << ", on the joyful " << joyful;
}

}  // namespace
}  // namespace mimic::app
