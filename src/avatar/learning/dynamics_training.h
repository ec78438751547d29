// Training the motion models from landmark tracks (thesis 5.1.3-5.2.3), as a plain function:
// `mimic train-dynamics` is a thin adapter around trainDynamics(), and the evaluation reuses
// the same steps (prepareMotionData, fitAxisModels) on its train/test splits.
//
// Steps: align + resample (face_signals.h) -> marker axes -> axis signals -> transitions
// (transitions.h) -> one closed-loop Hammerstein model per axis (hammerstein_identification.h),
// pooled per face region (jaw, brows, nose, eyes, mouth) and then globally when an axis has too
// few transitions -> command perturbations by model inversion, std-vs-amplitude fit
// (variability.h) -> noise clusters by spectral clustering on velocity synchrony -> one AR(3)
// per cluster (Burg, ar_fit.h).
// Deterministic for given inputs and options; thread-safe (no shared state).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "avatar/learning/face_signals.h"
#include "avatar/learning/hammerstein_identification.h"
#include "avatar/learning/landmark_track.h"
#include "avatar/learning/spectral_clustering.h"
#include "avatar/learning/transitions.h"
#include "avatar/motion/dynamics_params.h"

namespace mimic::avatar {

// Which transitions an axis's model is identified from.
enum class ModelPooling {
  // Own transitions when the axis has at least minAxisTransitions, else its face region's
  // (at least minRegionTransitions), else all; in absolute iod units.
  kAxis,
  // The transitions of every axis of the face region (fewer than minRegionTransitions: all),
  // each axis's trajectories divided by its own amplitude scale (median |amplitude| of its
  // training transitions) so that one model serves markers that move 0.02 iod and 0.2 iod
  // alike; the model is mapped back per axis by scaling the N scales by the axis's scale
  // (lambda N(e / lambda) keeps the N family). A region of tens of markers gives hundreds of
  // transitions where one axis gives tens: the per-axis models overfit the recordings they were
  // trained on (leave-one-recording-out).
  kRegion,
  kGlobal,  // as kRegion, all axes in one pool
};

struct TrainOptions {
  AxisOptions axes;
  TransitionOptions transitions;
  IdentifyOptions identify;
  int minAxisTransitions = 20;    // fewer: the axis uses its region's model
  int minRegionTransitions = 12;  // fewer: the region uses the global model
  int minScaleTransitions = 5;    // fewer: an axis's amplitude scale is its region's (or all)
  ModelPooling pooling = ModelPooling::kGlobal;
  // With kRegion / kGlobal: normalise each recording's trajectories by that person's own axis
  // scales (person_adaptation.h) rather than by the axis's scale over all recordings, so that
  // the pooled model learns dynamics relative to each person's range of motion; false: one
  // scale per axis for everyone.
  bool personScales = true;
  // Simulate (refine and evaluate) from rest at the start value rather than from the recorded,
  // jittered samples before the switch (see toStepRecord).
  bool restStart = true;
  double minCommandFraction = 0.3;
  bool smoothBeforeInversion = true;  // strip tracker jitter before recovering command noise
  int arOrder = 3;
  bool burg = true;  // false: Yule-Walker
  SpectralOptions clustering{.kMin = 2, .kMax = 10};
  // Runtime cap on a cluster's noise std (relative command). The measured value (0.6-0.9 on the
  // shipped dlib recordings) also holds the timing errors of the detected transitions and the
  // tracker's artefacts, not only motor variability; the thesis shows "subtle" variations.
  double maxNoiseStd = 0.3;
};

// Region of an iBUG marker: 0 jaw, 1 brows, 2 nose, 3 eyes, 4 mouth.
int markerRegion(int marker);
const char* regionName(int region);

struct MotionData {
  std::vector<FaceSignals> recordings;
  MarkerAxes axes;
  std::array<MarkerAxisStats, kMarkers> axisStats{};
  std::vector<Eigen::MatrixXd> axisSignals;  // per recording: frames x axes
  std::vector<Transition> transitions;       // all axes, all recordings
  std::vector<TransitionCounts> counts;      // per recording
};

// fixedAxes: project on these axes instead of fitting new ones (held-out data).
core::Result<MotionData> prepareMotionData(std::span<const LandmarkTrack> tracks,
                                           const TrainOptions& options,
                                           const MarkerAxes* fixedAxes = nullptr);

struct AxisModels {
  std::vector<HammersteinModel> models;  // per axis
  std::vector<std::string> source;       // "axis", "region:<name>", "global"
  std::vector<int> trainTransitions;     // own transitions per axis
  std::vector<double> medianDurationS;   // per axis (own >= minAxisTransitions, else region/all)
  std::vector<double> amplitudeScale;    // per axis: median |amplitude| (iod), own when
                                         // >= minScaleTransitions, else region/all
  // With personScales: per recording, per axis, the scale its trajectories were divided by.
  std::vector<std::vector<double>> recordingScale;
};

const char* poolingName(ModelPooling pooling);

// linear = true fits the ARX baseline (N(e) = e) with the same orders and procedure.
core::Result<AxisModels> fitAxisModels(const MotionData& data, const TrainOptions& options,
                                       bool linear);

// Full training. What was found and chosen (counts per recording, axes, model sources,
// clustering, AR fits) is reported in DynamicsParams::training.
core::Result<DynamicsParams> trainDynamics(std::span<const LandmarkTrack> tracks,
                                           const TrainOptions& options);

// The per-transition variability measurements behind Figure 5.6 (and the AR fit).
struct VariabilityData {
  std::vector<double> amplitude, stdDelta;      // one per transition
  std::vector<std::vector<double>> normalized;  // per transition (see variability.h)
  std::vector<int> axis;                        // per transition
};
VariabilityData measureVariability(const MotionData& data, const AxisModels& models,
                                   const TrainOptions& options);

}  // namespace mimic::avatar
