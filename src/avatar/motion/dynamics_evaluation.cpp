#include "avatar/motion/dynamics_evaluation.h"

#include <algorithm>
#include <cmath>

namespace mimic::avatar {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double transitionError(const StepRecord& r, const std::vector<double>& pred) {
  double sum = 0;
  int n = 0;
  for (size_t k = r.history; k < r.y.size(); ++k, ++n) {
    const double d = (pred[k] - r.y[k]) / r.amplitude;
    sum += std::isfinite(d) ? d * d : 1e6;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

std::vector<double> interpolate(const StepRecord& r, double start, double target, int duration,
                                bool smooth) {
  std::vector<double> out(r.y.size());
  for (size_t k = 0; k < out.size(); ++k) {
    if (static_cast<int>(k) < r.history) {
      out[k] = r.y[k];
      continue;
    }
    double t = std::clamp((static_cast<double>(k) - r.switchIndex) / duration, 0.0, 1.0);
    if (smooth) t = t * t * (3 - 2 * t);
    out[k] = start + (target - start) * t;
  }
  return out;
}

struct Fold {
  std::string name;
  std::vector<LandmarkTrack> train, test;
};

}  // namespace

std::pair<LandmarkTrack, LandmarkTrack> splitTrack(const LandmarkTrack& t, double testFraction) {
  const size_t cut = static_cast<size_t>(std::llround(t.size() * (1.0 - testFraction)));
  LandmarkTrack a, b;
  a.name = t.name + ":train";
  b.name = t.name + ":test";
  a.timestampsUs.assign(t.timestampsUs.begin(), t.timestampsUs.begin() + cut);
  a.ok.assign(t.ok.begin(), t.ok.begin() + cut);
  a.landmarksPx.assign(t.landmarksPx.begin(), t.landmarksPx.begin() + cut);
  b.timestampsUs.assign(t.timestampsUs.begin() + cut, t.timestampsUs.end());
  b.ok.assign(t.ok.begin() + cut, t.ok.end());
  b.landmarksPx.assign(t.landmarksPx.begin() + cut, t.landmarksPx.end());
  return {std::move(a), std::move(b)};
}

core::Result<EvalResult> evaluateDynamics(std::span<const LandmarkTrack> tracks,
                                          const EvalOptions& o) {
  if (tracks.empty()) return core::fail("eval-dynamics: no recordings");
  std::string split = o.split;
  if (split == "auto") split = tracks.size() >= 2 ? "recording" : "time";
  std::vector<Fold> folds;
  std::string splitText;
  if (split == "recording") {
    if (tracks.size() < 2)
      return core::fail("eval-dynamics: the recording split needs at least two recordings");
    splitText =
        "leave-one-recording-out: each recording is tested with models trained on the others";
    for (size_t i = 0; i < tracks.size(); ++i) {
      Fold f;
      f.name = tracks[i].name;
      for (size_t j = 0; j < tracks.size(); ++j) (j == i ? f.test : f.train).push_back(tracks[j]);
      folds.push_back(std::move(f));
    }
  } else if (split == "time") {
    if (!(o.testFraction > 0 && o.testFraction < 1))
      return core::fail("eval-dynamics: test fraction must be in (0, 1)");
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "time: train on the first %.0f%% of every recording, test on the last %.0f%%",
                  100 * (1 - o.testFraction), 100 * o.testFraction);
    splitText = buf;
    Fold f;
    f.name = "time";
    for (const LandmarkTrack& t : tracks) {
      auto [a, b] = splitTrack(t, o.testFraction);
      f.train.push_back(std::move(a));
      f.test.push_back(std::move(b));
    }
    folds.push_back(std::move(f));
  } else {
    return core::fail("eval-dynamics: unknown split \"" + o.split +
                      "\" (expected recording, time or auto)");
  }

