// calibrate and inspect: thin adapters around app/calibrate_workflow.h and
// analysis/person_model (issue 3).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "analysis/person_model/person_model.h"
#include "app/calibrate_workflow.h"
#include "app/calibration_report.h"
#include "app/command.h"
#include "avatar/motion/dynamics_params.h"

namespace mimic::app {

void registerCalibrateCommands(CLI::App& app, CommandContext& context) {
  {
    struct Args {
      CalibrateOptions options;
      std::string tracker = "aam";
    };
    auto a = std::make_shared<Args>();
    analysis::CalibrationOptions& calibration = a->options.calibration;
    CLI::App* cmd = app.add_subcommand("calibrate", "Build a person model from a recording");
    cmd->add_option("video", a->options.video, "Recording of the person's face")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out", a->options.out, "Person model file to write")->required();
    cmd->add_option("--report", a->options.report,
                    "Directory for the calibration report (JSON, pictures, CSV)");
    cmd->add_option("--max-corpus", calibration.maxCorpusFrames,
                    "Frames kept in the corpus at most")
        ->check(CLI::Range(20, 100000))
        ->capture_default_str();
    cmd->add_option("--neutral-frame", calibration.neutralFrame,
                    "Source frame index of a neutral (resting) face; default: chosen "
                    "automatically (check it in the report's disk_faces.png)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--max-yaw", calibration.maxYawDeg,
                    "Drop frames turned further than this (degrees, from the usual pose)")
        ->check(CLI::Range(1.0, 90.0))
        ->capture_default_str();
    cmd->add_option("--max-pitch", calibration.maxPitchDeg,
                    "Drop frames nodding further than this (degrees, from the usual pose)")
        ->check(CLI::Range(1.0, 90.0))
        ->capture_default_str();
    cmd->add_option("--max-frames", calibration.maxFramesRead,
                    "Read only the first N frames of the video")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--tracking-threads", calibration.trackingThreads,
                    "Track the video in this many contiguous segments at once (0: one per core, "
                    "at most 4; 1: serially, the default)")
        ->check(CLI::Range(0, 16))
        ->capture_default_str();
    cmd->add_flag("--remove-pose", calibration.removePoseComponent,
                  "Also remove the appearance component that varies linearly with the head "
                  "pose (when the person turns their head independently of the expression)");
    cmd->add_option("--tracker", a->tracker,
                    "aam: build the 2.5D AAM (3D shape model, pose-free appearance, the fitter's "
                    "second pass over the corpus); dlib: the 2D model of dlib's landmarks only "
                    "(no AAM tracking with it)")
        ->check(CLI::IsMember({"aam", "dlib"}))
        ->capture_default_str();
    auto* dynamicsOpt = cmd->add_option("--dynamics", a->options.dynamics,
                                        "Motion dynamics to adapt to the person (default: the "
                                        "shipped config/dynamics_default.json)")
                            ->check(CLI::ExistingFile);
    cmd->add_flag("--no-dynamics", a->options.noDynamics,
                  "Do not store motion dynamics in the model (the avatar then moves with the "
                  "shipped defaults, unadapted)")
        ->excludes(dynamicsOpt);
    cmd->callback([&context, a] {
      const core::Config* config = context.config();
      if (!config) return;
      a->options.calibration.poseFree = a->tracker == "aam";
      auto calibrated = runCalibration(a->options, config->tracker);
      if (!calibrated) return context.fail(calibrated.error().message);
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
