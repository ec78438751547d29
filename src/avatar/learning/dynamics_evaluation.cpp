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

// evaluateDynamics in five steps: 1. the folds of the split; 2. per fold, the models trained on
// its training part and the person scales its tests are adapted to; 3. per test transition,
// every method's prediction and error; 4. the report; 5. the transitions kept for plots.

// Step 1: the folds of the chosen split.
struct Folds {
  std::string split;  // "recording" or "time" ("auto" resolved)
  std::string text;   // the report's "split"
  std::vector<Fold> folds;
};

core::Result<Folds> makeFolds(std::span<const LandmarkTrack> tracks, const EvalOptions& o) {
  Folds out;
  out.split = o.split;
  if (out.split == "auto") out.split = tracks.size() >= 2 ? "recording" : "time";
  if (out.split == "recording") {
    if (tracks.size() < 2)
      return core::fail("eval-dynamics: the recording split needs at least two recordings");
    out.text =
        "leave-one-recording-out: each recording is tested with models trained on the others";
    for (size_t i = 0; i < tracks.size(); ++i) {
      Fold f;
      f.name = tracks[i].name;
      for (size_t j = 0; j < tracks.size(); ++j) (j == i ? f.test : f.train).push_back(tracks[j]);
      out.folds.push_back(std::move(f));
    }
  } else if (out.split == "time") {
    if (!(o.testFraction > 0 && o.testFraction < 1))
      return core::fail("eval-dynamics: test fraction must be in (0, 1)");
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "time: train on the first %.0f%% of every recording, test on the last %.0f%%",
                  100 * (1 - o.testFraction), 100 * o.testFraction);
    out.text = buf;
    Fold f;
    f.name = "time";
    for (const LandmarkTrack& t : tracks) {
      auto [a, b] = splitTrack(t, o.testFraction);
      f.train.push_back(std::move(a));
      f.test.push_back(std::move(b));
    }
    out.folds.push_back(std::move(f));
  } else {
    return core::fail("eval-dynamics: unknown split \"" + o.split +
                      "\" (expected recording, time or auto)");
  }
  return out;
}

// What the folds add up to: filled by steps 2 and 3, read by steps 4 and 5.
struct Totals {
  Errors err[kEvalMethodCount], floor, oracle;
  std::vector<EvalCase> cases;
  nlohmann::json foldReports = nlohmann::json::array();
  int wins = 0, total = 0;  // hammerstein beats arx
  std::vector<double> allAmp, allDur;  // of the training transitions
  int binWins[kBins] = {}, binTotal[kBins] = {};
};

// One fold's share of the totals, for its report.
struct FoldTotals {
  double sq[kEvalMethodCount] = {};
  double floorSq = 0;
  Errors err[4];
};

// Step 2: what one fold trains on its training part.
struct FoldModels {
  MotionData train, test;
  AxisModels hamm, arx, hammLs, arxLs;  // refined, and without the refinement (_ls)
};

core::Result<FoldModels> trainFold(const Fold& f, const EvalOptions& o) {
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
  return FoldModels{std::move(*train), std::move(*test), std::move(*hamm), std::move(*arx),
                    std::move(*hammLs), std::move(*arxLs)};
}

