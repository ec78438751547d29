#include "avatar/learning/dynamics_training.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "avatar/learning/ar_fit.h"
#include "avatar/learning/person_adaptation.h"
#include "avatar/learning/variability.h"

namespace mimic::avatar {

int markerRegion(int m) {
  if (m <= 16) return 0;
  if (m <= 26) return 1;
  if (m <= 35) return 2;
  if (m <= 47) return 3;
  return 4;
}

const char* regionName(int region) {
  static const char* names[] = {"jaw", "brows", "nose", "eyes", "mouth"};
  return names[std::clamp(region, 0, 4)];
}

namespace {

constexpr int kRegions = 5;

nlohmann::json countsJson(const TransitionCounts& c) {
  return {{"accepted", c.accepted},
          {"moves_examined", c.moves},
          {"rejected_plateau", c.rejectedPlateau},
          {"rejected_amplitude", c.rejectedAmplitude},
          {"rejected_edge", c.rejectedEdge},
          {"rejected_long", c.rejectedLong}};
}

}  // namespace

core::Result<MotionData> prepareMotionData(std::span<const LandmarkTrack> tracks,
                                           const TrainOptions& options,
                                           const MarkerAxes* fixedAxes) {
  if (tracks.empty()) return core::fail("motion data: no recordings");
  MotionData d;
  for (const LandmarkTrack& t : tracks) {
    auto s = alignAndResample(t);
    if (!s) return std::unexpected(s.error());
    d.recordings.push_back(std::move(*s));
  }
  d.axes = fixedAxes ? *fixedAxes : fitMarkerAxes(d.recordings, options.axes, &d.axisStats);
  d.counts.resize(d.recordings.size());
  for (size_t r = 0; r < d.recordings.size(); ++r) {
    d.axisSignals.push_back(projectOnAxes(d.recordings[r], d.axes));
    const Eigen::MatrixXd& sig = d.axisSignals.back();
    for (int a = 0; a < d.axes.size(); ++a) {
      std::span<const double> col(sig.col(a).data(), static_cast<size_t>(sig.rows()));
      for (Transition& t :
           extractTransitions(col, static_cast<int>(r), a, options.transitions, &d.counts[r]))
        d.transitions.push_back(std::move(t));
    }
  }
  return d;
}

const char* poolingName(ModelPooling pooling) {
  switch (pooling) {
    case ModelPooling::kAxis: return "axis";
    case ModelPooling::kRegion: return "region";
    case ModelPooling::kGlobal: return "global";
  }
  return "?";
}

namespace {

StepRecord scaled(StepRecord r, double s) {
  for (double& v : r.u) v /= s;
  for (double& v : r.y) v /= s;
  r.amplitude /= s;
  return r;
}

}  // namespace

core::Result<AxisModels> fitAxisModels(const MotionData& data, const TrainOptions& options,
                                       bool linear) {
  const int nAxes = data.axes.size();
  const double rate = data.recordings.front().rateHz;
  std::vector<std::vector<StepRecord>> perAxis(nAxes);
  std::vector<std::vector<double>> durations(nAxes), amplitudes(nAxes);
  for (const Transition& t : data.transitions) {
    perAxis[t.axis].push_back(toStepRecord(t, options.restStart));
    durations[t.axis].push_back(t.durationSamples() / rate);
    amplitudes[t.axis].push_back(std::abs(t.amplitude()));
  }
  IdentifyOptions io = options.identify;
  io.linear = linear;

  // Durations and amplitude scales: own when the axis has enough transitions, else pooled.
  std::vector<double> allDur, allAmp;
  std::vector<std::vector<double>> regionDur(kRegions), regionAmp(kRegions);
  for (int a = 0; a < nAxes; ++a) {
    const int reg = markerRegion(data.axes.axes[a].marker);
    for (size_t i = 0; i < perAxis[a].size(); ++i) {
      allDur.push_back(durations[a][i]);
      allAmp.push_back(amplitudes[a][i]);
      regionDur[reg].push_back(durations[a][i]);
      regionAmp[reg].push_back(amplitudes[a][i]);
    }
  }
  if (allDur.empty()) return core::fail("training: no transitions found");
  AxisModels out;
  for (int a = 0; a < nAxes; ++a) {
    const int reg = markerRegion(data.axes.axes[a].marker);
    const bool own = static_cast<int>(perAxis[a].size()) >= options.minAxisTransitions;
    const bool region = static_cast<int>(regionDur[reg].size()) >= options.minRegionTransitions;
    out.medianDurationS.push_back(medianOf(own ? durations[a] : region ? regionDur[reg] : allDur));
    const bool ownScale = static_cast<int>(perAxis[a].size()) >= options.minScaleTransitions;
    out.amplitudeScale.push_back(
        medianOf(ownScale ? amplitudes[a] : region ? regionAmp[reg] : allAmp));
    out.trainTransitions.push_back(static_cast<int>(perAxis[a].size()));
  }

  // Pools: absolute units for kAxis, per-axis amplitude units otherwise (each person's own
  // with personScales).
  const bool normalise = options.pooling != ModelPooling::kAxis;
  if (normalise && options.personScales) {
    std::vector<std::vector<Transition>> byRecording(data.recordings.size());
    for (const Transition& t : data.transitions) byRecording[t.recording].push_back(t);
    for (const auto& ts : byRecording)
      out.recordingScale.push_back(
          personAmplitudeScales(ts, out.amplitudeScale, options.minScaleTransitions).scale);
  }
  std::vector<StepRecord> all;
  std::vector<std::vector<StepRecord>> perRegion(kRegions);
  for (const Transition& t : data.transitions) {
    const int a = t.axis;
    const int reg = markerRegion(data.axes.axes[a].marker);
    StepRecord x = toStepRecord(t, options.restStart);
    if (normalise)
      x = scaled(std::move(x), options.personScales ? out.recordingScale[t.recording][a]
                                                    : out.amplitudeScale[a]);
    if (options.pooling != ModelPooling::kGlobal) perRegion[reg].push_back(x);
    all.push_back(std::move(x));
  }
  auto global = identifyHammerstein(all, io);
  if (!global)
    return core::fail("training: global model from " + std::to_string(all.size()) +
                      " transitions failed: " + global.error().message);
  std::vector<HammersteinModel> regionModel(kRegions, global->model);
  std::vector<std::string> regionSource(kRegions, "global");
  for (int r = 0; r < kRegions; ++r) {
    if (static_cast<int>(perRegion[r].size()) < options.minRegionTransitions) continue;
    if (auto m = identifyHammerstein(perRegion[r], io)) {
      regionModel[r] = m->model;
      regionSource[r] = std::string("region:") + regionName(r);
    }
  }
  for (int a = 0; a < nAxes; ++a) {
    const int reg = markerRegion(data.axes.axes[a].marker);
    HammersteinModel model = regionModel[reg];
    std::string source = regionSource[reg];
    if (normalise) {
      model = rescaledModel(std::move(model), out.amplitudeScale[a]);
      source += "/scaled";
    } else if (out.trainTransitions[a] >= options.minAxisTransitions) {
      if (auto m = identifyHammerstein(perAxis[a], io)) {
        model = m->model;
        source = "axis";
      }
    }
    out.models.push_back(std::move(model));
    out.source.push_back(std::move(source));
  }
  return out;
}

VariabilityData measureVariability(const MotionData& data, const AxisModels& models,
                                   const TrainOptions& options) {
  VariabilityData v;
  for (const Transition& t : data.transitions) {
    StepRecord r = toStepRecord(t, options.restStart);
    if (options.smoothBeforeInversion) r.y = smoothSignal(r.y);
    // The model as it is for this recording's person (their own amplitude scale).
    HammersteinModel model = models.models[t.axis];
    if (!models.recordingScale.empty())
      model = rescaledModel(std::move(model), models.recordingScale[t.recording][t.axis] /
                                                  models.amplitudeScale[t.axis]);
    const CommandPerturbation p =
        recoverCommandPerturbation(model, r, options.minCommandFraction);
    v.amplitude.push_back(std::abs(t.amplitude()));
    v.stdDelta.push_back(p.stdDelta);
    v.normalized.push_back(p.normalized);
    v.axis.push_back(t.axis);
  }
  return v;
}

core::Result<DynamicsParams> trainDynamics(std::span<const LandmarkTrack> tracks,
                                           const TrainOptions& options) {
  auto data = prepareMotionData(tracks, options);
  if (!data) return std::unexpected(data.error());
  auto models = fitAxisModels(*data, options, /*linear=*/false);
  if (!models) return std::unexpected(models.error());
  const VariabilityData var = measureVariability(*data, *models, options);

  DynamicsParams p;
  p.rateHz = data->recordings.front().rateHz;
  p.noiseFit = fitNoiseVsAmplitude(var.amplitude, var.stdDelta);

  // Noise clusters from the synchrony of the markers' primary-axis velocities.
  std::vector<Eigen::MatrixXd> primary;
  for (const Eigen::MatrixXd& sig : data->axisSignals) {
    Eigen::MatrixXd m(sig.rows(), kMarkers);
    for (int k = 0; k < kMarkers; ++k) m.col(k) = sig.col(data->axes.first[k]);
    primary.push_back(std::move(m));
  }
  const SpectralResult clusters = spectralCluster(synchronyAffinity(primary), options.clustering);

  // One AR process per cluster from the normalised perturbations of its markers' transitions.
  auto fit = [&](const std::vector<std::vector<double>>& segs) {
    return options.burg ? fitBurg(segs, options.arOrder) : fitYuleWalker(segs, options.arOrder);
  };
  std::vector<std::vector<double>> allSegs;
  std::vector<std::vector<std::vector<double>>> clusterSegs(clusters.k);
  for (size_t i = 0; i < var.normalized.size(); ++i) {
    if (static_cast<int>(var.normalized[i].size()) <= options.arOrder) continue;
    allSegs.push_back(var.normalized[i]);
    clusterSegs[clusters.labels[data->axes.axes[var.axis[i]].marker]].push_back(var.normalized[i]);
  }
  const ArProcess globalAr = fit(allSegs);
  nlohmann::json clusterReport = nlohmann::json::array();
  p.clusters.resize(clusters.k);
  for (int c = 0; c < clusters.k; ++c) {
    size_t samples = 0;
    for (const auto& s : clusterSegs[c]) samples += s.size();
    const bool own = samples >= 40;
    ArProcess ar = own ? fit(clusterSegs[c]) : globalAr;
    const double measuredStd = ar.stationaryStd();
    bool capped = false;
    if (!ar.isStationary()) {
      ar = {std::vector<double>(options.arOrder, 0.0), options.maxNoiseStd};
      capped = true;
    } else if (measuredStd > options.maxNoiseStd) {
      ar.sigmaW *= options.maxNoiseStd / measuredStd;
      capped = true;
    }
    p.clusters[c].ar = ar;
    for (int m = 0; m < kMarkers; ++m)
      if (clusters.labels[m] == c) p.clusters[c].markers.push_back(m);
    clusterReport.push_back({{"markers", p.clusters[c].markers},
                             {"noise_samples", samples},
                             {"ar_source", own ? "cluster" : "global"},
                             {"measured_std", measuredStd},
                             {"capped_to_max_noise_std", capped}});
  }

  for (int a = 0; a < data->axes.size(); ++a) {
    AxisDynamics ad;
    ad.marker = data->axes.axes[a].marker;
    ad.direction = data->axes.axes[a].direction;
    ad.model = models->models[a];
    ad.source = models->source[a];
    ad.trainTransitions = models->trainTransitions[a];
    ad.cluster = clusters.labels[ad.marker];
    ad.medianDurationS = models->medianDurationS[a];
    ad.amplitudeScale = models->amplitudeScale[a];
    p.axes.push_back(std::move(ad));
  }
  for (auto& q : p.neutral) q.setZero();
  for (const FaceSignals& r : data->recordings)
    for (int m = 0; m < kMarkers; ++m) p.neutral[m] += r.neutral[m] / data->recordings.size();

  // Report: what was found and chosen.
  nlohmann::json recs = nlohmann::json::array();
  for (size_t r = 0; r < data->recordings.size(); ++r) {
    size_t valid = 0;
    for (uint8_t v : data->recordings[r].valid) valid += v;
    recs.push_back({{"name", data->recordings[r].name},
                    {"frames", tracks[r].size()},
                    {"tracked_frames", tracks[r].okCount()},
                    {"samples", data->recordings[r].size()},
                    {"valid_samples", valid},
                    {"transitions", countsJson(data->counts[r])}});
  }
  std::vector<int> two;
  for (int m = 0; m < kMarkers; ++m)
    if (data->axes.count[m] == 2) two.push_back(m);
  std::map<std::string, int> sources;
  for (const std::string& s : models->source) ++sources[s];
  p.training = {{"recordings", recs},
                {"transitions", data->transitions.size()},
                {"axes", data->axes.size()},
                {"markers_with_two_axes", two},
                {"model_sources", sources},
                {"pooling", poolingName(options.pooling)},
                {"person_scales", options.personScales &&
                                      options.pooling != ModelPooling::kAxis},
                {"rest_start", options.restStart},
                {"orders", {{"p", options.identify.p}, {"q", options.identify.q}}},
                {"n_scale_factors", options.identify.scaleFactors},
                {"refined_on_simulation_error", options.identify.refine},
                {"clustering",
                 {{"k", clusters.k},
                  {"k_from", options.clustering.kFixed > 0 ? "fixed" : "eigengap"},
                  {"eigenvalues", clusters.eigenvalues},
                  {"eigengap", clusters.eigengap},
                  {"clusters", clusterReport}}},
                {"ar",
                 {{"order", options.arOrder},
                  {"method", options.burg ? "burg" : "yule-walker"},
                  {"global_phi", globalAr.phi},
                  {"global_sigma_w", globalAr.sigmaW},
                  {"global_std", globalAr.stationaryStd()}}}};
  return p;
}

}  // namespace mimic::avatar
