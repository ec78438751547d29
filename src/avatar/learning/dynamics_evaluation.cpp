#include "avatar/learning/dynamics_evaluation.h"

#include <algorithm>
#include <cmath>

#include "avatar/learning/person_adaptation.h"

namespace mimic::avatar {

namespace {

struct Fold {
  std::string name;
  std::vector<LandmarkTrack> train, test;
};

// Amplitude bins, relative to the axis's training amplitude scale (median |amplitude|).
constexpr double kBinEdges[] = {0.5, 1.0, 2.0};
constexpr int kBins = 4;
constexpr const char* kBinNames[kBins] = {"<0.5x", "0.5-1x", "1-2x", ">=2x"};

int amplitudeBin(double relative) {
  int b = 0;
  while (b < kBins - 1 && relative >= kBinEdges[b]) ++b;
  return b;
}

// Squared per-transition errors of one method, overall and per amplitude bin.
struct Errors {
  std::vector<double> sq, per, sqSmooth;
  std::vector<double> binSq[kBins], binSqSmooth[kBins];
  void add(double raw, double smooth, int bin) {
    sq.push_back(raw * raw);
    per.push_back(raw);
    sqSmooth.push_back(smooth * smooth);
    binSq[bin].push_back(raw * raw);
    binSqSmooth[bin].push_back(smooth * smooth);
  }
};

double rootMean(const std::vector<double>& sq) {
  if (sq.empty()) return NAN;
  double m = 0;
  for (double v : sq) m += v;
  return std::sqrt(m / sq.size());
}

}  // namespace

double transitionError(const StepRecord& r, std::span<const double> pred,
                       std::span<const double> reference) {
  double sum = 0;
  int n = 0;
  for (size_t k = r.history; k < reference.size(); ++k, ++n) {
    const double d = (pred[k] - reference[k]) / r.amplitude;
    sum += std::isfinite(d) ? d * d : 1e6;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

std::vector<double> interpolatedPrediction(const StepRecord& r, double start, double target,
                                           int duration, bool smooth) {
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

OracleSmoothstep oracleSmoothstep(const StepRecord& r, double start, double target,
                                  std::span<const double> smoothed) {
  OracleSmoothstep best{0, INFINITY, INFINITY};
  for (int d = 1; d <= 60; ++d) {
    const std::vector<double> p = interpolatedPrediction(r, start, target, d, true);
    const double e = transitionError(r, p, r.y);
    if (e < best.error) best = {d, e, transitionError(r, p, smoothed)};
  }
  return best;
}

double jitterFloorError(const StepRecord& r) {
  return transitionError(r, smoothSignal(r.y), r.y);
}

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

  Errors err[kEvalMethodCount], floor, oracle;
  std::vector<EvalCase> cases;
  nlohmann::json foldReports = nlohmann::json::array();
  int wins = 0, total = 0;
  std::vector<double> allAmp, allDur;
  int binWins[kBins] = {}, binTotal[kBins] = {};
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
    double foldSq[kEvalMethodCount] = {}, foldFloorSq = 0;
    Errors foldErr[4];
    for (const Transition& t : train->transitions) {
      allAmp.push_back(std::abs(t.amplitude()));
      allDur.push_back(t.durationSamples() / rate);
    }
    // Per test transition: the amplitude scales of its person, from data not tested on (see
    // EvalOptions::adaptToPerson). Recording split: a transition starting in the first half of
    // its recording gets the scales of the transitions lying wholly in the second half (and, if
    // its own window runs past the middle, starting after that window); one starting in the
    // second half gets those of the transitions lying wholly in the first half. Time split: the
    // training part of the same recording, for every test transition.
    const size_t nRec = test->recordings.size();
    auto middle = [&](const Transition& t) {
      return static_cast<int>(test->recordings[t.recording].size()) / 2;
    };
    auto windowEnd = [](const Transition& t) { return t.begin + static_cast<int>(t.y.size()); };
    std::vector<std::vector<Transition>> firstPart(nRec), secondPart(nRec);
    std::vector<PersonScales> forFirst(nRec), forSecond(nRec);  // scales the halves' tests use
    auto scalesOf = [&](std::span<const Transition> ts) {
      return personAmplitudeScales(ts, hamm->amplitudeScale, o.train.minScaleTransitions);
    };
    nlohmann::json adaptationReport = nlohmann::json::array();
    if (o.adaptToPerson) {
      if (split == "time") {
        for (const Transition& t : train->transitions) firstPart[t.recording].push_back(t);
      } else {
        for (const Transition& t : test->transitions) {
          if (windowEnd(t) <= middle(t)) firstPart[t.recording].push_back(t);
          if (t.begin >= middle(t)) secondPart[t.recording].push_back(t);
        }
      }
      for (size_t r = 0; r < nRec; ++r) {
        if (split == "time") {
          forFirst[r] = forSecond[r] = scalesOf(firstPart[r]);
          adaptationReport.push_back({{"recording", test->recordings[r].name},
                                      {"from_transitions", forFirst[r].transitions},
                                      {"amplitude_factor", forFirst[r].factor}});
        } else {
          forFirst[r] = scalesOf(secondPart[r]);
          forSecond[r] = scalesOf(firstPart[r]);
          adaptationReport.push_back(
              {{"recording", test->recordings[r].name},
               {"first_half_tests", {{"from_transitions", forFirst[r].transitions},
                                     {"amplitude_factor", forFirst[r].factor}}},
               {"second_half_tests", {{"from_transitions", forSecond[r].transitions},
                                      {"amplitude_factor", forSecond[r].factor}}}});
        }
      }
    }
    // The person's scale of t's axis.
    auto personScaleOf = [&](const Transition& t) {
      const int r = t.recording;
      if (split == "time" || t.begin >= middle(t)) return forSecond[r].scale[t.axis];
      if (windowEnd(t) <= middle(t)) return forFirst[r].scale[t.axis];
      std::vector<Transition> later;  // across the middle: only what starts after its window
      for (const Transition& x : secondPart[r])
        if (x.begin >= windowEnd(t)) later.push_back(x);
      return scalesOf(later).scale[t.axis];
    };
    for (const Transition& t : test->transitions) {
      EvalCase c;
      c.recording = test->recordings[t.recording].name;
      c.axis = t.axis;
      c.marker = train->axes.axes[t.axis].marker;
      c.record = toStepRecord(t);
      const StepRecord& r = c.record;
      // Every method starts from the same state: rest at the start value (restStart), or the
      // recorded samples before the switch.
      const StepRecord sim = toStepRecord(t, o.train.restStart);
      HammersteinModel person = hamm->models[t.axis], personLs = hammLs->models[t.axis];
      if (o.adaptToPerson) {
        const double s = personScaleOf(t) / hamm->amplitudeScale[t.axis];
        person = rescaledModel(std::move(person), s);
        personLs = rescaledModel(std::move(personLs), s);
      }
      const HammersteinModel* models[4] = {&person, &arx->models[t.axis], &personLs,
                                           &arxLs->models[t.axis]};
      const int slots[4] = {0, 1, 4, 5};
      for (int i = 0; i < 4; ++i) {
        c.prediction[slots[i]].resize(r.y.size());
        simulateClosedLoop(*models[i], sim.u, sim.y, sim.history, c.prediction[slots[i]]);
      }
      // Training-set median duration of the axis (hamm and arx share it), started at the same
      // switch as the models.
      const int duration =
          std::max(1, static_cast<int>(std::lround(hamm->medianDurationS[t.axis] * rate)));
      c.prediction[2] = interpolatedPrediction(r, t.startValue, t.targetValue, duration, true);
      c.prediction[3] = interpolatedPrediction(r, t.startValue, t.targetValue, duration, false);
      // Zero-phase smoothed recording: the reference without most of the tracker jitter. Its
      // own error against the raw recording estimates the jitter floor no causal predictor can
      // go below.
      const std::vector<double> smooth = smoothSignal(t.y);
      const int bin = amplitudeBin(r.amplitude / hamm->amplitudeScale[t.axis]);
      const double floorErr = jitterFloorError(r);  // r.y is t.y: smooth against the raw
      floor.add(floorErr, 0.0, bin);
      // Oracle: smoothstep with the duration that fits this very test transition best. What
      // is left is not a matter of speed: shape, onset and plateau drift, and jitter.
      const OracleSmoothstep best = oracleSmoothstep(r, t.startValue, t.targetValue, smooth);
      oracle.add(best.error, best.errorVsSmoothed, bin);
      foldFloorSq += floorErr * floorErr;
      for (int m = 0; m < kEvalMethodCount; ++m) {
        c.error[m] = transitionError(r, c.prediction[m], r.y);
        err[m].add(c.error[m], transitionError(r, c.prediction[m], smooth), bin);
        foldSq[m] += c.error[m] * c.error[m];
        if (m < 4) foldErr[m].add(c.error[m], 0.0, bin);
      }
      wins += c.error[0] < c.error[1];
      ++total;
      binWins[bin] += c.error[0] < c.error[1];
      ++binTotal[bin];
      cases.push_back(std::move(c));
    }
    const size_t nTest = test->transitions.size();
    nlohmann::json fr = {{"test", f.name},
                         {"train_recordings", f.train.size()},
                         {"n_train", train->transitions.size()},
                         {"n_test", nTest}};
    auto foldValue = [&](double s) {
      return nTest ? nlohmann::json(std::sqrt(s / nTest)) : nlohmann::json(nullptr);
    };
    for (int m = 0; m < 4; ++m) fr[kEvalMethods[m]] = foldValue(foldSq[m]);
    fr["jitter_floor"] = foldValue(foldFloorSq);
    nlohmann::json foldBins = nlohmann::json::object();
    for (int b = 0; b < kBins; ++b) {
      nlohmann::json e = {{"n_test", foldErr[0].binSq[b].size()}};
      for (int m = 0; m < 4; ++m) e[kEvalMethods[m]] = rootMean(foldErr[m].binSq[b]);
      foldBins[kBinNames[b]] = e;
    }
    fr["rms_error_by_amplitude"] = foldBins;
    if (o.adaptToPerson) fr["person_adaptation"] = adaptationReport;
    foldReports.push_back(fr);
  }

  EvalResult res;
  nlohmann::json& j = res.report;
  j["split"] = splitText;
  j["internal_rate_hz"] = kInternalRateHz;
  j["pooling"] = poolingName(o.train.pooling);
  j["person_adaptation"] =
      !o.adaptToPerson ? "none: every person with the training amplitude scales"
      : split == "time"
          ? "amplitude scales of each test person from the training part of their recording"
          : "amplitude scales of each test person from the other half of their recording "
            "(amplitudes only)";
  j["start"] = o.train.restStart ? "rest at the start value" : "recorded samples before the switch";
  j["error_definition"] =
      "per transition: RMS over the samples after the command switch of (prediction - recorded) "
      "/ |amplitude|, simulated from the start with the recorded target; rms_error = "
      "sqrt(mean over test transitions of the squared per-transition error); "
      "rms_error_vs_smoothed: the same against the zero-phase smoothed recording (Gaussian, "
      "sigma 1 sample); jitter_floor: the smoothed recording's own rms_error";
  auto binsJson = [&](const Errors& e, bool smooth) {
    nlohmann::json b = nlohmann::json::object();
    for (int i = 0; i < kBins; ++i)
      b[kBinNames[i]] = rootMean(smooth ? e.binSqSmooth[i] : e.binSq[i]);
    return b;
  };
  for (int m = 0; m < kEvalMethodCount; ++m) {
    j[kEvalMethods[m]] = {{"rms_error", rootMean(err[m].sq)},
                          {"median_error", medianOf(err[m].per)},
                          {"n_test", err[m].sq.size()},
                          {"rms_error_vs_smoothed", rootMean(err[m].sqSmooth)},
                          {"rms_error_by_amplitude", binsJson(err[m], false)},
                          {"rms_error_vs_smoothed_by_amplitude", binsJson(err[m], true)}};
  }
  j["oracle_smoothstep"] = {
      {"definition", "smoothstep with the duration fitted on each test transition itself"},
      {"rms_error", rootMean(oracle.sq)},
      {"median_error", medianOf(oracle.per)},
      {"rms_error_vs_smoothed", rootMean(oracle.sqSmooth)},
      {"rms_error_by_amplitude", binsJson(oracle, false)}};
  j["jitter_floor"] = {{"rms_error", rootMean(floor.sq)},
                       {"median_error", medianOf(floor.per)},
                       {"rms_error_by_amplitude", binsJson(floor, false)}};
  nlohmann::json bins = nlohmann::json::object();
  for (int i = 0; i < kBins; ++i)
    bins[kBinNames[i]] = {{"n_test", binTotal[i]},
                          {"hammerstein_beats_arx_fraction",
                           binTotal[i] ? static_cast<double>(binWins[i]) / binTotal[i] : 0.0}};
  j["amplitude_bins"] = {
      {"definition", "|amplitude| / the axis's training amplitude scale (median |amplitude|)"},
      {"bins", bins}};
  j["hammerstein_beats_arx_fraction"] = total ? static_cast<double>(wins) / total : 0.0;
  // Paired comparison of the squared per-transition errors, hammerstein minus each other method:
  // mean and its standard error (the transitions of one recording are not independent, so read
  // it as a lower bound on the uncertainty).
  nlohmann::json paired = nlohmann::json::object();
  for (int m = 1; m < 4; ++m) {
    const size_t n = err[0].sq.size();
    double mean = 0, var = 0;
    for (size_t i = 0; i < n; ++i) mean += err[0].sq[i] - err[m].sq[i];
    mean = n ? mean / n : NAN;
    for (size_t i = 0; i < n; ++i) {
      const double d = err[0].sq[i] - err[m].sq[i] - mean;
      var += d * d;
    }
    paired[kEvalMethods[m]] = {{"mean_sq_difference", mean},
                               {"standard_error", n > 1 ? std::sqrt(var / (n - 1) / n) : NAN}};
  }
  j["hammerstein_minus"] = paired;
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
  // Keep the largest test transitions for plots: first the largest of each face region (else
  // the jaw contour's large moves fill the figure), then the largest others, one per axis.
  std::stable_sort(cases.begin(), cases.end(), [](const EvalCase& a, const EvalCase& b) {
    return a.record.amplitude > b.record.amplitude;
  });
  std::vector<int> usedAxes;
  std::vector<bool> taken(cases.size(), false);
  bool regionUsed[5] = {};
  for (int pass = o.distinctRegions ? 0 : 1; pass < 2; ++pass) {
    for (size_t i = 0; i < cases.size(); ++i) {
      if (static_cast<int>(usedAxes.size()) >= o.plotCases) break;
      const EvalCase& c = cases[i];
      const int region = markerRegion(c.marker);
      if (taken[i] || (pass == 0 && regionUsed[region])) continue;
      if (o.distinctAxes && std::find(usedAxes.begin(), usedAxes.end(), c.axis) != usedAxes.end())
        continue;
      regionUsed[region] = true;
      usedAxes.push_back(c.axis);
      taken[i] = true;
    }
  }
  for (size_t i = 0; i < cases.size(); ++i)
    if (taken[i]) res.cases.push_back(std::move(cases[i]));
  return res;
}

}  // namespace mimic::avatar
