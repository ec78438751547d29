#include "avatar/learning/person_adaptation.h"

#include <algorithm>
#include <cmath>

namespace mimic::avatar {

PersonScales personAmplitudeScales(std::span<const Transition> transitions,
                                   std::span<const double> referenceScale, int minAxisTransitions) {
  const size_t nAxes = referenceScale.size();
  PersonScales p;
  p.count.assign(nAxes, 0);
  std::vector<std::vector<double>> amps(nAxes);
  std::vector<double> relative;
  for (const Transition& t : transitions) {
    if (t.axis < 0 || static_cast<size_t>(t.axis) >= nAxes || !(referenceScale[t.axis] > 0))
      continue;
    const double a = std::abs(t.amplitude());
    amps[t.axis].push_back(a);
    relative.push_back(a / referenceScale[t.axis]);
  }
  p.transitions = static_cast<int>(relative.size());
  p.factor = relative.empty() ? 1.0 : medianOf(relative);
  for (size_t a = 0; a < nAxes; ++a) {
    p.count[a] = static_cast<int>(amps[a].size());
    const bool own = p.count[a] > 0 && p.count[a] >= minAxisTransitions;
    p.ownAxes += own;
    p.scale.push_back(own ? medianOf(amps[a]) : p.factor * referenceScale[a]);
  }
  return p;
}

DynamicsParams rescaledDynamics(const DynamicsParams& params, const PersonScales& person) {
  DynamicsParams out = params;
  for (size_t a = 0; a < out.axes.size() && a < person.scale.size(); ++a) {
    AxisDynamics& ad = out.axes[a];
    if (!(ad.amplitudeScale > 0) || !(person.scale[a] > 0) ||
        person.scale[a] == ad.amplitudeScale)
      continue;
    ad.model = rescaledModel(std::move(ad.model), person.scale[a] / ad.amplitudeScale);
    ad.amplitudeScale = person.scale[a];
    ad.source += "/person";
  }
  return out;
}

core::Result<void> checkAmplitudeScales(const DynamicsParams& params) {
  for (size_t a = 0; a < params.axes.size(); ++a)
    if (!(params.axes[a].amplitudeScale > 0))
      return core::fail("axes[" + std::to_string(a) + "] (marker " +
                        std::to_string(params.axes[a].marker) +
                        ") has no amplitude scale (dynamics written before they were stored); "
                        "retrain them with `mimic train-dynamics`");
  return {};
}

core::Result<DynamicsParams> adaptDynamicsToPerson(const DynamicsParams& params,
                                                   const LandmarkTrack& track,
                                                   const TrainOptions& options,
                                                   nlohmann::json* report) {
  if (auto ok = checkAmplitudeScales(params); !ok) return std::unexpected(ok.error());
  std::vector<double> reference;
  for (const AxisDynamics& a : params.axes) reference.push_back(a.amplitudeScale);
  const MarkerAxes axes = params.markerAxes();
  auto data = prepareMotionData(std::span<const LandmarkTrack>(&track, 1), options, &axes);
  if (!data) return core::fail(track.name + ": " + data.error().message);
  const PersonScales person =
      personAmplitudeScales(data->transitions, reference, options.minScaleTransitions);
  if (person.transitions < options.minScaleTransitions)
    return core::fail(track.name + ": only " + std::to_string(person.transitions) +
                      " transitions found (need at least " +
                      std::to_string(options.minScaleTransitions) +
                      " to measure the person's amplitude scales)");
  DynamicsParams out = rescaledDynamics(params, person);
  out.training["person_adaptation"] = {
      {"recording", track.name},
      {"transitions", person.transitions},
      {"axes_with_own_scale", person.ownAxes},
      {"amplitude_factor", person.factor},
      {"definition",
       "N scales of each axis moved from the reference amplitude scale to the person's: the "
       "median |amplitude| of their transitions on the axis (at least " +
           std::to_string(options.minScaleTransitions) +
           "), else amplitude_factor x the reference"}};
  if (report) *report = out.training["person_adaptation"];
  return out;
}

}  // namespace mimic::avatar
