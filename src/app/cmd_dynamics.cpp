// train-dynamics and eval-dynamics: thin adapters around avatar/learning (thesis chapter 5).
#include <cstdio>
#include <memory>

#include "app/command.h"
#include "app/dynamics_plots.h"
#include "avatar/learning/dynamics_evaluation.h"
#include "avatar/learning/dynamics_training.h"

namespace mimic::app {
namespace {

constexpr const char* kTracesHelp =
    "Landmark traces (JSON Lines, one object per frame) written by "
    "`mimic replay <video> --headless --trace <file>`";

struct DynamicsArgs {  // defaults from the library's option structs
  std::vector<std::string> traces;
  int p = avatar::IdentifyOptions{}.p;
  int q = avatar::IdentifyOptions{}.q;
  bool noRefine = false;
  int clusters = 0;
  int minAxisTransitions = avatar::TrainOptions{}.minAxisTransitions;
  std::string pooling = avatar::poolingName(avatar::TrainOptions{}.pooling);
  bool recordedStart = !avatar::TrainOptions{}.restStart;
  int switchLead = avatar::TransitionOptions{}.switchLead;
  bool weightPerSample = !avatar::IdentifyOptions{}.weightPerTransition;
  std::vector<double> scaleFactors = avatar::IdentifyOptions{}.scaleFactors;
  bool sharedScales = !avatar::TrainOptions{}.personScales;
};

void addModelOptions(CLI::App* cmd, DynamicsArgs& a) {
  cmd->add_option("traces", a.traces, kTracesHelp)->required()->check(CLI::ExistingFile);
  cmd->add_option("--ar-order", a.p, "Order p of the linear part (includes the integrator)")
      ->check(CLI::Range(1, avatar::kMaxModelOrder))
      ->capture_default_str();
  cmd->add_option("--input-order", a.q, "Order q of the input part")
      ->check(CLI::Range(1, avatar::kMaxModelOrder))
      ->capture_default_str();
  cmd->add_flag("--no-refine", a.noRefine,
                "Equation-error identification only (no simulation-error refinement)");
  cmd->add_option("--clusters", a.clusters, "Number of noise clusters (0 = from the eigengap)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--min-axis-transitions", a.minAxisTransitions,
                  "Fewer transitions on an axis: it uses its face region's model")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--pooling", a.pooling,
                  "Transitions a model is fitted on: axis (own, else region, else all; iod units), "
                  "region or global (all axes of the region / face, each in units of its own "
                  "amplitude scale)")
      ->check(CLI::IsMember({"axis", "region", "global"}))
      ->capture_default_str();
  cmd->add_flag("--recorded-start", a.recordedStart,
                "Simulate from the recorded samples before the command switch instead of from "
                "rest at the start value");
  cmd->add_option("--n-scales", a.scaleFactors,
                  "Saturation scales of N, in multiples of the median training amplitude")
      ->expected(1, avatar::kMaxBasis - 1)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--weight-per-sample", a.weightPerSample,
                "Refine on the error summed over samples (long transitions weigh more) instead of "
                "each transition's mean squared error");
  cmd->add_flag("--shared-scales", a.sharedScales,
                "Normalise every recording by the same per-axis amplitude scale instead of each "
                "person's own (see person_adaptation.h)");
  cmd->add_option("--switch-lead", a.switchLead,
                  "Command switch, in samples before the detected 5% onset of a transition")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
}

avatar::TrainOptions trainOptions(const DynamicsArgs& a) {
  avatar::TrainOptions o;
  o.identify.p = a.p;
  o.identify.q = a.q;
  o.identify.refine = !a.noRefine;
  o.clustering.kFixed = a.clusters;
  o.minAxisTransitions = a.minAxisTransitions;
  o.pooling = a.pooling == "axis"     ? avatar::ModelPooling::kAxis
              : a.pooling == "global" ? avatar::ModelPooling::kGlobal
                                      : avatar::ModelPooling::kRegion;
  o.restStart = !a.recordedStart;
  o.identify.weightPerTransition = !a.weightPerSample;
  o.identify.scaleFactors = a.scaleFactors;
  o.transitions.switchLead = a.switchLead;
  o.personScales = !a.sharedScales;
  return o;
}

bool readTraces(const std::vector<std::string>& paths, std::vector<avatar::LandmarkTrack>& out,
                CommandContext& context) {
  for (const std::string& path : paths) {
    auto t = avatar::readLandmarkTrack(path);
    if (!t) {
      context.fail(t.error().message);
      return false;
    }
    out.push_back(std::move(*t));
  }
  return true;
}

}  // namespace

