// Adapting the motion models to a person's amplitude scales (issue 4; person_adaptation.h).
// Ground truth: two synthetic "people" whose lower lip follows the same normalised Hammerstein
// dynamics, one moving 2.5x as far as the other (the model rescaled by 2.5: same relative
// saturation). Trained on one person, the models must be mapped to the other's scale by
// adaptation, which must then predict that person's moves better than the unadapted models.
#include <gtest/gtest.h>

#include <cmath>

#include "avatar/learning/dynamics_evaluation.h"
#include "avatar/learning/person_adaptation.h"
#include "avatar/motion/motion_rng.h"
#include "motion_eval_pair.h"
#include "motion_synthetic.h"

namespace mimic::avatar {
namespace {

using testing::knownModel;

Transition stepOf(int axis, double amplitude) {
  Transition t;
  t.axis = axis;
  t.startValue = 0.1;
  t.targetValue = 0.1 + amplitude;
  return t;
}

TEST(PersonScales, OwnMedianWithEnoughTransitionsElseTheOverallFactor) {
  // Axis 0: six moves of 0.2 iod (reference 0.1); axis 1: two of 0.05 (reference 0.1); axis 2:
  // none (reference 0.04). Relative amplitudes: 2 x6, 0.5 x2, so the factor is their median, 2.
  std::vector<Transition> ts;
  for (int i = 0; i < 6; ++i) ts.push_back(stepOf(0, i % 2 ? 0.2 : -0.2));
  ts.push_back(stepOf(1, 0.05));
  ts.push_back(stepOf(1, -0.05));
  const std::vector<double> reference = {0.1, 0.1, 0.04};
  const PersonScales p = personAmplitudeScales(ts, reference, 5);
  EXPECT_EQ(p.transitions, 8);
  EXPECT_EQ(p.ownAxes, 1);
  EXPECT_DOUBLE_EQ(p.factor, 2.0);
  EXPECT_EQ(p.count, (std::vector<int>{6, 2, 0}));
  EXPECT_DOUBLE_EQ(p.scale[0], 0.2);       // own median
  EXPECT_DOUBLE_EQ(p.scale[1], 2.0 * 0.1);  // too few of its own: factor x reference
  EXPECT_DOUBLE_EQ(p.scale[2], 2.0 * 0.04);

  const PersonScales none = personAmplitudeScales({}, reference, 5);
  EXPECT_EQ(none.scale, reference);
  EXPECT_DOUBLE_EQ(none.factor, 1.0);
}

TEST(PersonScales, RescaledDynamicsReproduceAPersonMovingFurtherExactly) {
  DynamicsParams params = makeGenericDynamics();
  ASSERT_FALSE(params.axes.empty());
  params.axes[0].model = knownModel();
  params.axes[0].amplitudeScale = 0.1;
  PersonScales person;
  person.scale.assign(params.axes.size(), 0.0);  // 0: left as it is
  person.scale[0] = 0.25;
  const DynamicsParams adapted = rescaledDynamics(params, person);
  EXPECT_DOUBLE_EQ(adapted.axes[0].amplitudeScale, 0.25);
  EXPECT_EQ(adapted.axes[0].source, params.axes[0].source + "/person");
  EXPECT_EQ(adapted.axes[1].model.n.scales, params.axes[1].model.n.scales);
  // A step 2.5x as large is followed 2.5x as far at every sample.
  const int n = 30, sw = 3;
  std::vector<double> u(n, 0.0), y(n, 0.0), a(n), b(n);
  for (int k = sw; k < n; ++k) u[k] = 0.12;
  simulateClosedLoop(params.axes[0].model, u, y, sw + 1, a);
  for (double& v : u) v *= 2.5;
  simulateClosedLoop(adapted.axes[0].model, u, y, sw + 1, b);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(b[k], 2.5 * a[k], 1e-12) << k;
}

// A 25 fps track of the generic face whose lower lip (57) makes steps along y, each followed by
// the known Hammerstein model rescaled by `scale` (step amplitudes scaled alike), plus tracker-
// like jitter on every marker. In pixels (100 px per iod).
LandmarkTrack personTrack(const std::string& name, double scale, uint64_t seed) {
  const DynamicsParams g = makeGenericDynamics();
  const HammersteinModel model = rescaledModel(knownModel(), scale);
  MotionRng rng(seed);
  std::vector<double> u, y;
  double level = 0;
  for (int i = 0; i < 40; ++i) {
    const double amp = scale * (0.04 + 0.24 * rng.uniform());
    level = level > 0 ? 0.0 : amp;  // alternate: open, close
    for (int k = 0; k < 32; ++k) u.push_back(level);
  }
  y.assign(u.size(), 0.0);
  std::vector<double> sim(u.size());
  simulateClosedLoop(model, u, y, 1, sim);
  LandmarkTrack tr;
  tr.name = name;
  for (size_t f = 0; f < sim.size(); ++f) {
    Shape68 s;
    for (int m = 0; m < kMarkers; ++m) {
      Eigen::Vector2d p = g.neutral[m];
      if (m == 57) p.y() += sim[f];
      p += 0.002 * Eigen::Vector2d(rng.normal(), rng.normal());
      s[m] = 100.0 * p + Eigen::Vector2d(320, 240);
    }
    tr.timestampsUs.push_back(static_cast<int64_t>(f) * 40'000);
    tr.ok.push_back(1);
    tr.landmarksPx.push_back(s);
  }
  return tr;
}

int lowerLipAxis(const DynamicsParams& p) {
  for (size_t a = 0; a < p.axes.size(); ++a)
    if (p.axes[a].marker == 57) return static_cast<int>(a);
  return -1;
}

TEST(PersonAdaptation, CalibrationTrackMovesTheSaturationToThePersonsScale) {
  const LandmarkTrack small = personTrack("small", 1.0, 3), wide = personTrack("wide", 2.5, 4);
  TrainOptions o;
  auto trained = trainDynamics(std::span<const LandmarkTrack>(&small, 1), o);
  ASSERT_TRUE(trained) << trained.error().message;
  const int axis = lowerLipAxis(*trained);
  ASSERT_GE(axis, 0);
  const double before = trained->axes[axis].amplitudeScale;
  EXPECT_GT(before, 0.0);
  nlohmann::json report;
  auto adapted = adaptDynamicsToPerson(*trained, wide, o, &report);
  ASSERT_TRUE(adapted) << adapted.error().message;
  // The wide person's lip moves 2.5x as far: its measured scale is 2.5x (medians of random
  // draws, so within 15 %), and so are the N scales of its model.
  EXPECT_NEAR(adapted->axes[axis].amplitudeScale / before, 2.5, 0.375);
  EXPECT_NEAR(adapted->axes[axis].model.n.scales[0] / trained->axes[axis].model.n.scales[0],
              adapted->axes[axis].amplitudeScale / before, 1e-9);
  EXPECT_EQ(adapted->axes[axis].model.b, trained->axes[axis].model.b);
  EXPECT_GE(report["transitions"].get<int>(), 30);
  EXPECT_EQ(adapted->training["person_adaptation"], report);

  // Dynamics without amplitude scales (older files) are refused with the reason.
  DynamicsParams old = *trained;
  for (AxisDynamics& a : old.axes) a.amplitudeScale = 0;
  auto refused = adaptDynamicsToPerson(old, wide, o);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("has no amplitude scale"), std::string::npos);

  // A person who never moves gives no scales to measure: refused, naming the track.
  LandmarkTrack still = wide;
  still.name = "still";
  for (Shape68& s : still.landmarksPx) s = wide.landmarksPx.front();
  auto none = adaptDynamicsToPerson(*trained, still, o);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().message.rfind("still: only 0 transitions found", 0), 0u)
      << none.error().message;
}

TEST(PersonAdaptation, HeldOutPersonIsPredictedBetterWithTheirOwnScale) {
  // Leave one person out: each is tested with models trained on the other, once with the
  // training person's scales and once adapted (from the other half of the test recording).
  const std::vector<LandmarkTrack> people = {personTrack("small", 1.0, 3),
                                             personTrack("wide", 2.5, 4)};
  const auto both = testing::evaluatePlainAndAdapted(people, "recording");
  ASSERT_TRUE(both);
  const auto& p = both->plain;
  const auto& a = both->adapted;
  ASSERT_GE(a["hammerstein"]["n_test"].get<int>(), 60);
  const double hPlain = p["hammerstein"]["rms_error"], hAdapted = a["hammerstein"]["rms_error"];
  std::printf("held-out person: hammerstein %.4f unadapted, %.4f adapted; arx %.4f\n", hPlain,
              hAdapted, a["arx"]["rms_error"].get<double>());
  // Unadapted, the wide person's moves look 2.5x too large (too slow) and the small person's
  // too small (too fast); adapted, the truth's own dynamics are back.
  EXPECT_LT(hAdapted, 0.7 * hPlain);
  EXPECT_LT(hAdapted, a["arx"]["rms_error"].get<double>());
  // Adaptation touches only the Hammerstein models.
  EXPECT_DOUBLE_EQ(a["arx"]["rms_error"].get<double>(), p["arx"]["rms_error"].get<double>());
  EXPECT_DOUBLE_EQ(a["smoothstep"]["rms_error"].get<double>(),
                   p["smoothstep"]["rms_error"].get<double>());
  EXPECT_NE(a["person_adaptation"].get<std::string>().find("other half"), std::string::npos);
}

// b after a, as one recording (b's timestamps shifted to follow a's).
LandmarkTrack concatenated(const LandmarkTrack& a, const LandmarkTrack& b, const std::string& name) {
  LandmarkTrack t = a;
  t.name = name;
  const int64_t shift = a.timestampsUs.back() + 40'000 - b.timestampsUs.front();
  for (size_t i = 0; i < b.size(); ++i) {
    t.timestampsUs.push_back(b.timestampsUs[i] + shift);
    t.ok.push_back(b.ok[i]);
    t.landmarksPx.push_back(b.landmarksPx[i]);
  }
  return t;
}

TEST(PersonAdaptation, EachHalfOfAHeldOutRecordingIsScaledByTheOtherHalf) {
  // The test person moves like the training person in the first half of their recording and
  // 2.5x as far in the second. Their first half's transitions must be scaled by what the second
  // half measures, and the second half's by the first: never by their own half.
  const std::vector<LandmarkTrack> people = {
      personTrack("train", 1.0, 3),
      concatenated(personTrack("calm", 1.0, 5), personTrack("broad", 2.5, 6), "test")};
  EvalOptions o;
  o.split = "recording";
  auto res = evaluateDynamics(people, o);
  ASSERT_TRUE(res) << res.error().message;
  const nlohmann::json* fold = nullptr;
  for (const auto& f : res->report["folds"])
    if (f["test"] == "test") fold = &f;
  ASSERT_NE(fold, nullptr);
  const auto& a = (*fold)["person_adaptation"].at(0);
  EXPECT_EQ(a["recording"], "test");
  EXPECT_GE(a["first_half_tests"]["from_transitions"].get<int>(), 10);
  EXPECT_GE(a["second_half_tests"]["from_transitions"].get<int>(), 10);
  EXPECT_NEAR(a["first_half_tests"]["amplitude_factor"].get<double>(), 2.5, 0.5);
  EXPECT_NEAR(a["second_half_tests"]["amplitude_factor"].get<double>(), 1.0, 0.2);
}

TEST(PersonAdaptation, TimeSplitScalesEachPersonByTheTrainingPartOfTheirRecording) {
  // Same seed: the same step draws, so the two people's amplitudes differ by exactly 2.5x.
  const std::vector<LandmarkTrack> people = {personTrack("small", 1.0, 3),
                                             personTrack("wide", 2.5, 3)};
  const auto both = testing::evaluatePlainAndAdapted(people, "time");
  ASSERT_TRUE(both);
  const auto& per = both->adapted["folds"].at(0)["person_adaptation"];
  ASSERT_EQ(per.size(), 2u);
  EXPECT_EQ(per[0]["recording"], "small:test");
  // Against the pooled reference, the wide person's factor is 2.5x the small one's.
  EXPECT_NEAR(per[1]["amplitude_factor"].get<double>() / per[0]["amplitude_factor"].get<double>(),
              2.5, 0.25);
  EXPECT_LT(both->adapted["hammerstein"]["rms_error"].get<double>(),
            0.8 * both->plain["hammerstein"]["rms_error"].get<double>());
  EXPECT_NE(both->adapted["person_adaptation"].get<std::string>().find("training part"),
            std::string::npos);
}

}  // namespace
}  // namespace mimic::avatar
