#include "avatar/drive/avatar_rig.h"

#include <cstdio>

#include "avatar/drive/dynamics_choice.h"
#include "avatar/drive/react_rules.h"
#include "avatar/model/default_head.h"
#include "avatar/model/gltf_loader.h"

namespace mimic::avatar {

std::optional<DriveMode> parseDriveMode(const std::string& name) {
  for (DriveMode m : {DriveMode::kMimic, DriveMode::kRetarget, DriveMode::kLandmarks})
    if (name == toString(m)) return m;
  return std::nullopt;
}

namespace {

void info(std::vector<RigNote>& notes, std::string text) {
  notes.push_back({RigNote::Level::kInfo, std::move(text)});
}
void warn(std::vector<RigNote>& notes, std::string text) {
  notes.push_back({RigNote::Level::kWarning, std::move(text)});
}

// The model to draw and whether its landmarks were found automatically (ARKit avatars then
// still go by name: expression_solver.h).
core::Result<bool> loadModel(const AvatarSpec& spec, const RigServices& services,
                             std::optional<AvatarModel>& model, std::vector<RigNote>& notes) {
  if (spec.path.empty()) {
    model.emplace(toAvatarModel(buildDefaultHead()));
    return false;
  }
  auto loaded = loadGltf(spec.path);
  if (!loaded) return std::unexpected(loaded.error());
  for (const std::string& w : loaded->warnings) warn(notes, spec.path + ": " + w);
  model.emplace(std::move(*loaded));
  // Its landmark vertices: from the file, a sidecar, the cache, or found on a render.
  CorrespondenceOptions correspondence;
  correspondence.sidecarPath = spec.landmarksPath;
  correspondence.cacheDir = services.cacheDir;
  auto landmarks = resolveLandmarks(*model, correspondence, services.finder);
  if (!landmarks) return std::unexpected(landmarks.error());
  for (const std::string& w : landmarks->warnings) warn(notes, w);
  info(notes, "avatar landmarks: " + landmarks->message);
  return landmarks->source == LandmarkSource::kDetected ||
         landmarks->source == LandmarkSource::kCache;
}

std::string describeMap(const RetargetMap& map) {
  char line[256];
  std::snprintf(line, sizeof line,
                "avatar expression space: %d poses of the reduced database, %d modes; map A on "
                "%d human components (ACD), held-out weight error %.3f (neutral: %.3f)",
                map.databaseSize(), map.avatarModes(), map.regressors(), map.heldOutRmse(),
                map.heldOutNeutralRmse());
  return line;
}

// --react: the rules, checked against the person model's labels, given to the driver.
core::Result<void> loadReactor(const AvatarSpec& spec, const analysis::ExpressionReader* reader,
                               AvatarDriver& driver, std::vector<RigNote>& notes) {
  const std::string why = "--react " + spec.reactPath + " needs ";
  if (!reader)
    return core::fail(why + "a person model (--person): the rules read the face's expression "
                      "on its manifold");
  if (!driver.supports(DriveMode::kMimic))
    return core::fail(why + "the mimic drive, which this avatar cannot have: " +
                      (driver.expressionNote().empty() ? std::string("no expression solver")
                                                       : driver.expressionNote()));
  if (driver.mode() != DriveMode::kMimic)
    return core::fail(why + "the mimic drive (the motion models make the reaction), not --drive " +
                      toString(driver.mode()));
  auto rules = loadReactRules(spec.reactPath);
  if (!rules) return std::unexpected(rules.error());
  std::vector<std::string> said;
  auto reactor = Reactor::create(*rules, *reader, &said);
  if (!reactor) return std::unexpected(reactor.error());
  for (std::string& s : said) warn(notes, std::move(s));
  std::string names;
  for (size_t i = 0; i < reactor->ruleCount(); ++i)
    names += (i ? ", " : "") + reactor->ruleName(i);
  info(notes, "react: " + spec.reactPath + ": " + std::to_string(reactor->ruleCount()) +
                  " rule(s)" + (names.empty() ? "" : " (" + names + ")") + ", otherwise " +
                  (rules->otherwise == ReactOtherwise::kMirror ? "mirror" : "neutral"));
  driver.setReactor(std::move(*reactor));
  return {};
}

}  // namespace

core::Result<AvatarRig> buildAvatarRig(const AvatarSpec& spec,
                                       const analysis::ExpressionReader* reader,
                                       const RigServices& services) {
  std::vector<RigNote> notes;
  std::optional<AvatarModel> model;
  auto arkitByName = loadModel(spec, services, model, notes);
  if (!arkitByName) return std::unexpected(arkitByName.error());

  auto dynamics = chooseDynamics(spec.dynamicsPath, reader ? &reader->model() : nullptr,
                                 services.shippedDynamicsPath);
  if (!dynamics) return std::unexpected(dynamics.error());
  info(notes, "motion dynamics: " + dynamics->source);

  std::vector<std::string> said;
  auto driver = AvatarDriver::create(*model, dynamics->params, spec.seed, reader, *arkitByName,
                                     &said);
  if (!driver) return std::unexpected(driver.error());
  for (std::string& s : said) info(notes, std::move(s));
  if (!driver->expressionNote().empty()) warn(notes, driver->expressionNote());
  if (spec.drive) {
    if (!driver->supports(*spec.drive))
      return core::fail(std::string("--drive ") + toString(*spec.drive) +
                        " needs a person model (--person) and an avatar whose expressions can be "
                        "solved: " +
                        (driver->expressionNote().empty() ? std::string("no person model")
                                                          : driver->expressionNote()));
    driver->setMode(*spec.drive);
  }
  if (!spec.reactPath.empty()) {
    if (auto reacting = loadReactor(spec, reader, *driver, notes); !reacting)
      return std::unexpected(reacting.error());
  }
  if (const RetargetMap* map = driver->retargetMap()) info(notes, describeMap(*map));
  info(notes, std::string("avatar drive: ") + toString(driver->mode()) + " (expressions through: " +
                  (driver->route().empty() ? std::string("nothing, head pose only")
                                           : driver->route()) +
                  ")");
  std::vector<std::string> names;
  for (const MorphChannel& c : model->channels) names.push_back(c.name);
  return AvatarRig{std::move(*model), std::move(*driver), std::move(names), std::move(notes)};
}

}  // namespace mimic::avatar