// Step 2, continued: per test transition, the amplitude scales of its person, from data not
// tested on (see EvalOptions::adaptToPerson). Recording split: a transition starting in the
// first half of its recording gets the scales of the transitions lying wholly in the second half
// (and, if its own window runs past the middle, starting after that window); one starting in the
// second half gets those of the transitions lying wholly in the first half. Time split: the
// training part of the same recording, for every test transition.
class TestPersonScales {
 public:
  TestPersonScales(const FoldModels& m, const EvalOptions& o, bool timeSplit)
      : test_(m.test),
        reference_(m.hamm.amplitudeScale),
        minTransitions_(o.train.minScaleTransitions),
        timeSplit_(timeSplit) {
    const size_t nRec = test_.recordings.size();
    firstPart_.resize(nRec);
    secondPart_.resize(nRec);
    forFirst_.resize(nRec);  // scales the halves' tests use
    forSecond_.resize(nRec);
    if (!o.adaptToPerson) return;
    if (timeSplit_) {
      for (const Transition& t : m.train.transitions) firstPart_[t.recording].push_back(t);
    } else {
      for (const Transition& t : test_.transitions) {
        if (windowEnd(t) <= middle(t)) firstPart_[t.recording].push_back(t);
        if (t.begin >= middle(t)) secondPart_[t.recording].push_back(t);
      }
    }
    for (size_t r = 0; r < nRec; ++r) {
      if (timeSplit_) {
        forFirst_[r] = forSecond_[r] = scalesOf(firstPart_[r]);
        report_.push_back({{"recording", test_.recordings[r].name},
                           {"from_transitions", forFirst_[r].transitions},
                           {"amplitude_factor", forFirst_[r].factor}});
      } else {
        forFirst_[r] = scalesOf(secondPart_[r]);
        forSecond_[r] = scalesOf(firstPart_[r]);
        report_.push_back(
            {{"recording", test_.recordings[r].name},
             {"first_half_tests", {{"from_transitions", forFirst_[r].transitions},
                                   {"amplitude_factor", forFirst_[r].factor}}},
             {"second_half_tests", {{"from_transitions", forSecond_[r].transitions},
                                    {"amplitude_factor", forSecond_[r].factor}}}});
      }
    }
  }

  // The person's scale of t's axis.
  double scaleOf(const Transition& t) const {
    const int r = t.recording;
    if (timeSplit_ || t.begin >= middle(t)) return forSecond_[r].scale[t.axis];
    if (windowEnd(t) <= middle(t)) return forFirst_[r].scale[t.axis];
    std::vector<Transition> later;  // across the middle: only what starts after its window
    for (const Transition& x : secondPart_[r])
      if (x.begin >= windowEnd(t)) later.push_back(x);
    return scalesOf(later).scale[t.axis];
  }

  // folds[].person_adaptation.
  const nlohmann::json& report() const { return report_; }

 private:
  int middle(const Transition& t) const {
    return static_cast<int>(test_.recordings[t.recording].size()) / 2;
  }
  static int windowEnd(const Transition& t) { return t.begin + static_cast<int>(t.y.size()); }
  PersonScales scalesOf(std::span<const Transition> ts) const {
    return personAmplitudeScales(ts, reference_, minTransitions_);
  }

  const MotionData& test_;
  std::span<const double> reference_;
  int minTransitions_;
  bool timeSplit_;
  std::vector<std::vector<Transition>> firstPart_, secondPart_;
  std::vector<PersonScales> forFirst_, forSecond_;
  nlohmann::json report_ = nlohmann::json::array();
};

// Step 3: one test transition, every method's prediction and error, added to the totals.
void evaluateTransition(const Transition& t, const FoldModels& m, const TestPersonScales& scales,
                        const EvalOptions& o, double rate, Totals& totals, FoldTotals& fold) {
  EvalCase c;
  c.recording = m.test.recordings[t.recording].name;
  c.axis = t.axis;
  c.marker = m.train.axes.axes[t.axis].marker;
  c.record = toStepRecord(t);
  const StepRecord& r = c.record;
  // Every method starts from the same state: rest at the start value (restStart), or the
  // recorded samples before the switch.
  const StepRecord sim = toStepRecord(t, o.train.restStart);
  HammersteinModel person = m.hamm.models[t.axis], personLs = m.hammLs.models[t.axis];
  if (o.adaptToPerson) {
    const double s = scales.scaleOf(t) / m.hamm.amplitudeScale[t.axis];
    person = rescaledModel(std::move(person), s);
    personLs = rescaledModel(std::move(personLs), s);
  }
  const HammersteinModel* models[4] = {&person, &m.arx.models[t.axis], &personLs,
                                       &m.arxLs.models[t.axis]};
  const int slots[4] = {0, 1, 4, 5};
  for (int i = 0; i < 4; ++i) {
    c.prediction[slots[i]].resize(r.y.size());
    simulateClosedLoop(*models[i], sim.u, sim.y, sim.history, c.prediction[slots[i]]);
  }
  // Training-set median duration of the axis (hamm and arx share it), started at the same
  // switch as the models.
  const int duration =
      std::max(1, static_cast<int>(std::lround(m.hamm.medianDurationS[t.axis] * rate)));
  c.prediction[2] = interpolatedPrediction(r, t.startValue, t.targetValue, duration, true);
  c.prediction[3] = interpolatedPrediction(r, t.startValue, t.targetValue, duration, false);
  // Zero-phase smoothed recording: the reference without most of the tracker jitter. Its
  // own error against the raw recording estimates the jitter floor no causal predictor can
  // go below.
  const std::vector<double> smooth = smoothSignal(t.y);
  const int bin = amplitudeBin(r.amplitude / m.hamm.amplitudeScale[t.axis]);
  const double floorErr = jitterFloorError(r);  // r.y is t.y: smooth against the raw
  totals.floor.add(floorErr, 0.0, bin);
  // Oracle: smoothstep with the duration that fits this very test transition best. What
  // is left is not a matter of speed: shape, onset and plateau drift, and jitter.
  const OracleSmoothstep best = oracleSmoothstep(r, t.startValue, t.targetValue, smooth);
  totals.oracle.add(best.error, best.errorVsSmoothed, bin);
  fold.floorSq += floorErr * floorErr;
  for (int k = 0; k < kEvalMethodCount; ++k) {
    c.error[k] = transitionError(r, c.prediction[k], r.y);
    totals.err[k].add(c.error[k], transitionError(r, c.prediction[k], smooth), bin);
    fold.sq[k] += c.error[k] * c.error[k];
    if (k < 4) fold.err[k].add(c.error[k], 0.0, bin);
  }
  totals.wins += c.error[0] < c.error[1];
  ++totals.total;
  totals.binWins[bin] += c.error[0] < c.error[1];
  ++totals.binTotal[bin];
  totals.cases.push_back(std::move(c));
}

