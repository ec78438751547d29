// The per-transition figures of evaluateDynamics (issue 13, item 3) on cases whose answer is
// computed by hand: an exact smoothstep recording, a single tracker spike, a known ARX loop.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "avatar/learning/dynamics_evaluation.h"

namespace mimic::avatar {
namespace {

constexpr double kStart = 0.1, kTarget = 0.3;  // amplitude 0.2
constexpr int kSwitch = 3;

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// A recording that is exactly a smoothstep of `duration` samples from the command switch.
StepRecord smoothstepRecord(int duration, int length = 16) {
  StepRecord r;
  r.y.resize(length);
  r.u.assign(length, kStart);
  for (int k = 0; k < length; ++k) {
    r.y[k] = kStart + (kTarget - kStart) * smoothstep(double(k - kSwitch) / duration);
    if (k >= kSwitch) r.u[k] = kTarget;
  }
  r.history = kSwitch + 1;
  r.switchIndex = kSwitch;
  r.amplitude = kTarget - kStart;
  return r;
}

TEST(EvaluationMetrics, ExactSmoothstepHasZeroSmoothstepErrorAndAKnownLinearError) {
  const StepRecord r = smoothstepRecord(4);
  const auto smooth = interpolatedPrediction(r, kStart, kTarget, 4, true);
  const auto linear = interpolatedPrediction(r, kStart, kTarget, 4, false);
  EXPECT_LT(transitionError(r, smooth, r.y), 1e-15);
  // Samples k = 4..15 (12) at t = 1/4, 2/4, 3/4, 1, ...: linear - smoothstep = 1/4 - 5/32,
  // 0, 3/4 - 27/32, then 0: two samples of 3/32 amplitude out of 12.
  EXPECT_NEAR(transitionError(r, linear, r.y), 3.0 / 32.0 * std::sqrt(2.0 / 12.0), 1e-15);
  // The samples up to the switch are the recording's (the common start of every method).
  for (int k = 0; k < r.history; ++k) EXPECT_EQ(linear[k], r.y[k]);
  EXPECT_DOUBLE_EQ(linear[kSwitch + 2], kStart + 0.5 * 0.2);
}

TEST(EvaluationMetrics, SmoothstepOfTheWrongDurationHasAKnownError) {
  // Recording: a step completed in 1 sample (y = target from the switch on); prediction: a
  // smoothstep over 2 samples, whose only difference is at t = 1/2: s = 1/2, i.e. half the
  // amplitude at one sample of the 12 after the history.
  const StepRecord r = smoothstepRecord(1);
  const auto p = interpolatedPrediction(r, kStart, kTarget, 2, true);
  EXPECT_NEAR(transitionError(r, p, r.y), 0.5 * std::sqrt(1.0 / 12.0), 1e-15);
}

TEST(EvaluationMetrics, OracleFindsTheRecordingsOwnDuration) {
  for (int d : {3, 7, 19}) {
    const StepRecord r = smoothstepRecord(d, 40);
    const OracleSmoothstep o = oracleSmoothstep(r, kStart, kTarget, r.y);
    EXPECT_EQ(o.duration, d);
    EXPECT_LT(o.error, 1e-15) << d;
    EXPECT_LT(o.errorVsSmoothed, 1e-15) << d;
  }
}

TEST(EvaluationMetrics, NonFiniteSamplesCountAThousandAmplitudes) {
  const StepRecord r = smoothstepRecord(4);
  auto p = interpolatedPrediction(r, kStart, kTarget, 4, true);
  p[6] = NAN;
  EXPECT_NEAR(transitionError(r, p, r.y), std::sqrt(1e6 / 12.0), 1e-9);
}

TEST(EvaluationMetrics, JitterFloorOfOneSpikeIsTheGaussianKernelsResidual) {
  // A constant recording with one tracker spike of delta at sample m, at least 3 samples (the
  // kernel radius) from either end. The smoothed recording there is delta h_i at m + i, with h
  // the normalised Gaussian exp(-i^2 / 2), |i| <= 3 (transitions.h), and exact elsewhere.
  StepRecord r = smoothstepRecord(1, 20);
  r.y.assign(20, kTarget);
  r.history = 4;
  const int m = 10;
  const double delta = 0.02;
  r.y[m] += delta;
  double h[4], z = 0;
  for (int i = 0; i <= 3; ++i) {
    h[i] = std::exp(-0.5 * i * i);
    z += (i ? 2 : 1) * h[i];
  }
  double sq = (1 - h[0] / z) * (1 - h[0] / z);
  for (int i = 1; i <= 3; ++i) sq += 2 * (h[i] / z) * (h[i] / z);
  const int n = 20 - r.history;
  EXPECT_NEAR(jitterFloorError(r), delta / r.amplitude * std::sqrt(sq / n), 1e-12);
  r.y[m] = kTarget;  // no jitter: no floor
  EXPECT_LT(jitterFloorError(r), 1e-15);
}

TEST(EvaluationMetrics, ArxBaselineRecoversALinearLoopWrittenOut) {
  // The "arx" method is identifyHammerstein with linear = true. Data from a linear closed loop
  // written out here (not simulateClosedLoop): y[k] = 1.4 y[k-1] - 0.4 y[k-2] + 0.12 e[k-1]
  // + 0.05 e[k-2], e[k] = u[k] - y[k-1] (alpha 0.4, b (0.12, 0.05)); it must come back exactly.
  std::vector<StepRecord> records;
  for (int i = 0; i < 12; ++i) {
    StepRecord r;
    const int n = 34, sw = 3;
    const double start = 0.01 * i - 0.05, amp = (i % 2 ? -1 : 1) * (0.03 + 0.02 * i);
    r.u.assign(n, start);
    r.y.assign(n, start);
    std::vector<double> e(n, 0.0);
    for (int k = sw; k < n; ++k) r.u[k] = start + amp;
    for (int k = 0; k < n; ++k) {
      if (k > sw) r.y[k] = 1.4 * r.y[k - 1] - 0.4 * r.y[k - 2] + 0.12 * e[k - 1] + 0.05 * e[k - 2];
      e[k] = r.u[k] - r.y[std::max(k - 1, 0)];
    }
    r.history = sw + 1;
    r.switchIndex = sw;
    r.amplitude = std::abs(amp);
    records.push_back(r);
  }
  IdentifyOptions o;
  o.linear = true;
  o.p = 2;
  o.q = 2;
  auto fit = identifyHammerstein(records, o);
  ASSERT_TRUE(fit) << fit.error().message;
  ASSERT_EQ(fit->model.alpha.size(), 1u);
  ASSERT_EQ(fit->model.b.size(), 2u);
  EXPECT_NEAR(fit->model.alpha[0], 0.4, 1e-8);
  EXPECT_NEAR(fit->model.b[0], 0.12, 1e-8);
  EXPECT_NEAR(fit->model.b[1], 0.05, 1e-8);
  EXPECT_LT(fit->simulationRms, 1e-8);
}

}  // namespace
}  // namespace mimic::avatar
