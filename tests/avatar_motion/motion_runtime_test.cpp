// Runtime behaviour of MotionModels::step (thesis 5.3): determinism, variability with noise,
// smooth on-the-fly target changes, relaxation when the target is lost, display-rate
// independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "avatar/motion/motion_models.h"

namespace mimic::avatar {
namespace {

constexpr double kDt = 1.0 / 60.0;  // a typical display rate, not a multiple of 25 Hz

MotionModels make(uint64_t seed, bool noise) {
  MotionOptions o;
  o.noise = noise;
  auto m = MotionModels::create(makeGenericDynamics(), seed, o);
  EXPECT_TRUE(m) << m.error().message;
  return std::move(*m);
}

std::vector<double> uniformTargets(const MotionModels& m, double value) {
  return std::vector<double>(m.axisCount(), value);
}

// Runs `steps` display steps towards targets; returns the trajectory of axis `axis`.
std::vector<double> run(MotionModels& m, const std::vector<double>& targets, int steps,
                        int axis = 0, double dt = kDt) {
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    m.step(targets, dt);
    out.push_back(m.displacements()[axis]);
  }
  return out;
}

TEST(MotionModels, GenericParametersAreValid) {
  const DynamicsParams p = makeGenericDynamics();
  EXPECT_EQ(p.axes.size(), 68u + 20u);  // two axes on the 20 mouth markers
  auto m = MotionModels::create(p, 1);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->axisCount(), 88);
  EXPECT_DOUBLE_EQ(m->rateHz(), 25.0);
}

TEST(MotionModels, SameSeedSameOutput) {
  MotionModels a = make(42, true), b = make(42, true);
  const auto t = uniformTargets(a, 0.1);
  for (int i = 0; i < 200; ++i) {
    a.step(t, kDt);
    b.step(t, kDt);
    for (int k = 0; k < a.axisCount(); ++k)
      ASSERT_EQ(a.displacements()[k], b.displacements()[k]) << "step " << i << " axis " << k;
  }
}

TEST(MotionModels, NoiseOffRepeatedTargetGivesIdenticalMotion) {
  MotionModels m = make(1, false);
  const auto up = uniformTargets(m, 0.1), rest = uniformTargets(m, 0.0);
  // A 50 Hz display (dt exact in nanoseconds) and even step counts: both runs start in the
  // same phase of the 25 Hz tick, so the displayed samples are comparable one to one.
  const auto first = run(m, up, 100, 0, 0.02);
  run(m, rest, 1500, 0, 0.02);  // 30 s back at neutral: settled to below 1e-15
  const auto second = run(m, up, 100, 0, 0.02);
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) EXPECT_NEAR(first[i], second[i], 1e-12) << i;
}

TEST(MotionModels, NoiseOnRepeatedTargetGivesDifferentButEquallySettledMotion) {
  MotionModels m = make(1, true);
  const auto up = uniformTargets(m, 0.1), rest = uniformTargets(m, 0.0);
  const auto first = run(m, up, 120);
  run(m, rest, 156);
  const auto second = run(m, up, 120);
  double maxDiff = 0;
  for (size_t i = 0; i < first.size(); ++i)
    maxDiff = std::max(maxDiff, std::abs(first[i] - second[i]));
  EXPECT_GT(maxDiff, 0.002);  // visibly different paths (2 % of the amplitude)...
  // ...that both end on the target: the noise multiplies the command, which vanishes at rest.
  EXPECT_NEAR(first.back(), 0.1, 1e-3);
  EXPECT_NEAR(second.back(), 0.1, 1e-3);
}

TEST(MotionModels, DifferentSeedsDiffer) {
  MotionModels a = make(1, true), b = make(2, true);
  const auto t = uniformTargets(a, 0.1);
  const auto ya = run(a, t, 40), yb = run(b, t, 40);
  EXPECT_NE(ya, yb);
}