// Steps 2 and 3 for one fold, and its entry of the report's "folds".
core::Result<void> evaluateFold(const Fold& f, bool timeSplit, const EvalOptions& o,
                                Totals& totals) {
  auto m = trainFold(f, o);
  if (!m) return std::unexpected(m.error());
  const double rate = m->train.recordings.front().rateHz;
  for (const Transition& t : m->train.transitions) {
    totals.allAmp.push_back(std::abs(t.amplitude()));
    totals.allDur.push_back(t.durationSamples() / rate);
  }
  const TestPersonScales scales(*m, o, timeSplit);
  FoldTotals fold;
  for (const Transition& t : m->test.transitions)
    evaluateTransition(t, *m, scales, o, rate, totals, fold);
  const size_t nTest = m->test.transitions.size();
  nlohmann::json fr = {{"test", f.name},
                       {"train_recordings", f.train.size()},
                       {"n_train", m->train.transitions.size()},
                       {"n_test", nTest}};
  auto foldValue = [&](double s) {
    return nTest ? nlohmann::json(std::sqrt(s / nTest)) : nlohmann::json(nullptr);
  };
  for (int k = 0; k < 4; ++k) fr[kEvalMethods[k]] = foldValue(fold.sq[k]);
  fr["jitter_floor"] = foldValue(fold.floorSq);
  nlohmann::json foldBins = nlohmann::json::object();
  for (int b = 0; b < kBins; ++b) {
    nlohmann::json e = {{"n_test", fold.err[0].binSq[b].size()}};
    for (int k = 0; k < 4; ++k) e[kEvalMethods[k]] = rootMean(fold.err[k].binSq[b]);
    foldBins[kBinNames[b]] = e;
  }
  fr["rms_error_by_amplitude"] = foldBins;
  if (o.adaptToPerson) fr["person_adaptation"] = scales.report();
  totals.foldReports.push_back(fr);
  return {};
}

// Step 4, in part: amplitude-dependent durations in the training transitions (what a linear
// model cannot do), as the Pearson correlation of |amplitude| and duration; NaN when undefined.
double durationAmplitudeCorrelation(const std::vector<double>& allAmp,
                                    const std::vector<double>& allDur) {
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
  return r;
}

