// calibrate and inspect: thin adapters around analysis/person_model (issue 3).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "analysis/person_model/calibration.h"
#include "analysis/person_model/person_model.h"
#include "app/calibration_report.h"
#include "app/direction_labels.h"
#include "avatar/model/default_head.h"
#include "app/command.h"
#include "app/person_dynamics.h"
#include "avatar/motion/dynamics_params.h"
#include "capture/video_file_source.h"

namespace mimic::app {

void registerCalibrateCommands(CLI::App& app, CommandContext& context) {
  {
    struct Args {
      std::string video, out, report, dynamics;
      bool noDynamics = false;
      int maxFrames = 1500;
      int64_t neutralFrame = -1;
      bool removePose = false;
      std::string tracker = "aam";
      int64_t maxFramesRead = -1;
      float maxYaw = analysis::CalibrationOptions{}.maxYawDeg;
      float maxPitch = analysis::CalibrationOptions{}.maxPitchDeg;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("calibrate", "Build a person model from a recording");
    cmd->add_option("video", a->video, "Recording of the person's face")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out", a->out, "Person model file to write")->required();
    cmd->add_option("--report", a->report,
                    "Directory for the calibration report (JSON, pictures, CSV)");
    cmd->add_option("--max-corpus", a->maxFrames, "Frames kept in the corpus at most")
        ->check(CLI::Range(20, 100000))
        ->capture_default_str();
    cmd->add_option("--neutral-frame", a->neutralFrame,
                    "Source frame index of a neutral (resting) face; default: chosen "
                    "automatically (check it in the report's disk_faces.png)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--max-yaw", a->maxYaw,
                    "Drop frames turned further than this (degrees, from the usual pose)")
        ->check(CLI::Range(1.0, 90.0))
        ->capture_default_str();
    cmd->add_option("--max-pitch", a->maxPitch,
                    "Drop frames nodding further than this (degrees, from the usual pose)")
        ->check(CLI::Range(1.0, 90.0))
        ->capture_default_str();
    cmd->add_option("--max-frames", a->maxFramesRead, "Read only the first N frames of the video")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--remove-pose", a->removePose,
                  "Also remove the appearance component that varies linearly with the head "
                  "pose (when the person turns their head independently of the expression)");
    cmd->add_option("--tracker", a->tracker,
                    "aam: build the 2.5D AAM (3D shape model, pose-free appearance, the fitter's "
                    "second pass over the corpus); dlib: the 2D model of dlib's landmarks only "
                    "(no AAM tracking with it)")
        ->check(CLI::IsMember({"aam", "dlib"}))
        ->capture_default_str();
    auto* dynamicsOpt = cmd->add_option("--dynamics", a->dynamics,
                                        "Motion dynamics to adapt to the person (default: the "
                                        "shipped config/dynamics_default.json)")
                            ->check(CLI::ExistingFile);
    cmd->add_flag("--no-dynamics", a->noDynamics,
                  "Do not store motion dynamics in the model (the avatar then moves with the "
                  "shipped defaults, unadapted)")
        ->excludes(dynamicsOpt);
    cmd->callback([&context, a] {
      const core::Config* config = context.config();
      if (!config) return;
      analysis::CalibrationOptions options;
      options.maxCorpusFrames = a->maxFrames;
      options.neutralFrame = a->neutralFrame;
      options.maxYawDeg = a->maxYaw;
      options.maxPitchDeg = a->maxPitch;
      options.removePoseComponent = a->removePose;
      options.maxFramesRead = a->maxFramesRead;
      options.poseFree = a->tracker == "aam";
      // The dynamics to adapt, loaded before the tracking pass: a --dynamics file that cannot be
      // adapted fails now; unusable shipped defaults only mean no dynamics are stored.
      core::Result<ChosenDynamics> base = core::fail("not requested");
      if (!a->noDynamics) {
        base = loadAdaptableDynamics(a->dynamics);
        if (!base && !a->dynamics.empty()) return context.fail(base.error().message);
      }
      // The landmark track of the whole video, for the motion dynamics (thesis ch. 5).
      avatar::LandmarkTrack track;
      track.name = std::filesystem::path(a->video).stem().string();
      if (!a->noDynamics)
        options.onObservation = [&track](const analysis::FaceObservation& obs) {
          appendObservation(track, obs);
        };
      analysis::CalibrationStats stats;
      auto source = capture::VideoFileSource::open(a->video, capture::Pacing::kFast);
      if (!source) return context.fail(source.error().message);
      auto model = analysis::calibratePerson(**source, a->video, config->tracker, options, &stats);
      if (!model) return context.fail(model.error().message);
      std::fprintf(stderr,
                   "calibrate: %d frames read, %d tracked, %d too small, %d turned; corpus %d; "
                   "tracking %.1f s, model %.1f s\n",
                   stats.framesRead, stats.framesTracked, stats.framesSmall, stats.framesTurned,
                   stats.corpusSize, stats.trackSeconds, stats.modelSeconds);
      if (model->hasShapeModel())
        std::fprintf(stderr,
                     "calibrate: 2.5D AAM: 3D shape model with %d modes (reprojection %.2f px); "
                     "corpus fitted in %.1f s, residual median %.3f, gate %.3f\n",
                     stats.shapeModes3d, stats.sfmRmsPx, stats.fitSeconds,
                     stats.fitResidualMedian, stats.fitGate);
      if (!a->noDynamics) {
        // The dynamics' saturation follows this person's amplitude scales
        // (avatar/motion/person_adaptation.h). Without them the model is still usable.
        core::Result<PersonDynamics> dynamics =
            base ? adaptDynamicsForPerson(track, *base) : std::unexpected(base.error());
        if (!dynamics) {
          std::fprintf(stderr,
                       "calibrate: warning: no motion dynamics stored (the avatar will use the "
                       "shipped defaults): %s\n",
                       dynamics.error().message.c_str());
        } else {
          model->motionDynamics = std::move(dynamics->json);
          const nlohmann::json& r = dynamics->report;
          std::fprintf(stderr,
                       "calibrate: motion dynamics adapted from %s: %d transitions, amplitudes "
                       "%.2fx its reference scales, %d axes with their own scale\n",
                       r.value("base", std::string("?")).c_str(), r.value("transitions", 0),
                       r.value("amplitude_factor", 1.0), r.value("axes_with_own_scale", 0));
        }
      }
      // Direction names (issue 11 item 6): the EMFACS emotion of the default head's pose at
      // each direction, else the landmark geometry's suggestion.
      {
        const avatar::AvatarModel head = avatar::toAvatarModel(avatar::buildDefaultHead());
        auto readings = readDirections(*model, head);
        if (!readings) {
          std::fprintf(stderr, "calibrate: warning: no EMFACS labels (%s); the landmark labels "
                               "are kept\n", readings.error().message.c_str());
        } else {
          const std::vector<std::string> landmarkLabels = model->labels;
          takeEmfacsLabels(*model, *readings);
          for (size_t d = 0; d < readings->size(); ++d) {
            const DirectionReading& r = (*readings)[d];
            std::fprintf(stderr, "calibrate: d%zu %s (EMFACS: %s %.2f; landmarks: %s)\n", d,
                         model->labels[d].c_str(), r.emfacs.empty() ? "-" : r.emfacs.c_str(),
                         r.scores.empty() ? 0.0 : r.scores.front().score,
                         d < landmarkLabels.size() ? landmarkLabels[d].c_str() : "-");
          }
        }
      }
      if (auto saved = analysis::savePersonModel(*model, a->out); !saved)
        return context.fail(saved.error().message);
      if (!a->report.empty()) {
        if (auto written = writeCalibrationReport(*model, stats, a->report); !written)
          return context.fail(written.error().message);
      }
      context.exitCode = 0;
    });
  }
  {
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand(
        "inspect", "Describe a person model or a motion-dynamics file (.json)");
    cmd->add_option("model", *path,
                    "Person model written by `mimic calibrate`, or dynamics written by "
                    "`mimic train-dynamics` (e.g. config/dynamics_default.json)")
        ->required();
    cmd->add_flag("--json", *json, "Print JSON (the only format so far)");
    // The callback holds every variable CLI11 writes into: `json` was not held, so parsing
    // `--json` wrote into freed memory (found by the suite under AddressSanitizer).
    cmd->callback([&context, path, json] {
      (void)json;  // JSON is the only format so far
      if (std::filesystem::path(*path).extension() == ".json") {
        // Per-marker coefficients, N, settling times, AR(3) and clusters (thesis ch. 5).
        auto summary = avatar::summarizeDynamicsFile(*path);
        if (!summary) return context.fail(summary.error().message);
        std::printf("%s\n", summary->dump(2).c_str());
        context.exitCode = 0;
        return;
      }
      auto model = analysis::loadPersonModel(*path);
      if (!model) return context.fail(model.error().message);
      std::printf("%s\n", describePersonModel(*model).dump(2).c_str());
      context.exitCode = 0;
    });
  }
}

}  // namespace mimic::app
