// Learned motion-model parameters: what `mimic train-dynamics` writes and MotionModels runs.
//
// One closed-loop Hammerstein model per marker axis (hammerstein.h), the axes themselves
// (motion_signals.h), the neutral shape in the canonical face frame, the noise clusters with
// their AR(3) command-noise processes (thesis 5.2.3), and the measured std-vs-amplitude fit.
// Stored as JSON ("format": "mimic-dynamics", "version": 1); config/dynamics_default.json is
// the shipped default, learned from real recordings, used when a person model has none.
// Loading validates everything (orders, signs, stability) and names the file and the key in
// errors, e.g. "d.json: axes[3].b: expected 1..4 numbers".
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "avatar/motion/ar_process.h"
#include "avatar/motion/hammerstein.h"
#include "avatar/motion/motion_signals.h"
#include "core/error.h"

namespace mimic::avatar {

constexpr int kDynamicsFormatVersion = 1;

struct AxisDynamics {
  int marker = 0;
  Eigen::Vector2d direction = Eigen::Vector2d::UnitY();  // unit, canonical frame
  HammersteinModel model;
  std::string source = "generic";  // "axis", "region:<name>", "global", the last two with
                                   // "/scaled" (amplitude-normalised pool), or "generic"
  int trainTransitions = 0;        // transitions of this axis used in training
  int cluster = 0;                 // noise cluster index
  double medianDurationS = 0.4;    // of the training transitions (interpolation baselines)
  // The axis's typical amplitude (iod) the model is set for: the median |amplitude| of its
  // training transitions, or the person's after adaptDynamicsToPerson (person_adaptation.h);
  // 0 = unknown (older files). With the pooled trainings (region, global) the N scales are the
  // normalised model's times this; with --pooling axis the model is in absolute units and this
  // is only the reference for adaptation.
  double amplitudeScale = 0;
};

// The measured std of the command perturbation as a line in the transition amplitude (thesis
// 5.2.2.2, Figure 5.6), fitted by fitNoiseVsAmplitude (avatar/learning/variability.h).
struct NoiseAmplitudeFit {
  double slope = 0;        // d std(delta) / d amplitude
  double intercept = 0;    // iod
  double correlation = 0;  // Pearson r of (amplitude, std)
  double tStatistic = 0;   // of the slope
  int transitions = 0;
  bool growsLinearly = false;  // slope > 0 and t > 2 (about 5 % two-sided)
};

struct NoiseCluster {
  std::vector<int> markers;  // for reports; axes carry their own cluster index
  ArProcess ar;              // normalised command noise n[k] of eq. 5.6
};

struct DynamicsParams {
  int version = kDynamicsFormatVersion;
  double rateHz = kInternalRateHz;
  Shape68 neutral{};  // canonical frame (iod), eye centres at (-0.5, 0) and (0.5, 0)
  std::vector<AxisDynamics> axes;
  std::vector<NoiseCluster> clusters;
  NoiseAmplitudeFit noiseFit;
  nlohmann::json training = nlohmann::json::object();  // how it was trained (free-form)

  MarkerAxes markerAxes() const;
};

nlohmann::json toJson(const DynamicsParams& params);
// source names the document in errors (usually the file path).
core::Result<DynamicsParams> dynamicsFromJson(const nlohmann::json& j, const std::string& source);
core::Result<DynamicsParams> loadDynamics(const std::string& path);
core::Result<void> saveDynamics(const DynamicsParams& params, const std::string& path);

// What `mimic inspect dynamics.json` shows: per marker its axes with the thesis-form a_i, b_j,
// N (scales, coefficients, saturation), settling times at a few amplitudes, the clusters with
// their AR(3) coefficients, and the noise-vs-amplitude fit.
nlohmann::json summarizeDynamics(const DynamicsParams& params);
core::Result<nlohmann::json> summarizeDynamicsFile(const std::string& path);

// A hand-set, stable model for every marker (two axes on the mouth, five regional clusters),
// used by tests and benchmarks and as the last resort when no learned file is available.
// Its neutral is a rough frontal face; its dynamics are plausible, not learned.
DynamicsParams makeGenericDynamics();

}  // namespace mimic::avatar
