// `--react` end to end: a replay of the Pexels recording (sad, then joyful) with a rule that
// answers sadness with a smile. From the trace: the rule fires on the sad frames once the
// condition has held and the delay is over (recomputed from the trace's own readings), the
// avatar reaches the rule's target pose (computed by another route: a rig built in this process,
// held at the target disk point until it settles), and it gets there with the motion models'
// dynamics: gradually, not in a jump. Also the option's errors, and that the shipped examples
// run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/person_model/expression_reader.h"
#include "analysis/person_model/person_model.h"
#include "avatar/drive/avatar_rig.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;
const std::string kVideo = kShared + "/recordings/pexels_langer_sad_to_joy.mp4";
constexpr int64_t kLastSadSeq = 228;  // frames before are sad, from 250 on joyful

struct Frame {
  int64_t seq = 0, tUs = 0;
  bool read = false;
  std::string label, reaction;
  double radius = 0;
  std::vector<double> weights;
};

std::vector<Frame> readTrace(const std::string& path, std::vector<std::string>& names) {
  std::vector<Frame> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    Frame f;
    f.seq = j.at("seq").get<int64_t>();
    f.tUs = j.at("times_us").at("capture").get<int64_t>();
    if (const auto& m = j.at("manifold"); !m.is_null() && m.value("valid", true)) {
      f.read = true;
      f.label = m.at("label").get<std::string>();
      f.radius = m.at("radius").get<double>();
    }
    const nlohmann::json& a = j.at("avatar");
    f.reaction = a.at("reaction").get<std::string>();
    if (names.empty())
      for (const auto& [name, value] : a.at("weights").items()) names.push_back(name);
    for (const std::string& n : names) f.weights.push_back(a.at("weights").at(n).get<double>());
    out.push_back(std::move(f));
  }
  return out;
}

double distance(const std::vector<double>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += std::pow(a[k] - b[k], 2);
  return std::sqrt(s);
}
double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += std::pow(a[k] - b[k], 2);
  return std::sqrt(s);
}

class React : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string err;
    // The same cached calibration as the drive tests (made once per build).
    model_ = new std::string(mimic::testing::calibratedOnce(kVideo, "pexels", &err));
    ASSERT_FALSE(model_->empty()) << err;
  }
  static void TearDownTestSuite() { delete model_; }
  static std::string writeRules(const std::string& name, const std::string& text) {
    const std::string path = mimic::testing::processTmp() + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  static std::string* model_;
};
std::string* React::model_ = nullptr;

// The rule of the end-to-end test: sadness answered by a smile.
constexpr double kHeldS = 0.2, kDelayS = 0.4, kMinIntensity = 0.15, kTargetIntensity = 0.6;
const char* kRules = R"(otherwise = "mirror"
[[rule]]
name = "cheer up"
label = "sadness"
min_intensity = 0.15
held = 0.2
delay = 0.4
hold = 1.0
target = "joy"
target_intensity = 0.6
)";

