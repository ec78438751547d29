#include "app/outputs/sinks.h"

#include "app/outputs/csv_sink.h"
#include "app/outputs/vmc_sink.h"

namespace mimic::app {

core::Result<std::vector<std::unique_ptr<PoseSink>>> makeSinks(const OutputOptions& options) {
  std::vector<std::unique_ptr<PoseSink>> sinks;
  if (!options.vmc.empty()) {
    auto vmc = VmcSink::open(options.vmc);
    if (!vmc) return std::unexpected(vmc.error());
    sinks.push_back(std::move(*vmc));
  }
  if (!options.csvPath.empty()) {
    auto csv = CsvSink::open(options.csvPath);
    if (!csv) return std::unexpected(csv.error());
    sinks.push_back(std::move(*csv));
  }
  return sinks;
}

}  // namespace mimic::app