TEST(MotionModels, TargetChangedMidTransitionIsFollowedSmoothly) {
  MotionModels m = make(1, false);
  const auto up = uniformTargets(m, 0.15), down = uniformTargets(m, -0.1);
  // Reference: the largest per-step change of a plain step from 0 to 0.15 - (-0.1) = 0.25.
  MotionModels ref = make(1, false);
  const auto big = run(ref, uniformTargets(ref, 0.25), 150);
  double refMax = std::abs(big[0]), refAccel = 0;
  for (size_t i = 1; i < big.size(); ++i) refMax = std::max(refMax, std::abs(big[i] - big[i - 1]));
  for (size_t i = 2; i < big.size(); ++i)
    refAccel = std::max(refAccel, std::abs(big[i] - 2 * big[i - 1] + big[i - 2]));

  auto y = run(m, up, 12);  // mid-transition (0.2 s into a ~0.5 s move)
  ASSERT_GT(y.back(), 0.02);
  ASSERT_LT(y.back(), 0.14);
  const auto after = run(m, down, 150);
  y.insert(y.end(), after.begin(), after.end());
  double maxStep = 0, maxAccel = 0;
  for (size_t i = 1; i < y.size(); ++i) maxStep = std::max(maxStep, std::abs(y[i] - y[i - 1]));
  for (size_t i = 2; i < y.size(); ++i)
    maxAccel = std::max(maxAccel, std::abs(y[i] - 2 * y[i - 1] + y[i - 2]));
  // No jump: the per-step change never exceeds what a plain step of the same total swing
  // produces, and it changes gradually: reversing a moving marker brakes it at most twice as
  // hard as the plain step accelerates (the command swings by up to twice the step).
  EXPECT_LE(maxStep, refMax * 1.05);
  EXPECT_LE(maxAccel, 2.0 * refAccel);
  EXPECT_NEAR(y.back(), -0.1, 1e-3);
}

TEST(MotionModels, LostTargetRelaxesToNeutral) {
  MotionModels m = make(1, false);
  run(m, uniformTargets(m, 0.12), 120);
  ASSERT_NEAR(m.displacements()[0], 0.12, 1e-3);
  const auto hold = run(m, {}, 12);  // 0.2 s: still within the 0.3 s hold
  EXPECT_NEAR(hold.back(), 0.12, 1e-3);
  const auto relax = run(m, {}, 600);  // 10 s lost
  EXPECT_LT(std::abs(relax.back()), 1e-3);
  double maxStep = 0;
  for (size_t i = 1; i < relax.size(); ++i)
    maxStep = std::max(maxStep, std::abs(relax[i] - relax[i - 1]));
  EXPECT_LT(maxStep, 0.01);  // a gradual relaxation, not a snap back
  // A target arriving again is picked up from where the face is.
  const auto back = run(m, uniformTargets(m, 0.05), 150);
  EXPECT_NEAR(back.back(), 0.05, 1e-3);
}

TEST(MotionModels, InternalRateIsIndependentOfDisplayRate) {
  MotionModels a = make(3, true), b = make(3, true);
  const auto t = uniformTargets(a, 0.08);
  for (int i = 0; i < 50; ++i) {
    a.step(t, 0.04);                              // one tick per call
    for (int j = 0; j < 4; ++j) b.step(t, 0.01);  // four calls per tick
    ASSERT_EQ(a.ticks(), b.ticks());
    for (int k = 0; k < a.axisCount(); ++k) ASSERT_EQ(a.displacements()[k], b.displacements()[k]);
  }
}

TEST(MotionModels, DisplayInterpolatesBetweenTicks) {
  MotionModels m = make(1, false);
  const auto t = uniformTargets(m, 0.1);
  m.step(t, 0.2);  // 5 ticks
  const double before = m.displacements()[0];
  m.step(t, 0.02);  // half a tick: no tick, half way between the last two ticks
  const double half = m.displacements()[0];
  m.step(t, 0.02);  // completes the tick
  const double after = m.displacements()[0];
  EXPECT_GT(half, before);
  EXPECT_GT(after, half);
}

TEST(MotionModels, StalledDisplayDoesNotRace) {
  MotionModels m = make(1, false);
  m.step(uniformTargets(m, 0.1), 10.0);  // a 10 s stall
  EXPECT_EQ(m.ticks(), 8);               // maxTicksPerStep, the rest is dropped
}

TEST(MotionModels, MarkerPositionsAndTargetsFromShapeRoundTrip) {
  MotionModels m = make(1, false);
  const DynamicsParams p = makeGenericDynamics();
  Shape68 shape = p.neutral;
  shape[57].y() += 0.1;   // lower lip down
  shape[48].x() -= 0.05;  // left mouth corner out
  std::vector<double> targets(m.axisCount());
  m.targetsFromShape(shape, targets);
  run(m, targets, 200);
  std::vector<Eigen::Vector2d> pos(kMarkers);
  m.markerPositions(pos);
  EXPECT_NEAR((pos[57] - shape[57]).norm(), 0.0, 1e-3);
  EXPECT_NEAR((pos[48] - shape[48]).norm(), 0.0, 1e-3);
  EXPECT_NEAR((pos[30] - shape[30]).norm(), 0.0, 1e-9);
}

TEST(MotionModels, CreateRejectsInconsistentParameters) {
  DynamicsParams p = makeGenericDynamics();
  p.axes[3].cluster = 9;
  auto m = MotionModels::create(p, 1);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message, "motion models: axis 3 has no noise cluster");
  p = makeGenericDynamics();
  p.axes[5].model.b = {2.0, 1.5};
  m = MotionModels::create(p, 1);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message, "motion models: axis 5 is unstable");
}

}  // namespace
}  // namespace mimic::avatar