TEST_F(React, ARuleFiresOnPexelsSadFramesAndTheMotionModelsCarryTheAvatarToItsTarget) {
  const std::string rules = writeRules("cheer.toml", kRules);
  const std::string trace = mimic::testing::processTmp() + "/react.jsonl";
  const mimic::testing::RunResult r = mimic::testing::runMimic(
      "replay " + kVideo + " --person " + *model_ + " --headless --trace " + trace +
          " --react " + rules,
      "react");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("react: " + rules + ": 1 rule(s) (cheer up), otherwise mirror"),
            std::string::npos)
      << r.err;
  std::vector<std::string> names;
  const std::vector<Frame> frames = readTrace(trace, names);
  ASSERT_GT(frames.size(), 400u);

  // When the rule must fire, recomputed from the trace's readings: the condition's onset (a run
  // of frames read as sadness at min_intensity or more), + held, + delay.
  int64_t onsetUs = -1, dueUs = -1;
  for (const Frame& f : frames) {
    const bool holds = f.read && f.label == "sadness" && f.radius >= kMinIntensity;
    if (!holds) onsetUs = -1;
    else if (onsetUs < 0) onsetUs = f.tUs;
    if (onsetUs >= 0 && f.tUs - onsetUs >= static_cast<int64_t>(kHeldS * 1e6)) {
      dueUs = onsetUs + static_cast<int64_t>((kHeldS + kDelayS) * 1e6);
      break;
    }
  }
  ASSERT_GE(dueUs, 0) << "no frame of the sad part reads as sadness";
  size_t fire = 0;
  while (fire < frames.size() && frames[fire].reaction.empty()) ++fire;
  ASSERT_LT(fire, frames.size()) << "the rule never fired";
  EXPECT_LT(frames[fire].seq, kLastSadSeq) << "it fires on the sad frames";
  EXPECT_GE(frames[fire].tUs, dueUs) << "not before held + delay";
  EXPECT_TRUE(fire == 0 || frames[fire - 1].tUs < dueUs) << "on the first frame that is due";
  EXPECT_EQ(frames[fire].reaction, "cheer up");
  int sadReacting = 0, sadAfter = 0, joyReacting = 0, joyFrames = 0;
  for (size_t i = fire; i < frames.size(); ++i) {
    if (frames[i].seq < kLastSadSeq) sadAfter++, sadReacting += !frames[i].reaction.empty();
    if (frames[i].seq >= 300) joyFrames++, joyReacting += !frames[i].reaction.empty();
  }
  EXPECT_GT(sadReacting, 0.7 * sadAfter) << "the rule keeps reacting through the sad part";
  EXPECT_LT(joyReacting, 0.2 * joyFrames) << "and lets go on the joyful part (mirror)";

  // The target pose by another route: the same rig, built here, held at the target point.
  auto person = analysis::loadPersonModel(*model_);
  ASSERT_TRUE(person) << person.error().message;
  auto reader = analysis::ExpressionReader::create(
      std::make_shared<const analysis::PersonModel>(std::move(*person)));
  ASSERT_TRUE(reader) << reader.error().message;
  const auto& labels = reader->model().labels;
  const auto joy = std::find(labels.begin(), labels.end(), "joy");
  ASSERT_NE(joy, labels.end());
  const float a = reader->directionAngles()[static_cast<size_t>(joy - labels.begin())];
  avatar::RigServices services;
  services.shippedDynamicsPath = std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";
  auto rig = avatar::buildAvatarRig(avatar::AvatarSpec{}, &*reader, services);
  ASSERT_TRUE(rig) << rig.error().message;
  ASSERT_EQ(rig->channelNames, names);
  rig->driver.setNoise(false);
  rig->driver.observeDisk({static_cast<float>(kTargetIntensity) * std::cos(a),
                           static_cast<float>(kTargetIntensity) * std::sin(a)});
  for (int i = 0; i < 250; ++i) rig->driver.step(0.04);  // 10 s: settled
  const std::vector<float> target(rig->driver.weights().begin(), rig->driver.weights().end());

  // The approach, frame by frame from the one before firing.
  const double start = distance(frames[fire - 1].weights, target);
  ASSERT_GT(start, 0.3) << "the mirrored sad pose and the smile are far apart";
  size_t settledFrom = fire;
  while (settledFrom < frames.size() && frames[settledFrom].tUs < frames[fire].tUs + 1'500'000)
    ++settledFrom;
  double maxStep = 0;
  for (size_t i = fire; i < settledFrom; ++i)
    maxStep = std::max(maxStep, distance(frames[i].weights, frames[i - 1].weights));
  // The mirrored face moves too (steps up to ~0.3 of this distance on these frames); a jump
  // would be the whole distance in one frame.
  EXPECT_LT(maxStep, 0.4 * start) << "no jump: each frame moves a fraction of the way";
  size_t within = fire;
  while (within < settledFrom && distance(frames[within].weights, target) > 0.1 * start) ++within;
  EXPECT_GE(within - fire, 5u) << "the motion models take several frames to get there";
  EXPECT_GT(distance(frames[fire].weights, target), 0.7 * start)
      << "the first frame after firing is not already there";
  // Reached: while the reaction goes on (1.5 s after firing, to the end of the sad part).
  double reached = 0;
  int n = 0;
  for (size_t i = settledFrom; i < frames.size() && frames[i].seq < kLastSadSeq; ++i)
    if (!frames[i].reaction.empty()) reached += distance(frames[i].weights, target), ++n;
  ASSERT_GT(n, 50);
  EXPECT_LT(reached / n, 0.25 * start)
      << "mean distance to the target pose " << reached / n << ", from " << start;
  std::printf("react: fired at seq %lld (%.2f s, due %.2f s); distance to the target pose %.3f "
              "before, largest frame step %.3f, %zu frames to within 10%%, mean %.3f while held\n",
              static_cast<long long>(frames[fire].seq), frames[fire].tUs / 1e6, dueUs / 1e6, start,
              maxStep, within - fire, reached / n);
  // The avatar smiles on sad frames: the reaction, not the copy it showed before firing.
  const size_t smile = static_cast<size_t>(std::find(names.begin(), names.end(), "mouthSmileLeft") -
                                           names.begin());
  ASSERT_LT(smile, names.size());
  double mirrored = 0;
  for (size_t i = 0; i < fire; ++i) mirrored += frames[i].weights[smile] / fire;
  EXPECT_GT(target[smile], mirrored + 0.1) << "target smile " << target[smile];
}

