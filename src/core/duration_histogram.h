// A histogram of durations (latencies, stage times) with percentiles, for run summaries and
// soak reports.
//
// Fixed bins, so add() never allocates (it runs once per frame on the main thread): 0.1 ms
// wide from 0 to 2 s, 10 ms wide from 2 s to 60 s, then an overflow count. Percentiles are
// nearest-rank on the bins: the reported value is the upper edge of the bin holding the rank-th
// smallest sample (never above the maximum), so it is at most one bin width (0.1 ms below 2 s,
// 10 ms above) over the exact nearest-rank percentile; a rank in the overflow reports the
// exact maximum. Not thread-safe: one writer (and reader) at a time.
#pragma once

#include <array>
#include <cstdint>

namespace mimic::core {

class DurationHistogram {
 public:
  static constexpr int64_t kBinUs = 100;          // fine bins: 0 .. 2 s
  static constexpr int kFineBins = 20000;
  static constexpr int64_t kCoarseBinUs = 10000;  // coarse bins: 2 .. 60 s
  static constexpr int kCoarseBins = 5800;
  static constexpr int64_t kFineEndUs = kBinUs * kFineBins;

  // Negative durations (clock misuse) count as 0.
  void add(int64_t micros);
  void clear();

  int64_t count() const { return count_; }
  int64_t overflow() const { return overflow_; }
  // p in [0, 100]; -1 when empty.
  double percentileMs(double p) const;
  double maxMs() const { return count_ ? maxUs_ / 1000.0 : -1; }
  double meanMs() const { return count_ ? sumUs_ / 1000.0 / static_cast<double>(count_) : -1; }

 private:
  std::array<uint32_t, kFineBins + kCoarseBins> bins_{};
  int64_t count_ = 0;
  int64_t overflow_ = 0;
  int64_t maxUs_ = 0;
  double sumUs_ = 0;
};

}  // namespace mimic::core
