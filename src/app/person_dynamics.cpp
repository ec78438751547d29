#include "app/person_dynamics.h"

#include <filesystem>
#include <spdlog/spdlog.h>

#include "avatar/learning/person_adaptation.h"

namespace mimic::app {

std::string shippedDynamicsPath() {
  return std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";
}

namespace {

core::Result<ChosenDynamics> loadFile(const std::string& path) {
  auto p = avatar::loadDynamics(path);
  if (!p) return std::unexpected(p.error());
  return ChosenDynamics{std::move(*p), path};
}

}  // namespace

core::Result<ChosenDynamics> chooseDynamics(const std::string& explicitPath,
                                            const analysis::PersonModel* person) {
  return avatar::chooseDynamics(explicitPath, person, shippedDynamicsPath());
}

void appendObservation(avatar::LandmarkTrack& track, const analysis::FaceObservation& obs) {
  if (!track.timestampsUs.empty() && obs.timestampUs <= track.timestampsUs.back()) return;
  const bool ok = obs.status == analysis::TrackStatus::kOk;
  avatar::Shape68 shape;
  for (int i = 0; i < avatar::kMarkers; ++i)
    shape[i] = ok ? obs.landmarksPx[i] : Eigen::Vector2d::Zero();
  track.timestampsUs.push_back(obs.timestampUs);
  track.ok.push_back(ok ? 1 : 0);
  track.landmarksPx.push_back(shape);
}

core::Result<ChosenDynamics> loadAdaptableDynamics(const std::string& path) {
  auto base = loadFile(path.empty() ? shippedDynamicsPath() : path);
  if (!base) return std::unexpected(base.error());
  if (auto ok = avatar::checkAmplitudeScales(base->params); !ok)
    return core::fail(base->source + ": " + ok.error().message);
  return base;
}

core::Result<PersonDynamics> adaptDynamicsForPerson(const avatar::LandmarkTrack& track,
                                                    const ChosenDynamics& base) {
  nlohmann::json report;
  auto adapted =
      avatar::adaptDynamicsToPerson(base.params, track, avatar::TrainOptions{}, &report);
  if (!adapted)
    return core::fail("cannot adapt " + base.source + " to " + track.name + ": " +
                      adapted.error().message);
  report["base"] = std::filesystem::path(base.source).filename().string();
  adapted->training["person_adaptation"]["base"] = report["base"];
  return PersonDynamics{avatar::toJson(*adapted).dump(), report};
}

}  // namespace mimic::app
