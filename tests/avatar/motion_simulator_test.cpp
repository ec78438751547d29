// simulateClosedLoop against the thesis equations written out by hand (issue 13, item 2). The
// identification tests generate their "known system" data with simulateClosedLoop itself, so
// they only show that identification inverts the simulator; these pin the simulator to
//   e[k] = (u[k] - y[k-1]) (1 + n[k]),  v[k] = N(e[k]),
//   y[k] = a1 y[k-1] + a2 y[k-2] + a3 y[k-3] + b1 v[k-1] + b2 v[k-2]
// (hammerstein.h), with samples before 0 repeating sample 0.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "avatar/motion/hammerstein.h"

namespace mimic::avatar {
namespace {

// alpha (0.3, -0.1) in the increment form is, in the thesis form 1 - sum a_i q^-i =
// (1 - q^-1)(1 - 0.3 q^-1 + 0.1 q^-2): a = (1.3, -0.4, 0.1).
HammersteinModel model() {
  HammersteinModel m;
  m.alpha = {0.3, -0.1};
  m.b = {0.2, 0.1};
  m.n.scales = {0.1};
  m.n.coeffs = {0.4, 0.6};  // N(e) = 0.4 e + 0.6 e / (1 + |e| / 0.1)
  return m;
}

const std::vector<double> kU = {0, 0, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1};
const std::vector<double> kNoise = {0, 0.1, -0.2, 0.05, 0, 0.3, -0.1, 0};
const std::vector<double> kHistory = {0.01, 0.02};  // y[0], y[1]: initial conditions

TEST(SimulateClosedLoop, FirstSamplesMatchValuesComputedByHand) {
  // By hand: v[0] = N(-0.01) = -0.004 - 0.006 / 1.1 = -0.0094545...,
  // v[1] = N(-0.01 * 1.1) = -0.0044 - 0.0066 / 1.11 = -0.0103459...,
  // y[2] = 1.3 * 0.02 - 0.4 * 0.01 + 0.1 * 0.01 + 0.2 v[1] + 0.1 v[0] = 0.0199853...,
  // v[2] = N((0.3 - 0.02) * 0.8) = N(0.224), y[3] = 1.3 y[2] - 0.4 * 0.02 + 0.1 * 0.01
  // + 0.2 v[2] + 0.1 v[1], and so on (values below from an independent script).
  std::vector<double> out(kU.size());
  std::vector<double> y(kU.size(), 0.0);
  y[0] = kHistory[0];
  y[1] = kHistory[1];
  simulateClosedLoop(model(), kU, y, 2, out, kNoise);
  EXPECT_EQ(out[0], 0.01);
  EXPECT_EQ(out[1], 0.02);
  EXPECT_NEAR(out[2], 0.01998535626535627, 1e-15);
  EXPECT_NEAR(out[3], 0.044162664846664854, 1e-15);
  EXPECT_NEAR(out[4], 0.09700113359097368, 1e-15);
  EXPECT_NEAR(out[5], 0.1557674345792913, 1e-15);
  EXPECT_NEAR(out[6], 0.18342295910025858, 1e-15);
  EXPECT_NEAR(out[7], 0.17819864948725717, 1e-15);
}

TEST(SimulateClosedLoop, FollowsTheThesisRecurrenceWrittenOut) {
  // A longer run with varying command and noise, against the recurrence in the thesis form
  // (coefficients a_i typed in, not taken from HammersteinModel::a()).
  const int n = 80;
  std::vector<double> u(n), noise(n), y(n, 0.0);
  for (int k = 0; k < n; ++k) {
    u[k] = k < 5 ? 0.05 : k < 40 ? 0.25 : -0.1;
    noise[k] = 0.2 * std::sin(0.7 * k);
  }
  y[0] = y[1] = y[2] = 0.05;
  const int history = 3;
  std::vector<double> out(n);
  simulateClosedLoop(model(), u, y, history, out, noise);

  const double a1 = 1.3, a2 = -0.4, a3 = 0.1, b1 = 0.2, b2 = 0.1;
  auto N = [](double e) { return 0.4 * e + 0.6 * e / (1 + std::abs(e) / 0.1); };
  std::vector<double> yy(n), v(n);
  auto Y = [&](int k) { return yy[k < 0 ? 0 : k]; };
  auto V = [&](int k) { return v[k < 0 ? 0 : k]; };
  for (int k = 0; k < n; ++k) {
    yy[k] = k < history ? y[k]
                        : a1 * Y(k - 1) + a2 * Y(k - 2) + a3 * Y(k - 3) + b1 * V(k - 1) +
                              b2 * V(k - 2);
    v[k] = N((u[k] - Y(k - 1)) * (1 + noise[k]));
  }
  for (int k = 0; k < n; ++k) EXPECT_NEAR(out[k], yy[k], 1e-13) << k;
  // The run is not trivial: it went up towards 0.25 and down past 0.
  EXPECT_GT(yy[39], 0.2);
  EXPECT_LT(yy[n - 1], 0.0);
}

TEST(SimulateClosedLoop, WithoutNoiseTheCommandErrorIsNotScaled) {
  // Empty noise = n[k] = 0; a zero noise vector must give the same samples exactly.
  std::vector<double> y(kU.size(), 0.0), a(kU.size()), b(kU.size());
  simulateClosedLoop(model(), kU, y, 1, a);
  simulateClosedLoop(model(), kU, y, 1, b, std::vector<double>(kU.size(), 0.0));
  for (size_t k = 0; k < kU.size(); ++k) EXPECT_EQ(a[k], b[k]) << k;
  // First move by hand: y[1] = y[0] + b1 v[0] = 0 (v[0] = N(0) = 0), y[2] = b1 v[1] = 0 (u[1]
  // = 0), y[3] = 1.3 y[2] + 0.2 N(0.3) + 0.1 v[1] = 0.2 (0.12 + 0.6 * 0.3 / 4) = 0.033.
  EXPECT_EQ(a[1], 0.0);
  EXPECT_EQ(a[2], 0.0);
  EXPECT_NEAR(a[3], 0.033, 1e-15);
}

}  // namespace
}  // namespace mimic::avatar
