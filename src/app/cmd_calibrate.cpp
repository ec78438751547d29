// calibrate and inspect: thin adapters around analysis/person_model (issue 3).
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "analysis/person_model/calibration.h"
#include "analysis/person_model/person_model.h"
#include "app/command.h"
#include "avatar/motion/dynamics_params.h"

namespace mimic::app {


// The facts `mimic inspect --json` prints about a person model.
nlohmann::json describePersonModel(const analysis::PersonModel& m) {
  nlohmann::json j;
  j["source_video"] = m.sourceVideo;
  j["frames_read"] = m.framesRead;
  j["corpus_size"] = m.corpus.cols();
  j["appearance_modes"] = m.aam.appearance.numModes();
  j["appearance_variance_kept"] = m.aam.appearance.keptFraction();
  j["shape_modes"] = m.aam.shape.numModes();
  j["texture_modes"] = m.aam.texture.numModes();
  j["neutral_frame"] = m.directions.neutralIndex >= 0 &&
                               m.directions.neutralIndex < static_cast<int>(m.corpusSeq.size())
                           ? m.corpusSeq[m.directions.neutralIndex]
                           : -1;
  j["dominant_directions"] = m.directions.numDirections();
  j["manifold_dimension"] = m.manifold.dimension;
  nlohmann::json table = nlohmann::json::array();
  for (const analysis::DimensionalityRow& r : m.dimensionality) {
    nlohmann::json row{{"dimension", r.dimension}, {"available", r.available}};
    if (r.available) {
      row["simplices"] = r.numSimplices;
      row["mean_error"] = r.meanError;
      row["p98_error"] = r.p98Error;
    } else {
      row["reason"] = r.reason;
    }
    table.push_back(row);
  }
  j["projection_error"] = table;
  nlohmann::json reduced = nlohmann::json::array();
  for (size_t i = 0; i < m.reducedDatabase.frames.size(); ++i) {
    const int f = m.reducedDatabase.frames[i];
    nlohmann::json e{{"corpus_index", f}};
    if (f >= 0 && f < static_cast<int>(m.corpusSeq.size())) e["frame"] = m.corpusSeq[f];
    if (i < m.reducedDatabase.steps.size()) {
      e["mean_error"] = m.reducedDatabase.steps[i].meanError;
      e["max_error"] = m.reducedDatabase.steps[i].maxError;
    }
    reduced.push_back(e);
  }
  j["reduced_database"] = reduced;
  j["labels"] = m.labels;
  return j;
}

// Figure 3.12-style plot: mean (blue) and 98th-percentile (red) projection error against the
// manifold dimension, unavailable dimensions left out.
cv::Mat projectionErrorPlot(const std::vector<analysis::DimensionalityRow>& rows) {
  const cv::Size size(480, 320);
  const int left = 60, right = 20, top = 20, bottom = 40;
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  double maxError = 0;
  int maxDim = 1;
  for (const auto& r : rows) {
    maxDim = std::max(maxDim, r.dimension);
    if (r.available) maxError = std::max(maxError, r.p98Error);
  }
  if (maxError <= 0) maxError = 1;
  auto at = [&](int dim, double e) {
    const double x = left + (dim - 1) * double(size.width - left - right) / std::max(1, maxDim - 1);
    const double y = size.height - bottom - e / maxError * (size.height - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  cv::line(img, at(1, 0), at(maxDim, 0), cv::Scalar(0, 0, 0));
  cv::line(img, at(1, 0), at(1, maxError), cv::Scalar(0, 0, 0));
  for (int d = 1; d <= maxDim; ++d)
    cv::putText(img, std::to_string(d), at(d, 0) + cv::Point(-4, 18), cv::FONT_HERSHEY_SIMPLEX,
                0.4, cv::Scalar(0, 0, 0));
  char label[32];
  std::snprintf(label, sizeof(label), "%.3g", maxError);
  cv::putText(img, label, at(1, maxError) + cv::Point(-55, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0));
  cv::putText(img, "manifold dimension", cv::Point(size.width / 2 - 60, size.height - 5),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  for (int series = 0; series < 2; ++series) {
    const cv::Scalar colour = series == 0 ? cv::Scalar(200, 0, 0) : cv::Scalar(0, 0, 200);
    std::optional<cv::Point> prev;
    for (const auto& r : rows) {
      if (!r.available) continue;
      const cv::Point p = at(r.dimension, series == 0 ? r.meanError : r.p98Error);
      if (prev) cv::line(img, *prev, p, colour, 2, cv::LINE_AA);
      cv::circle(img, p, 3, colour, cv::FILLED, cv::LINE_AA);
      prev = p;
    }
  }
  return img;
}

void registerCalibrateCommands(CLI::App& app, CommandContext& context) {
  {
    struct Args {
      std::string video, out, report;
      int maxFrames = 1500;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("calibrate", "Build a person model from a recording");
    cmd->add_option("video", a->video, "Recording of the person's face")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out", a->out, "Person model file to write")->required();
    cmd->add_option("--report", a->report, "Directory for the calibration report (JSON)");
    cmd->add_option("--max-corpus", a->maxFrames, "Frames kept in the corpus at most")
        ->check(CLI::Range(20, 100000))
        ->capture_default_str();
    cmd->callback([&context, a] {
      const core::Config* config = context.config();
      if (!config) return;
      analysis::CalibrationOptions options;
      options.maxCorpusFrames = a->maxFrames;
      analysis::CalibrationStats stats;
      auto model = analysis::calibratePerson(a->video, config->tracker, options, &stats);
      if (!model) return context.fail(model.error().message);
      if (auto saved = analysis::savePersonModel(*model, a->out); !saved)
        return context.fail(saved.error().message);
      std::fprintf(stderr,
                   "calibrate: %d frames read, %d tracked, %d too small, %d turned; corpus %d; "
                   "tracking %.1f s, model %.1f s\n",
                   stats.framesRead, stats.framesTracked, stats.framesSmall, stats.framesTurned,
                   stats.corpusSize, stats.trackSeconds, stats.modelSeconds);
      if (!a->report.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a->report, ec);
        const std::string path = a->report + "/calibration.json";
        std::FILE* f = std::fopen(path.c_str(), "w");
        if (!f) return context.fail(path + ": cannot open for writing");
        nlohmann::json j = describePersonModel(*model);
        j["stats"] = {{"frames_tracked", stats.framesTracked},
                      {"frames_too_small", stats.framesSmall},
                      {"frames_turned", stats.framesTurned},
                      {"track_seconds", stats.trackSeconds},
                      {"model_seconds", stats.modelSeconds}};
        const std::string text = j.dump(2) + "\n";
        std::fwrite(text.data(), 1, text.size(), f);
        std::fclose(f);
        const std::string plot = a->report + "/projection_error.png";
        if (!cv::imwrite(plot, projectionErrorPlot(model->dimensionality)))
          return context.fail(plot + ": cannot write");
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
    cmd->callback([&context, path] {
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