  std::vector<double> sq[kEvalMethodCount], per[kEvalMethodCount];
  std::vector<EvalCase> cases;
  nlohmann::json foldReports = nlohmann::json::array();
  int wins = 0, total = 0;
  std::vector<double> allAmp, allDur;
  for (const Fold& f : folds) {
    auto train = prepareMotionData(f.train, o.train);
    if (!train) return std::unexpected(train.error());
    TrainOptions noRefine = o.train;
    noRefine.identify.refine = false;
    auto hamm = fitAxisModels(*train, o.train, false);
    auto arx = fitAxisModels(*train, o.train, true);
    auto hammLs = fitAxisModels(*train, noRefine, false);
    auto arxLs = fitAxisModels(*train, noRefine, true);
    for (auto* r : {&hamm, &arx, &hammLs, &arxLs})
      if (!*r) return core::fail("eval-dynamics: fold " + f.name + ": " + r->error().message);
    auto test = prepareMotionData(f.test, o.train, &train->axes);
    if (!test) return std::unexpected(test.error());
    const double rate = train->recordings.front().rateHz;
    double foldSq[kEvalMethodCount] = {};
    for (const Transition& t : train->transitions) {
      allAmp.push_back(std::abs(t.amplitude()));
      allDur.push_back(t.durationSamples() / rate);
    }
    for (const Transition& t : test->transitions) {
      EvalCase c;
      c.recording = test->recordings[t.recording].name;
      c.axis = t.axis;
      c.marker = train->axes.axes[t.axis].marker;
      c.record = toStepRecord(t);
      const StepRecord& r = c.record;
      const HammersteinModel* models[4] = {&hamm->models[t.axis], &arx->models[t.axis],
                                           &hammLs->models[t.axis], &arxLs->models[t.axis]};
      const int slots[4] = {0, 1, 4, 5};
      for (int i = 0; i < 4; ++i) {
        c.prediction[slots[i]].resize(r.y.size());
        simulateClosedLoop(*models[i], r.u, r.y, r.history, c.prediction[slots[i]]);
      }
      const int duration =
          std::max(1, static_cast<int>(std::lround(hamm->medianDurationS[t.axis] * rate)));
      c.prediction[2] = interpolate(r, t.startValue, t.targetValue, duration, true);
      c.prediction[3] = interpolate(r, t.startValue, t.targetValue, duration, false);
      for (int m = 0; m < kEvalMethodCount; ++m) {
        c.error[m] = transitionError(r, c.prediction[m]);
        sq[m].push_back(c.error[m] * c.error[m]);
        per[m].push_back(c.error[m]);
        foldSq[m] += c.error[m] * c.error[m];
      }
      wins += c.error[0] < c.error[1];
      ++total;
      cases.push_back(std::move(c));
    }
    nlohmann::json fr = {{"test", f.name},
                         {"train_recordings", f.train.size()},
                         {"n_train", train->transitions.size()},
                         {"n_test", test->transitions.size()}};
    for (int m = 0; m < 4; ++m)
      fr[kEvalMethods[m]] = test->transitions.empty()
                                ? nlohmann::json(nullptr)
                                : nlohmann::json(std::sqrt(foldSq[m] / test->transitions.size()));
    foldReports.push_back(fr);
  }

  EvalResult res;
  nlohmann::json& j = res.report;
  j["split"] = splitText;
  j["internal_rate_hz"] = kInternalRateHz;
  j["error_definition"] =
      "per transition: RMS over the samples after the command switch of (prediction - recorded) "
      "/ |amplitude|, simulated from the recorded start with the recorded target; rms_error = "
      "sqrt(mean over test transitions of the squared per-transition error)";
  for (int m = 0; m < kEvalMethodCount; ++m) {
    double mean = 0;
    for (double v : sq[m]) mean += v;
    j[kEvalMethods[m]] = {{"rms_error", sq[m].empty() ? NAN : std::sqrt(mean / sq[m].size())},
                          {"median_error", median(per[m])},
                          {"n_test", sq[m].size()}};
  }
  j["hammerstein_beats_arx_fraction"] = total ? static_cast<double>(wins) / total : 0.0;
  j["folds"] = foldReports;
  // Amplitude-dependent durations in the training transitions (what a linear model cannot do).
  double r = NAN;
  if (allAmp.size() > 2) {
    double ma = 0, md = 0, saa = 0, sdd = 0, sad = 0;
    for (size_t i = 0; i < allAmp.size(); ++i) {
      ma += allAmp[i];
      md += allDur[i];
    }
    ma /= allAmp.size();
    md /= allDur.size();
    for (size_t i = 0; i < allAmp.size(); ++i) {
      saa += (allAmp[i] - ma) * (allAmp[i] - ma);
      sdd += (allDur[i] - md) * (allDur[i] - md);
      sad += (allAmp[i] - ma) * (allDur[i] - md);
    }
    if (saa > 0 && sdd > 0) r = sad / std::sqrt(saa * sdd);
  }
  j["data_duration_vs_amplitude_correlation"] = r;
  // Keep the largest test transitions, one per axis, for plots.
  std::stable_sort(cases.begin(), cases.end(), [](const EvalCase& a, const EvalCase& b) {
    return a.record.amplitude > b.record.amplitude;
  });
  std::vector<int> usedAxes;
  for (EvalCase& c : cases) {
    if (static_cast<int>(res.cases.size()) >= o.plotCases) break;
    if (o.distinctAxes && std::find(usedAxes.begin(), usedAxes.end(), c.axis) != usedAxes.end())
      continue;
    usedAxes.push_back(c.axis);
    res.cases.push_back(std::move(c));
  }
  return res;
}

}  // namespace mimic::avatar
