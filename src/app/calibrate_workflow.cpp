#include "app/calibrate_workflow.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include "app/calibration_report.h"
#include "app/direction_labels.h"
#include "app/person_dynamics.h"
#include "avatar/model/default_head.h"
#include "capture/video_file_source.h"

namespace mimic::app {
namespace {

void printStats(const analysis::PersonModel& model, const analysis::CalibrationStats& stats) {
  std::fprintf(stderr,
               "calibrate: %d frames read, %d tracked, %d too small, %d turned; corpus %d; "
               "tracking %.1f s, model %.1f s\n",
               stats.framesRead, stats.framesTracked, stats.framesSmall, stats.framesTurned,
               stats.corpusSize, stats.trackSeconds, stats.modelSeconds);
  std::fprintf(stderr,
               "calibrate: model stages: 3D shapes %.1f s, AAM %.1f s, corpus fit %.1f s, "
               "reading %.1f s\n",
               stats.shapeSeconds, stats.aamSeconds, stats.fitSeconds, stats.readingSeconds);
  if (model.hasShapeModel())
    std::fprintf(stderr,
                 "calibrate: 2.5D AAM: 3D shape model with %d modes (reprojection %.2f px); "
                 "corpus fitted in %.1f s, residual median %.3f, gate %.3f\n",
                 stats.shapeModes3d, stats.sfmRmsPx, stats.fitSeconds, stats.fitResidualMedian,
                 stats.fitGate);
}

// Step 3. The dynamics' saturation follows this person's amplitude scales. Without them the
// model is still usable: a failure is a warning.
bool storeAdaptedDynamics(analysis::PersonModel& model, const avatar::LandmarkTrack& track,
                          const core::Result<ChosenDynamics>& base) {
  core::Result<PersonDynamics> dynamics =
      base ? adaptDynamicsForPerson(track, *base) : std::unexpected(base.error());
  if (!dynamics) {
    std::fprintf(stderr,
                 "calibrate: warning: no motion dynamics stored (the avatar will use the "
                 "shipped defaults): %s\n",
                 dynamics.error().message.c_str());
    return false;
  }
  model.motionDynamics = std::move(dynamics->json);
  const nlohmann::json& r = dynamics->report;
  std::fprintf(stderr,
               "calibrate: motion dynamics adapted from %s: %d transitions, amplitudes "
               "%.2fx its reference scales, %d axes with their own scale\n",
               r.value("base", std::string("?")).c_str(), r.value("transitions", 0),
               r.value("amplitude_factor", 1.0), r.value("axes_with_own_scale", 0));
  return true;
}

// Step 4. Without EMFACS readings the landmark labels stay: a failure is a warning.
void nameDirections(analysis::PersonModel& model) {
  const avatar::AvatarModel head = avatar::toAvatarModel(avatar::buildDefaultHead());
  auto readings = readDirections(model, head);
  if (!readings) {
    std::fprintf(stderr,
                 "calibrate: warning: no EMFACS labels (%s); the landmark labels "
                 "are kept\n",
                 readings.error().message.c_str());
    return;
  }
  const std::vector<std::string> landmarkLabels = model.labels;
  takeEmfacsLabels(model, *readings);
  for (size_t d = 0; d < readings->size(); ++d) {
    const DirectionReading& r = (*readings)[d];
    std::fprintf(stderr, "calibrate: d%zu %s (EMFACS: %s %.2f; landmarks: %s)\n", d,
                 model.labels[d].c_str(), r.emfacs.empty() ? "-" : r.emfacs.c_str(),
                 r.scores.empty() ? 0.0 : r.scores.front().score,
                 d < landmarkLabels.size() ? landmarkLabels[d].c_str() : "-");
  }
}

}  // namespace

core::Result<CalibrateResult> runCalibration(const CalibrateOptions& options,
                                             const core::TrackerConfig& tracker) {
  // 1. A --dynamics file that cannot be adapted fails now; unusable shipped defaults only mean
  // no dynamics are stored.
  core::Result<ChosenDynamics> base = core::fail("not requested");
  if (!options.noDynamics) {
    base = loadAdaptableDynamics(options.dynamics);
    if (!base && !options.dynamics.empty()) return std::unexpected(base.error());
  }
  // 2. The model, and the landmark track of the whole video for the motion dynamics (thesis
  // ch. 5).
  avatar::LandmarkTrack track;
  track.name = std::filesystem::path(options.video).stem().string();
  analysis::CalibrationOptions calibration = options.calibration;
  if (!options.noDynamics)
    calibration.onObservation = [&track](const analysis::FaceObservation& obs) {
      appendObservation(track, obs);
    };
  // The terminal meter, rewritten in place: only on a terminal.
  if (isatty(STDERR_FILENO))
    calibration.onTrackingProgress = [](int64_t done, int64_t total, double seconds, bool finished) {
      if (total > 0) {
        const double eta = done > 0 ? seconds / done * std::max<int64_t>(0, total - done) : 0;
        std::fprintf(stderr, "\rcalibrate: %lld/%lld frames (ETA %.0f s)   ",
                     static_cast<long long>(done), static_cast<long long>(total), eta);
      } else {
        std::fprintf(stderr, "\rcalibrate: %lld frames   ", static_cast<long long>(done));
      }
      if (finished) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  CalibrateResult result;
  // Opened once per tracking segment (analysis/person_model/calibration.h).
  const analysis::OpenFrameSource open =
      [&]() -> core::Result<std::unique_ptr<capture::FrameSource>> {
    auto source = capture::VideoFileSource::open(options.video, capture::Pacing::kFast);
    if (!source) return std::unexpected(source.error());
    return std::unique_ptr<capture::FrameSource>(std::move(*source));
  };
  auto model = analysis::calibratePerson(open, options.video, tracker, calibration, &result.stats);
  if (!model) return std::unexpected(model.error());
  result.model = std::move(*model);
  printStats(result.model, result.stats);
  // 3.
  if (!options.noDynamics) result.dynamicsStored = storeAdaptedDynamics(result.model, track, base);
  // 4.
  nameDirections(result.model);
  // 5.
  if (auto saved = analysis::savePersonModel(result.model, options.out); !saved)
    return std::unexpected(saved.error());
  if (!options.report.empty()) {
    if (auto written = writeCalibrationReport(result.model, result.stats, options.report); !written)
      return std::unexpected(written.error());
  }
  return result;
}

}  // namespace mimic::app
