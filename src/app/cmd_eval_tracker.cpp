// eval-tracker: the 2.5D AAM tracker against dlib on held-out frames of a recording (issue 10).
//
// Calibrates a person model on the first --train-fraction of the frames, then tracks the rest
// with dlib (FaceTracker, the reference), the AAM tracker (FitTracker) and the AAM tracker with
// One Euro smoothing, and reports agreement with dlib, jitter (both on the same frames), lag and
// time per frame (analysis/fitting/tracker_evaluation.h).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/fitting/fit_tracker.h"
#include "analysis/fitting/tracker_evaluation.h"
#include "analysis/person_model/calibration.h"
#include "app/command.h"
#include "capture/video_file_source.h"

namespace mimic::app {
namespace {

using Clock = std::chrono::steady_clock;

struct Arm {
  std::string name;
  std::unique_ptr<analysis::FitTracker> tracker;
  analysis::LandmarkTrack2d track;
  int ok = 0, lost = 0, notConverged = 0;
  double seconds = 0;
  int64_t iterations = 0;
};

core::Result<int64_t> countFrames(const std::string& video) {
  auto source = capture::VideoFileSource::open(video, capture::Pacing::kFast);
  if (!source) return std::unexpected(source.error());
  int64_t n = 0;
  for (;;) {
    auto f = (*source)->next();
    if (!f) return std::unexpected(f.error());
    if (!f->has_value()) return n;
    ++n;
  }
}

nlohmann::json armJson(const Arm& arm, const analysis::LandmarkTrack2d& reference, double fps) {
  const analysis::TrackComparison c = analysis::compareTracks(arm.track, reference);
  const int frames = static_cast<int>(arm.track.size());
  nlohmann::json j = {
      {"ok", arm.ok},
      {"not_converged", arm.notConverged},
      {"lost", arm.lost},
      {"ms_per_frame", frames ? 1e3 * arm.seconds / frames : 0.0},
      {"iterations_mean", arm.ok ? static_cast<double>(arm.iterations) / arm.ok : 0.0},
      {"frames_compared", c.framesBoth},
      {"nme_mean", c.nmeMean},
      {"nme_median", c.nmeMedian},
      {"triples", c.triples},
      {"jitter", c.jitter},
      {"dlib_jitter", c.referenceJitter},
      {"jitter_ratio", c.referenceJitter > 0 ? c.jitter / c.referenceJitter : 0.0},
  };
  const double lag = analysis::estimateLagFrames(arm.track, reference);
  j["lag_frames"] = lag;
  j["lag_ms"] = fps > 0 ? 1e3 * lag / fps : 0.0;
  return j;
}

}  // namespace

void registerTrackerCommands(CLI::App& app, CommandContext& context) {
  struct Args {
    std::string video;
    double trainFraction = 0.6;
    bool json = false;
    analysis::AamFitterOptions fitter;
    int referenceWidth = analysis::AamOptions{}.referenceWidthPx;
    analysis::OneEuroParams oneEuro = analysis::FitTrackerOptions{}.landmarkFilter;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval-tracker",
      "Calibrate on the first part of a recording, then compare the 2.5D AAM tracker with dlib "
      "on the rest (agreement, jitter, lag, time)");
  cmd->add_option("video", a->video, "Recording of one person's face")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--train-fraction", a->trainFraction,
                  "Fraction of the frames (from the start) the person model is calibrated on")
      ->check(CLI::Range(0.1, 0.9))
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print JSON (the only format so far)");
  cmd->add_option("--fit-levels", a->fitter.levels, "Fitter resolution levels")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  cmd->add_option("--fit-iterations", a->fitter.fineIterations, "Fitter iterations, finest level")
      ->check(CLI::Range(1, 60))
      ->capture_default_str();
  cmd->add_option("--fit-tolerance", a->fitter.tolerancePx,
                  "Fitter convergence tolerance (pixels a landmark moves)")
      ->check(CLI::Range(0.001, 5.0))
      ->capture_default_str();
  cmd->add_option("--reference-width", a->referenceWidth,
                  "Width of the AAM texture reference frame (pixels; the fitter's resolution)")
      ->check(CLI::Range(32, 256))
      ->capture_default_str();
  cmd->add_option("--one-euro-min-cutoff", a->oneEuro.minCutoffHz,
                  "One Euro arm: cut-off of a still face (Hz)")
      ->check(CLI::Range(0.01, 30.0))
      ->capture_default_str();
  cmd->add_option("--one-euro-beta", a->oneEuro.beta,
                  "One Euro arm: cut-off rise per pixel/second of landmark speed")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->callback([&context, a] {
    const core::Config* config = context.config();
    if (!config) return;
    auto total = countFrames(a->video);
    if (!total) return context.fail(total.error().message);
    const int64_t train = static_cast<int64_t>(a->trainFraction * static_cast<double>(*total));
    if (train < 10 || *total - train < 3)
      return context.fail(a->video + ": " + std::to_string(*total) +
                          " frames are too few to split into training and test frames");

    auto source = capture::VideoFileSource::open(a->video, capture::Pacing::kFast);
    if (!source) return context.fail(source.error().message);
    analysis::CalibrationOptions options;
    options.fitter = a->fitter;
    options.aam.referenceWidthPx = a->referenceWidth;
    options.maxFramesRead = train;
    analysis::CalibrationStats stats;
    auto model = analysis::calibratePerson(**source, a->video, config->tracker, options, &stats);
    if (!model) return context.fail(model.error().message);
    auto person = std::make_shared<const analysis::PersonModel>(std::move(*model));

    auto dlib = analysis::FaceTracker::create(config->tracker);
    if (!dlib) return context.fail(dlib.error().message);
    std::vector<Arm> arms(2);
    arms[0].name = "aam";
    arms[1].name = "aam_one_euro";
    for (int k = 0; k < 2; ++k) {
      analysis::FitTrackerOptions o;
      o.smoothing = k == 1;
      o.landmarkFilter = a->oneEuro;
      o.fitter = a->fitter;
      auto t = analysis::FitTracker::create(config->tracker, person, o);
      if (!t) return context.fail(t.error().message);
      arms[k].tracker = std::move(*t);
    }
    Arm reference;
    auto test = capture::VideoFileSource::open(a->video, capture::Pacing::kFast);
    if (!test) return context.fail(test.error().message);
    const double fps = (*test)->nominalFps();
    for (int64_t i = 0;; ++i) {
      auto next = (*test)->next();
      if (!next) return context.fail(next.error().message);
      if (!next->has_value()) break;
      if (i < train) continue;
      const capture::Frame& f = **next;
      auto t0 = Clock::now();
      const analysis::FaceObservation obs = (*dlib)->track(f.bgr, f.seq, f.timestampUs);
      reference.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      const bool refOk = obs.status == analysis::TrackStatus::kOk;
      reference.ok += refOk;
      reference.track.push_back(refOk ? std::optional(obs.landmarksPx) : std::nullopt);
      for (Arm& arm : arms) {
        t0 = Clock::now();
        const analysis::FaceFit fit = arm.tracker->track(f.bgr, f.seq, f.timestampUs);
        arm.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        arm.ok += fit.ok();
        arm.lost += fit.status == analysis::FitStatus::kLost;
        arm.notConverged += fit.status == analysis::FitStatus::kNotConverged;
        if (fit.ok()) arm.iterations += fit.iterations;
        arm.track.push_back(fit.ok() ? std::optional(fit.landmarksPx) : std::nullopt);
      }
    }
    const int testFrames = static_cast<int>(reference.track.size());
    nlohmann::json out = {
        {"video", a->video},
        {"frames", *total},
        {"train_frames", train},
        {"test_frames", testFrames},
        {"calibration",
         {{"corpus", stats.corpusSize},
          {"shape_modes_3d", stats.shapeModes3d},
          {"sfm_rms_px", stats.sfmRmsPx},
          {"fit_residual_median", stats.fitResidualMedian},
          {"fit_gate", stats.fitGate}}},
        {"dlib",
         {{"ok", reference.ok},
          {"ms_per_frame", testFrames ? 1e3 * reference.seconds / testFrames : 0.0}}},
    };
    for (const Arm& arm : arms) out[arm.name] = armJson(arm, reference.track, fps);
    std::printf("%s\n", out.dump(2).c_str());
    context.exitCode = 0;
  });
}

}  // namespace mimic::app
