// Motion signals (thesis 5.1.3, 5.2.1): head motion removal, marker axes, transitions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "avatar/learning/face_signals.h"
#include "avatar/learning/transitions.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_rng.h"
#include "motion_synthetic.h"

namespace mimic::avatar {
namespace {

// Planted expression: lower lip (57) moves down in pulses, the left mouth corner (48) moves in
// x and y independently, everything else is still. Returned in iod units.
Eigen::Vector2d planted(int marker, double t) {
  auto pulse = [](double t, double period, double phase) {
    const double s = std::sin(2 * std::numbers::pi * (t / period + phase));
    return s > 0.6 ? (s - 0.6) / 0.4 : 0.0;  // zero most of the time (neutral is the median)
  };
  if (marker == 57) return {0.0, 0.12 * pulse(t, 2.0, 0.0)};
  if (marker == 48) return {-0.2 * pulse(t, 1.7, 0.3), -0.15 * pulse(t, 2.9, 0.1)};
  return {0.0, 0.0};
}

// 30 fps track of the generic face in pixels with head motion (translation, roll, scale) and
// the planted expression; frame 40 is lost.
LandmarkTrack syntheticTrack(int frames) {
  const DynamicsParams g = makeGenericDynamics();
  LandmarkTrack tr;
  tr.name = "synthetic";
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const double scale = 120 * (1 + 0.1 * std::sin(0.7 * t));
    const double roll = 0.15 * std::sin(1.3 * t);
    const Eigen::Vector2d shift(320 + 40 * std::sin(0.5 * t), 240 + 20 * std::cos(0.9 * t));
    Eigen::Matrix2d R;
    R << std::cos(roll), -std::sin(roll), std::sin(roll), std::cos(roll);
    Shape68 s;
    for (int m = 0; m < kMarkers; ++m) s[m] = scale * R * (g.neutral[m] + planted(m, t)) + shift;
    tr.timestampsUs.push_back(std::llround(t * 1e6));
    tr.ok.push_back(f == 40 ? 0 : 1);
    tr.landmarksPx.push_back(s);
  }
  return tr;
}

TEST(MotionSignals, SimilarityFitIsExact) {
  const DynamicsParams g = makeGenericDynamics();
  Similarity t;
  t.sR << 1.3 * std::cos(0.4), -1.3 * std::sin(0.4), 1.3 * std::sin(0.4), 1.3 * std::cos(0.4);
  t.t = {5, -7};
  Shape68 moved;
  for (int m = 0; m < kMarkers; ++m) moved[m] = t.apply(g.neutral[m]);
  const Similarity fit = fitSimilarity(g.neutral, moved, rigidMarkerIndices());
  EXPECT_NEAR((fit.sR - t.sR).norm(), 0.0, 1e-12);
  EXPECT_NEAR((fit.t - t.t).norm(), 0.0, 1e-12);
}

TEST(MotionSignals, HeadMotionIsRemovedAndExpressionKept) {
  auto sig = alignAndResample(syntheticTrack(300));
  ASSERT_TRUE(sig) << sig.error().message;
  EXPECT_DOUBLE_EQ(sig->rateHz, kInternalRateHz);
  ASSERT_EQ(sig->size(), 250u);  // 299 frames at 30 fps = 9.967 s -> 250 samples at 25 Hz
  int invalid = 0;
  double worst = 0;
  for (size_t k = 0; k < sig->size(); ++k) {
    if (!sig->valid[k]) {
      ++invalid;
      continue;
    }
    const double t = k / 25.0;
    for (int m : {57, 48, 30, 8, 19}) {
      const Eigen::Vector2d d = sig->shapes[k][m] - sig->neutral[m];
      worst = std::max(worst, (d - planted(m, t)).norm());
    }
  }
  EXPECT_EQ(invalid, 2);  // the two samples interpolating across lost frame 40 (t = 1.333 s)
  // Linear interpolation 30 -> 25 Hz of the pulses is the only error source (~1e-3 iod).
  EXPECT_LT(worst, 4e-3);
}

TEST(MotionSignals, AxesFollowTheMotionAndMouthCornerGetsTwo) {
  auto sig = alignAndResample(syntheticTrack(600));
  ASSERT_TRUE(sig);
  std::array<MarkerAxisStats, kMarkers> stats;
  const FaceSignals recs[] = {*sig};
  const MarkerAxes axes = fitMarkerAxes(recs, {}, &stats);
  EXPECT_EQ(axes.count[57], 1);
  EXPECT_EQ(axes.count[48], 2);
  EXPECT_EQ(axes.count[30], 1);
  EXPECT_EQ(axes.size(), 69);
  EXPECT_GT(axes.axes[axes.first[57]].direction.y(), 0.999);
  const Eigen::MatrixXd proj = projectOnAxes(*sig, axes);
  EXPECT_EQ(proj.cols(), 69);
  EXPECT_NEAR(proj(0, axes.first[57]), 0.0, 1e-3);
}

// Plateau-move-plateau signal from the known Hammerstein system, with white jitter.
std::vector<double> stepSignal(const std::vector<double>& levels, int hold, double jitter,
                               uint64_t seed) {
  const HammersteinModel m = testing::knownModel();
  std::vector<double> u, y;
  for (double l : levels) u.insert(u.end(), hold, l);
  y.assign(u.size(), levels.front());
  std::vector<double> out(u.size());
  simulateClosedLoop(m, u, y, 1, out);
  MotionRng rng(seed);
  for (double& v : out) v += jitter * rng.normal();
  return out;
}

TEST(Transitions, FindsEveryPlantedStepWithItsLevels) {
  const std::vector<double> levels = {0.0, 0.1, 0.02, -0.08, 0.15, 0.15, 0.05};
  const auto s = stepSignal(levels, 40, 0.002, 4);
  TransitionCounts counts;
  const auto ts = extractTransitions(s, 0, 0, {}, &counts);
  ASSERT_EQ(ts.size(), 5u);  // 6 level changes, one of them zero
  EXPECT_EQ(counts.accepted, 5);
  const double expected[5][2] = {
      {0.0, 0.1}, {0.1, 0.02}, {0.02, -0.08}, {-0.08, 0.15}, {0.15, 0.05}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(ts[i].startValue, expected[i][0], 0.004) << i;
    EXPECT_NEAR(ts[i].targetValue, expected[i][1], 0.004) << i;
    // The command switches every 40 samples (the 5th level change is a no-op); detection puts
    // the switch within 2 samples of the true one.
    const int trueSwitch = 40 * (i < 4 ? i + 1 : i + 2);
    EXPECT_NEAR(ts[i].begin + ts[i].switchIndex, trueSwitch, 2) << i;
    EXPECT_GT(ts[i].durationSamples(), 2);
    EXPECT_GT(ts[i].settleIndex, ts[i].switchIndex);
  }
}

TEST(Transitions, NoiseAloneAndSlowDriftGiveNone) {
  MotionRng rng(8);
  std::vector<double> noise(2000), drift(2000);
  for (size_t k = 0; k < noise.size(); ++k) {
    noise[k] = 0.003 * rng.normal();
    drift[k] = 0.2 * std::sin(k / 300.0) + 0.003 * rng.normal();  // never a plateau-move-plateau
  }
  EXPECT_TRUE(extractTransitions(noise, 0, 0, {}).empty());
  EXPECT_TRUE(extractTransitions(drift, 0, 0, {}).empty());
}

TEST(Transitions, InvalidSamplesSplitRuns) {
  auto s = stepSignal({0.0, 0.1, 0.0}, 40, 0.001, 2);
  for (int k = 38; k < 44; ++k) s[k] = NAN;  // the first step is lost
  const auto ts = extractTransitions(s, 3, 7, {});
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].recording, 3);
  EXPECT_EQ(ts[0].axis, 7);
  EXPECT_NEAR(ts[0].targetValue, 0.0, 0.004);
  for (double v : ts[0].y) EXPECT_TRUE(std::isfinite(v));
}

TEST(MotionSignals, JitterStdEstimatesWhiteNoise) {
  MotionRng rng(3);
  std::vector<double> s(5000);
  for (size_t k = 0; k < s.size(); ++k) s[k] = 0.1 * std::sin(k / 50.0) + 0.004 * rng.normal();
  EXPECT_NEAR(jitterStd(s), 0.004, 0.0003);
}

}  // namespace
}  // namespace mimic::avatar
