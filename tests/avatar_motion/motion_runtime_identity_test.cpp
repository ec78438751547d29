// The runtime loop is the identified model (issue 13, item 1): with noise off, MotionModels::step
// at exactly one tick per call gives, on every axis of the shipped defaults, the trajectory that
// simulateClosedLoop computes from that axis's HammersteinModel for the same command. The runtime
// re-implements the recurrence in a structure-of-arrays form (no allocation, 1/s precomputed), so
// the two are compared to rounding, not bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "avatar/motion/motion_models.h"

namespace mimic::avatar {
namespace {

constexpr int kTicks = 100;  // 4 s at 25 Hz: every default axis settles well within that

// The axes in MotionModels' order: sorted by marker, stable (motion_models.cpp, create()).
std::vector<const AxisDynamics*> runtimeOrder(const DynamicsParams& p) {
  std::vector<const AxisDynamics*> sorted;
  for (const AxisDynamics& a : p.axes) sorted.push_back(&a);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](auto* x, auto* y) { return x->marker < y->marker; });
  return sorted;
}

// Command of axis `axis` at tick k (k = 0 is the rest before the first step).
using Command = double (*)(int axis, int k);

// Amplitudes spread over the range the defaults were trained on, both signs, per axis.
double amplitudeOf(int axis) { return (axis % 2 ? -1.0 : 1.0) * (0.02 + 0.04 * (axis % 5)); }
double stepCommand(int axis, int k) { return k == 0 ? 0.0 : amplitudeOf(axis); }
// Ramp over 12 ticks (0.48 s) to the amplitude, then held.
double rampCommand(int axis, int k) { return amplitudeOf(axis) * std::min(k, 12) / 12.0; }

void expectRuntimeEqualsSimulation(Command command) {
  auto params = loadDynamics(std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json");
  ASSERT_TRUE(params) << params.error().message;
  MotionOptions o;
  o.noise = false;
  auto m = MotionModels::create(*params, 1, o);
  ASSERT_TRUE(m) << m.error().message;
  const int n = m->axisCount();
  const auto axes = runtimeOrder(*params);
  ASSERT_EQ(static_cast<int>(axes.size()), n);

  // Runtime: at rest at 0, then one step per internal period (0.04 s is exactly 40 ms in the
  // runtime's integer nanoseconds, so each step runs one tick). At that instant the display
  // interpolation stands on the previous tick (it moves towards the newest over the next
  // period: motion_models.h), so after step k displacements() is the output of tick k - 1.
  m->reset();
  std::vector<std::vector<double>> runtime(n, std::vector<double>(kTicks + 1, 0.0));
  std::vector<double> targets(n);
  for (int k = 1; k <= kTicks; ++k) {
    for (int i = 0; i < n; ++i) targets[i] = command(i, k);
    m->step(targets, 1.0 / m->rateHz());
    ASSERT_EQ(m->ticks(), k);
    for (int i = 0; i < n; ++i) runtime[i][k] = m->displacements()[i];
  }

  for (int i = 0; i < n; ++i) {
    const HammersteinModel& model = axes[i]->model;
    std::vector<double> u(kTicks + 1), y0(kTicks + 1, 0.0), sim(kTicks + 1);
    for (int k = 0; k <= kTicks; ++k) u[k] = command(i, k);
    simulateClosedLoop(model, u, y0, 1, sim);
    const double amp = std::abs(amplitudeOf(i));
    double maxDiff = 0;
    for (int k = 1; k <= kTicks; ++k)
      maxDiff = std::max(maxDiff, std::abs(runtime[i][k] - sim[k - 1]));
    EXPECT_LE(maxDiff, 1e-12 * amp) << "axis " << i << " (marker " << axes[i]->marker << ")";
    // Not a vacuous comparison: the axis moved and arrived (within 5 % of the amplitude).
    EXPECT_NEAR(sim[kTicks], u[kTicks], 0.05 * amp) << "axis " << i;
    EXPECT_GT(std::abs(sim[kTicks / 4]), 0.3 * amp) << "axis " << i;
  }
}

TEST(MotionModelsIdentity, StepEqualsSimulateClosedLoopOnEveryDefaultAxis) {
  expectRuntimeEqualsSimulation(stepCommand);
}

TEST(MotionModelsIdentity, RampEqualsSimulateClosedLoopOnEveryDefaultAxis) {
  expectRuntimeEqualsSimulation(rampCommand);
}

}  // namespace
}  // namespace mimic::avatar
