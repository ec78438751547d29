#include "core/duration_histogram.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace mimic::core {
namespace {

// The exact nearest-rank percentile of a sample, computed by sorting (the definition).
double exactPercentileMs(std::vector<int64_t> us, double p) {
  std::sort(us.begin(), us.end());
  const size_t rank = std::max<size_t>(1, static_cast<size_t>(std::ceil(p / 100.0 * us.size())));
  return us[rank - 1] / 1000.0;
}

TEST(DurationHistogram, EmptyReportsMinusOne) {
  DurationHistogram h;
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.percentileMs(50), -1);
  EXPECT_EQ(h.maxMs(), -1);
  EXPECT_EQ(h.meanMs(), -1);
}

TEST(DurationHistogram, PercentilesWithinOneBinOfTheSortedSample) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> latency(std::log(40000.0), 1.5);  // ~40 ms, tail to seconds
  std::vector<int64_t> samples;
  DurationHistogram h;
  for (int i = 0; i < 5000; ++i) {
    const int64_t us = static_cast<int64_t>(latency(rng));
    samples.push_back(us);
    h.add(us);
  }
  for (double p : {1.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
    const double exact = exactPercentileMs(samples, p);
    const double got = h.percentileMs(p);
    EXPECT_GE(got, exact) << "p" << p;
    const double binMs = (exact * 1000 < DurationHistogram::kFineEndUs ? DurationHistogram::kBinUs
                                                                        : DurationHistogram::kCoarseBinUs) /
                         1000.0;
    EXPECT_LE(got, exact + binMs) << "p" << p;
  }
  EXPECT_DOUBLE_EQ(h.maxMs(), *std::max_element(samples.begin(), samples.end()) / 1000.0);
  double sum = 0;
  for (int64_t s : samples) sum += s;
  EXPECT_NEAR(h.meanMs(), sum / samples.size() / 1000.0, 1e-9);
}

TEST(DurationHistogram, SmallHandCountedCase) {
  DurationHistogram h;
  for (int64_t ms : {10, 20, 30, 40}) h.add(ms * 1000);
  // Nearest rank of 4 samples: p50 is the 2nd (20 ms), p75 the 3rd, p76 the 4th. Each is
  // reported as its bin's upper edge (20 ms is in [20.0, 20.1)), but never above the maximum.
  EXPECT_DOUBLE_EQ(h.percentileMs(50), 20.1);
  EXPECT_DOUBLE_EQ(h.percentileMs(75), 30.1);
  EXPECT_DOUBLE_EQ(h.percentileMs(76), 40.0);
  EXPECT_DOUBLE_EQ(h.percentileMs(0), 10.1);
}

TEST(DurationHistogram, SecondsLongTailsKeepTheirOrderIn10MsBins) {
  DurationHistogram h;
  for (int i = 0; i < 50; ++i) h.add(40'000);  // 40 ms
  for (int i = 0; i < 40; ++i) h.add(3'456'000);  // 3.456 s: a queue backed up
  for (int i = 0; i < 10; ++i) h.add(5'001'000);
  EXPECT_DOUBLE_EQ(h.percentileMs(50), 40.1);    // the 0.1 ms bin [40.0, 40.1)
  EXPECT_DOUBLE_EQ(h.percentileMs(51), 3460.0);  // the 10 ms bin [3450, 3460)
  EXPECT_DOUBLE_EQ(h.percentileMs(91), 5001.0);  // the bin's edge 5010 is above the maximum
  EXPECT_EQ(h.overflow(), 0);
}

TEST(DurationHistogram, OverflowReportsTheExactMaximum) {
  DurationHistogram h;
  h.add(5000);
  h.add(75'000'000);  // 75 s: past the last bin
  h.add(-20);         // a clock step backwards counts as 0
  EXPECT_EQ(h.overflow(), 1);
  EXPECT_DOUBLE_EQ(h.percentileMs(100), 75000.0);
  EXPECT_DOUBLE_EQ(h.percentileMs(1), 0.1);  // the 0 ms sample's bin
  h.clear();
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.overflow(), 0);
}

}  // namespace
}  // namespace mimic::core