// Step 4: the report (EvalResult::report).
nlohmann::json evaluationReport(const Totals& t, const Folds& folds, const EvalOptions& o) {
  nlohmann::json j;
  j["split"] = folds.text;
  j["internal_rate_hz"] = kInternalRateHz;
  j["pooling"] = poolingName(o.train.pooling);
  j["person_adaptation"] =
      !o.adaptToPerson ? "none: every person with the training amplitude scales"
      : folds.split == "time"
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
    j[kEvalMethods[m]] = {{"rms_error", rootMean(t.err[m].sq)},
                          {"median_error", medianOf(t.err[m].per)},
                          {"n_test", t.err[m].sq.size()},
                          {"rms_error_vs_smoothed", rootMean(t.err[m].sqSmooth)},
                          {"rms_error_by_amplitude", binsJson(t.err[m], false)},
                          {"rms_error_vs_smoothed_by_amplitude", binsJson(t.err[m], true)}};
  }
  j["oracle_smoothstep"] = {
      {"definition", "smoothstep with the duration fitted on each test transition itself"},
      {"rms_error", rootMean(t.oracle.sq)},
      {"median_error", medianOf(t.oracle.per)},
      {"rms_error_vs_smoothed", rootMean(t.oracle.sqSmooth)},
      {"rms_error_by_amplitude", binsJson(t.oracle, false)}};
  j["jitter_floor"] = {{"rms_error", rootMean(t.floor.sq)},
                       {"median_error", medianOf(t.floor.per)},
                       {"rms_error_by_amplitude", binsJson(t.floor, false)}};
  nlohmann::json bins = nlohmann::json::object();
  for (int i = 0; i < kBins; ++i)
    bins[kBinNames[i]] = {{"n_test", t.binTotal[i]},
                          {"hammerstein_beats_arx_fraction",
                           t.binTotal[i] ? static_cast<double>(t.binWins[i]) / t.binTotal[i]
                                         : 0.0}};
  j["amplitude_bins"] = {
      {"definition", "|amplitude| / the axis's training amplitude scale (median |amplitude|)"},
      {"bins", bins}};
  j["hammerstein_beats_arx_fraction"] = t.total ? static_cast<double>(t.wins) / t.total : 0.0;
  // Paired comparison of the squared per-transition errors, hammerstein minus each other method:
  // mean and its standard error (the transitions of one recording are not independent, so read
  // it as a lower bound on the uncertainty).
  nlohmann::json paired = nlohmann::json::object();
  for (int m = 1; m < 4; ++m) {
    const size_t n = t.err[0].sq.size();
    double mean = 0, var = 0;
    for (size_t i = 0; i < n; ++i) mean += t.err[0].sq[i] - t.err[m].sq[i];
    mean = n ? mean / n : NAN;
    for (size_t i = 0; i < n; ++i) {
      const double d = t.err[0].sq[i] - t.err[m].sq[i] - mean;
      var += d * d;
    }
    paired[kEvalMethods[m]] = {{"mean_sq_difference", mean},
                               {"standard_error", n > 1 ? std::sqrt(var / (n - 1) / n) : NAN}};
  }
  j["hammerstein_minus"] = paired;
  j["folds"] = t.foldReports;
  j["data_duration_vs_amplitude_correlation"] = durationAmplitudeCorrelation(t.allAmp, t.allDur);
  return j;
}

// Step 5: keep the largest test transitions for plots: first the largest of each face region
// (else the jaw contour's large moves fill the figure), then the largest others, one per axis.
std::vector<EvalCase> plotCases(std::vector<EvalCase> cases, const EvalOptions& o) {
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
  std::vector<EvalCase> kept;
  for (size_t i = 0; i < cases.size(); ++i)
    if (taken[i]) kept.push_back(std::move(cases[i]));
  return kept;
}

}  // namespace

core::Result<EvalResult> evaluateDynamics(std::span<const LandmarkTrack> tracks,
                                          const EvalOptions& o) {
  if (tracks.empty()) return core::fail("eval-dynamics: no recordings");
  auto folds = makeFolds(tracks, o);  // step 1
  if (!folds) return std::unexpected(folds.error());
  Totals totals;
  for (const Fold& f : folds->folds)  // steps 2 and 3
    if (auto done = evaluateFold(f, folds->split == "time", o, totals); !done)
      return std::unexpected(done.error());
  EvalResult res;
  res.report = evaluationReport(totals, *folds, o);             // step 4
  res.cases = plotCases(std::move(totals.cases), o);            // step 5
  return res;
}

}  // namespace mimic::avatar
