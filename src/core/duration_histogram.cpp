#include "core/duration_histogram.h"

#include <algorithm>
#include <cmath>

namespace mimic::core {

void DurationHistogram::add(int64_t micros) {
  micros = std::max<int64_t>(micros, 0);
  const int64_t bin = micros < kFineEndUs
                          ? micros / kBinUs
                          : kFineBins + (micros - kFineEndUs) / kCoarseBinUs;
  if (bin < kFineBins + kCoarseBins) ++bins_[static_cast<size_t>(bin)];
  else ++overflow_;
  ++count_;
  maxUs_ = std::max(maxUs_, micros);
  sumUs_ += static_cast<double>(micros);
}

void DurationHistogram::clear() { *this = DurationHistogram(); }

double DurationHistogram::percentileMs(double p) const {
  if (count_ == 0) return -1;
  p = std::clamp(p, 0.0, 100.0);
  // Nearest rank: the smallest sample with at least p% of the samples at or below it.
  const int64_t rank =
      std::max<int64_t>(1, static_cast<int64_t>(std::ceil(p / 100.0 * static_cast<double>(count_))));
  int64_t seen = 0;
  for (int i = 0; i < kFineBins + kCoarseBins; ++i) {
    seen += bins_[static_cast<size_t>(i)];
    if (seen < rank) continue;
    const int64_t upperUs = i < kFineBins ? (i + 1) * kBinUs
                                          : kFineEndUs + (i - kFineBins + 1) * kCoarseBinUs;
    return std::min(upperUs, maxUs_) / 1000.0;
  }
  return maxUs_ / 1000.0;
}

}  // namespace mimic::core
