// Synthetic ground truth for the Hammerstein identification and the variability model
// (thesis 5.2.2): data from a known system must be identified back.
#include <gtest/gtest.h>

#include "avatar/learning/ar_fit.h"
#include "avatar/learning/hammerstein_identification.h"
#include "avatar/learning/variability.h"
#include "motion_synthetic.h"

namespace mimic::avatar {
namespace {

using testing::knownAr;
using testing::knownModel;
using testing::makeSteps;
using testing::matchingOptions;

// Largest |N_fit(e) - N_true(e)| relative to N_true(e) over the trained amplitudes, comparing
// the full loop gain b_1 N(e) (N alone is defined up to the gain that b carries).
double maxGainError(const HammersteinModel& fit, const HammersteinModel& truth) {
  double worst = 0;
  for (double e = 0.01; e <= 0.3; e += 0.01) {
    const double t = truth.b[0] * truth.n(e), f = fit.b[0] * fit.n(e);
    worst = std::max(worst, std::abs(f - t) / std::abs(t));
  }
  return worst;
}

TEST(HammersteinIdentification, RecoversKnownSystemExactlyWithoutNoise) {
  const auto set = makeSteps(knownModel(), 60, 7);
  IdentifyOptions o = matchingOptions(set);
  o.refine = false;  // the equation-error method alone must be exact on noise-free data
  auto res = identifyHammerstein(set.records, o);
  ASSERT_TRUE(res) << res.error().message;
  const HammersteinModel truth = knownModel();
  EXPECT_NEAR(res->model.alpha[0], truth.alpha[0], 1e-6);
  EXPECT_NEAR(res->model.b[0], truth.b[0], 1e-6);
  EXPECT_NEAR(res->model.b[1], truth.b[1], 1e-6);
  for (int m = 0; m < 3; ++m) EXPECT_NEAR(res->model.n.coeffs[m], truth.n.coeffs[m], 1e-6) << m;
  EXPECT_LT(res->simulationRms, 1e-6);
  EXPECT_TRUE(res->stability.stable);
}

TEST(HammersteinIdentification, RecoversKnownSystemUnderAr3CommandNoise) {
  const ArProcess ar = knownAr();
  const auto set = makeSteps(knownModel(), 400, 11, &ar);
  auto res = identifyHammerstein(set.records, matchingOptions(set));
  ASSERT_TRUE(res) << res.error().message;
  const HammersteinModel truth = knownModel();
  // Command noise of std 0.08 (relative) perturbs each trajectory by about 1 % of its
  // amplitude. Over seeds 11-13 the errors were at most 0.022 (alpha), 0.006 (b) and 0.9 %
  // (loop gain); the bounds leave 2-4x margin.
  EXPECT_NEAR(res->model.alpha[0], truth.alpha[0], 0.04);
  EXPECT_NEAR(res->model.b[0], truth.b[0], 0.01);
  EXPECT_NEAR(res->model.b[1], truth.b[1], 0.01);
  EXPECT_LT(maxGainError(res->model, truth), 0.03);
  EXPECT_TRUE(res->stability.stable);
}

TEST(HammersteinIdentification, LinearArxCannotFitSaturatingSystem) {
  const auto set = makeSteps(knownModel(), 60, 3);
  IdentifyOptions o = matchingOptions(set);
  auto hammer = identifyHammerstein(set.records, o);
  o.linear = true;
  auto arx = identifyHammerstein(set.records, o);
  ASSERT_TRUE(hammer && arx);
  EXPECT_TRUE(arx->model.n.isLinear());
  EXPECT_LT(hammer->simulationRms, 1e-4);
  EXPECT_GT(arx->simulationRms, 10 * hammer->simulationRms + 0.01);
}

TEST(HammersteinIdentification, SettlingTimeGrowsWithAmplitude) {
  const HammersteinModel m = knownModel();
  const int small = settlingSamples(m, 0.02), large = settlingSamples(m, 0.3);
  EXPECT_GE(large, 2 * small) << small << " vs " << large;
  HammersteinModel lin = m;
  lin.n = StaticNonlinearity::linear();
  EXPECT_EQ(settlingSamples(lin, 0.02), settlingSamples(lin, 0.3));  // linear: no dependence
}

TEST(HammersteinIdentification, StabilityCheckRejectsUnstableLoops) {
  HammersteinModel m = knownModel();
  EXPECT_TRUE(checkStability(m, 0.3).stable);
  m.b = {1.5, 0.9};  // loop gain far too high: oscillating divergence
  EXPECT_FALSE(checkStability(m, 0.3).stable);
  m.b = {-0.1, 0.0};  // positive feedback
  EXPECT_FALSE(checkStability(m, 0.3).stable);
}

TEST(HammersteinIdentification, ThesisCoefficientsContainTheIntegrator) {
  const auto a = knownModel().a();
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NEAR(a[0] + a[1], 1.0, 1e-12);  // sum a_i = 1: y = u is the rest point
  EXPECT_NEAR(a[0], 1.3, 1e-12);
  EXPECT_NEAR(a[1], -0.3, 1e-12);
}

TEST(HammersteinIdentification, TooFewTransitionsIsAnError) {
  const auto set = makeSteps(knownModel(), 1, 3);
  std::vector<StepRecord> one(set.records.begin(), set.records.begin() + 1);
  one[0].y.resize(8);
  one[0].u.resize(8);
  auto res = identifyHammerstein(one, matchingOptions(set));
  ASSERT_FALSE(res);
  EXPECT_EQ(res.error().message,
            "hammerstein: 5 equation rows from 1 transitions, need at least 28");
}

TEST(StaticNonlinearity, InverseIsExactAndOddSymmetric) {
  const StaticNonlinearity n = knownModel().n;
  for (double e : {-0.5, -0.1, -0.001, 0.0, 0.003, 0.07, 0.4, 2.0}) {
    EXPECT_NEAR(n.inverse(n(e)), e, 1e-10) << e;
    EXPECT_DOUBLE_EQ(n(-e), -n(e));
  }
  EXPECT_DOUBLE_EQ(n.derivative(0.0), 1.0);
}

TEST(ArProcess, BurgAndYuleWalkerRecoverKnownAr3) {
  const ArProcess truth = knownAr();
  MotionRng rng(5);
  std::vector<std::vector<double>> segments;
  for (int i = 0; i < 400; ++i) segments.push_back(generateAr(truth, 50, rng));  // short pieces
  for (const ArProcess& fit : {fitBurg(segments, 3), fitYuleWalker(segments, 3)}) {
    ASSERT_EQ(fit.phi.size(), 3u);
    // 20000 samples: the standard error of each phi is ~0.007; 0.04 is > 5 sigma.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(fit.phi[i], truth.phi[i], 0.04) << i;
    EXPECT_NEAR(fit.sigmaW, truth.sigmaW, 0.003);
    EXPECT_TRUE(fit.isStationary());
  }
}

TEST(ArProcess, StationaryStdMatchesSampleStd) {
  const ArProcess truth = knownAr();
  MotionRng rng(9);
  const auto x = generateAr(truth, 200000, rng);
  double sq = 0;
  for (double v : x) sq += v * v;
  EXPECT_NEAR(std::sqrt(sq / x.size()), truth.stationaryStd(), 0.02 * truth.stationaryStd());
  EXPECT_FALSE((ArProcess{{1.2, -0.1, 0.0}, 1.0}).isStationary());
}

TEST(Variability, InversionRecoversTheCommandNoise) {
  const ArProcess ar = knownAr();
  const auto set = makeSteps(knownModel(), 50, 21, &ar);
  double worst = 0;
  for (size_t i = 0; i < set.records.size(); ++i) {
    const CommandPerturbation p = recoverCommandPerturbation(knownModel(), set.records[i], 0.3);
    ASSERT_FALSE(p.normalized.empty());
    const int first = set.records[i].switchIndex;
    for (size_t k = 0; k < p.normalized.size(); ++k)
      worst = std::max(worst, std::abs(p.normalized[k] - set.noise[i][first + k]));
  }
  EXPECT_LT(worst, 1e-6);  // the true model inverts the noise exactly
}

TEST(Variability, NoiseStdGrowsLinearlyAndAr3IsRecoveredEndToEnd) {
  // Identify the model from noisy data, invert it, check Figure 5.6's linear law and the AR(3).
  const ArProcess ar = knownAr();
  const auto set = makeSteps(knownModel(), 600, 31, &ar);
  auto id = identifyHammerstein(set.records, matchingOptions(set));
  ASSERT_TRUE(id) << id.error().message;
  std::vector<double> amps, stds;
  std::vector<std::vector<double>> segs;
  for (const StepRecord& r : set.records) {
    const CommandPerturbation p = recoverCommandPerturbation(id->model, r, 0.3);
    amps.push_back(r.amplitude);
    stds.push_back(p.stdDelta);
    segs.push_back(p.normalized);
  }
  const NoiseAmplitudeFit fit = fitNoiseVsAmplitude(amps, stds);
  EXPECT_TRUE(fit.growsLinearly);
  EXPECT_GT(fit.correlation, 0.6);
  EXPECT_NEAR(fit.intercept, 0.0, 0.003);
  const ArProcess got = fitBurg(segs, 3);
  // Short segments (~12 samples each) from an identified (not exact) model: over seeds 31-33
  // Burg's phi were within 0.06 of the truth and the std within 4 %.
  EXPECT_NEAR(got.phi[0], ar.phi[0], 0.1);
  EXPECT_NEAR(got.phi[1], ar.phi[1], 0.1);
  EXPECT_NEAR(got.phi[2], ar.phi[2], 0.1);
  EXPECT_NEAR(got.stationaryStd(), ar.stationaryStd(), 0.1 * ar.stationaryStd());
}

}  // namespace
}  // namespace mimic::avatar