void registerDynamicsCommands(CLI::App& app, CommandContext& context) {
  {
    auto args = std::make_shared<DynamicsArgs>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand(
        "train-dynamics",
        "Learn the motion models (per-marker Hammerstein dynamics, AR(3) command noise, noise "
        "clusters; thesis ch. 5) from landmark traces");
    addModelOptions(cmd, *args);
    cmd->add_option("--out", *out, "Dynamics file to write (JSON)")->required();
    cmd->callback([&context, args, out] {
      std::vector<avatar::LandmarkTrack> tracks;
      if (!readTraces(args->traces, tracks, context)) return;
      auto params = avatar::trainDynamics(tracks, trainOptions(*args));
      if (!params) return context.fail(params.error().message);
      if (auto saved = avatar::saveDynamics(*params, *out); !saved)
        return context.fail(saved.error().message);
      const auto& t = params->training;
      for (const auto& r : t["recordings"])
        std::fprintf(stderr, "train-dynamics: %s: %d transitions (%d samples at %.0f Hz)\n",
                     r["name"].get<std::string>().c_str(), r["transitions"]["accepted"].get<int>(),
                     r["valid_samples"].get<int>(), params->rateHz);
      std::fprintf(
          stderr,
          "train-dynamics: %zu recordings, %d transitions, %d axes (%zu markers with two), "
          "%zu noise clusters; wrote %s\n",
          tracks.size(), t.value("transitions", 0), t.value("axes", 0),
          t["markers_with_two_axes"].size(), params->clusters.size(), out->c_str());
    });
  }
  {
    auto args = std::make_shared<DynamicsArgs>();
    auto json = std::make_shared<bool>(false);
    auto split = std::make_shared<std::string>("auto");
    auto plots = std::make_shared<std::string>();
    auto noAdapt = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand(
        "eval-dynamics",
        "Held-out evaluation of the motion models against linear ARX, smoothstep and linear "
        "interpolation (RMS error normalised by amplitude)");
    addModelOptions(cmd, *args);
    cmd->add_flag("--json", *json, "Print the results as one JSON object");
    cmd->add_option("--split", *split,
                    "recording: leave one recording out (default with 2+ traces); time: train on "
                    "the first 70% of each trace, test on the rest (default with 1 trace)")
        ->check(CLI::IsMember({"auto", "recording", "time"}))
        ->capture_default_str();
    cmd->add_flag("--no-person-adaptation", *noAdapt,
                  "Test every person with the training amplitude scales instead of their own "
                  "(measured on data of that person that is not tested on)");
    cmd->add_option("--plots", *plots,
                    "Write PNG figures (step responses, noise vs amplitude, clusters, settling) "
                    "into this directory");
    cmd->callback([&context, args, json, split, plots, noAdapt] {
      std::vector<avatar::LandmarkTrack> tracks;
      if (!readTraces(args->traces, tracks, context)) return;
      avatar::EvalOptions o;
      o.train = trainOptions(*args);
      o.split = *split;
      o.adaptToPerson = !*noAdapt;
      auto res = avatar::evaluateDynamics(tracks, o);
      if (!res) return context.fail(res.error().message);
      if (!plots->empty()) {
        // Figures 5.6 / 5.7 describe models trained on everything given.
        auto data = avatar::prepareMotionData(tracks, o.train);
        if (!data) return context.fail(data.error().message);
        auto models = avatar::fitAxisModels(*data, o.train, false);
        auto params = avatar::trainDynamics(tracks, o.train);
        if (!models) return context.fail(models.error().message);
        if (!params) return context.fail(params.error().message);
        const auto var = avatar::measureVariability(*data, *models, o.train);
        auto written = avatar::writeDynamicsPlots(*plots, *res, *params, var);
        if (!written) return context.fail(written.error().message);
        for (const std::string& p : *written)
          std::fprintf(stderr, "eval-dynamics: wrote %s\n", p.c_str());
      }
      if (*json) {
        std::printf("%s\n", res->report.dump(2).c_str());
        return;
      }
      const auto& r = res->report;
      std::printf("split: %s\n", r["split"].get<std::string>().c_str());
      std::printf("%-16s %10s %12s %7s %22s\n", "method", "rms_error", "median_error", "n_test",
                  "rms_error_vs_smoothed");
      for (const char* m : avatar::kEvalMethods)
        std::printf("%-16s %10.4f %12.4f %7d %22.4f\n", m, r[m]["rms_error"].get<double>(),
                    r[m]["median_error"].get<double>(), r[m]["n_test"].get<int>(),
                    r[m]["rms_error_vs_smoothed"].get<double>());
      std::printf("%-16s %10.4f %12.4f  (smoothed recording vs raw: the tracker-jitter floor)\n",
                  "jitter_floor", r["jitter_floor"]["rms_error"].get<double>(),
                  r["jitter_floor"]["median_error"].get<double>());
    });
  }
}

}  // namespace mimic::app
