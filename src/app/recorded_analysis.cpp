#include "app/recorded_analysis.h"

#include <algorithm>
#include <unordered_map>

#include "analysis/fitting/fit_trace.h"

namespace mimic::app {

core::Result<RecordedAnalysis> RecordedAnalysis::load(const std::string& tracePath) {
  RecordedAnalysis out;
  std::unordered_map<int64_t, size_t> lineOfSeq;  // 1-based line of each seq
  size_t appearanceLine = 0;
  auto check = [&](const analysis::FitTraceRecord& rec, size_t line) -> std::string {
    const analysis::FaceFit& fit = rec.fit;
    if (auto [it, fresh] = lineOfSeq.emplace(fit.seq, line); !fresh)
      return "seq " + std::to_string(fit.seq) + " appears twice (first on line " +
             std::to_string(it->second) + ")";
    if (const auto n = static_cast<int>(fit.appearance.size()); n > 0) {
      if (appearanceLine == 0) {
        out.appearanceSize_ = n;
        appearanceLine = line;
      } else if (n != out.appearanceSize_) {
        return "appearance has " + std::to_string(n) + " values, line " +
               std::to_string(appearanceLine) + "'s has " + std::to_string(out.appearanceSize_);
      }
    }
    return {};
  };
  auto trace = analysis::readFitTrace(tracePath, {}, check);
  if (!trace) return std::unexpected(trace.error());
  out.path_ = tracePath;
  out.tornBytes_ = trace->tornBytes;
  out.fits_.reserve(trace->records.size());
  for (analysis::FitTraceRecord& rec : trace->records) {
    if (rec.fit.ok()) ++out.okFrames_;
    out.fits_.push_back(std::move(rec.fit));
  }
  std::sort(out.fits_.begin(), out.fits_.end(),
            [](const analysis::FaceFit& a, const analysis::FaceFit& b) { return a.seq < b.seq; });
  return out;
}

const analysis::FaceFit* RecordedAnalysis::find(int64_t seq) const {
  auto it = std::lower_bound(fits_.begin(), fits_.end(), seq,
                             [](const analysis::FaceFit& f, int64_t s) { return f.seq < s; });
  return it != fits_.end() && it->seq == seq ? &*it : nullptr;
}

}  // namespace mimic::app