TEST_F(React, WithoutReactTheTraceHasNoReactionAndTheShippedExamplesRun) {
  const std::string plain = mimic::testing::processTmp() + "/plain.jsonl";
  const auto r = mimic::testing::runMimic("replay " + kVideo + " --person " + *model_ +
                                              " --headless --max-frames 5 --trace " + plain,
                                          "react_plain");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(mimic::testing::readFile(plain).find("reaction"), std::string::npos);
  for (const char* file : {"mirror-mood.toml", "contrary.toml"}) {
    const std::string trace = mimic::testing::processTmp() + "/" + file + ".jsonl";
    const auto s = mimic::testing::runMimic(
        "replay " + kVideo + " --person " + *model_ + " --headless --max-frames 200 --trace " +
            trace + " --react " + MIMIC_SOURCE_DIR + "/config/react/" + file,
        std::string("react_") + file);
    ASSERT_EQ(s.exitCode, 0) << s.err;
    std::vector<std::string> names;
    int reacting = 0;
    for (const Frame& f : readTrace(trace, names)) reacting += !f.reaction.empty();
    EXPECT_GT(reacting, 20) << file << ": the sadness rule reacts on the sad frames";
  }
}

TEST_F(React, ClearErrorsForWhatReactNeeds) {
  // A short replay with `args` must fail saying `message`.
  auto fails = [](const std::string& args, const std::string& tag, const std::string& message) {
    const auto r = mimic::testing::runMimic(
        "replay " + kVideo + " --headless --max-frames 2 --trace /dev/null " + args, tag);
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  };
  const std::string rules = writeRules("ok.toml", kRules);
  const std::string person = "--person " + *model_ + " ";
  fails("--react " + rules, "react_noperson", "needs a person model (--person)");
  fails(person + "--drive retarget --react " + rules, "react_retarget", "needs the mimic drive");
  const std::string typo = writeRules("typo.toml", "[[rule]]\nname = \"t\"\nlabel = \"sadnes\"\ntarget = \"joy\"\n");
  fails(person + "--react " + typo, "react_typo", typo + ": rule 't': label: unknown label \"sadnes\"");
  const std::string key = writeRules("key.toml", "[[rule]]\nname = \"k\"\nlabel = \"joy\"\ntarget = \"joy\"\nwait = 1\n");
  fails(person + "--react " + key, "react_key", key + ":5: rule 'k': wait: unknown key");
}

}  // namespace
}  // namespace mimic::app
