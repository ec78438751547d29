#include "avatar/drive/dynamics_choice.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

namespace mimic::avatar {
namespace {

core::Result<ChosenDynamics> loadFile(const std::string& path) {
  auto p = loadDynamics(path);
  if (!p) return std::unexpected(p.error());
  return ChosenDynamics{std::move(*p), path};
}

}  // namespace

core::Result<ChosenDynamics> chooseDynamics(const std::string& explicitPath,
                                            const analysis::PersonModel* person,
                                            const std::string& shippedPath) {
  if (!explicitPath.empty()) return loadFile(explicitPath);
  if (person && !person->motionDynamics.empty()) {
    const std::string name = "person model (" + person->sourceVideo + ")";
    const nlohmann::json j =
        nlohmann::json::parse(person->motionDynamics, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return core::fail(name + ": motion dynamics are not valid JSON");
    auto p = dynamicsFromJson(j, name + " motion dynamics");
    if (!p) return std::unexpected(p.error());
    return ChosenDynamics{std::move(*p), name};
  }
  if (std::filesystem::exists(shippedPath)) return loadFile(shippedPath);
  spdlog::warn("{}: not found; the avatar moves with generic (not learned) dynamics", shippedPath);
  return ChosenDynamics{makeGenericDynamics(), "generic"};
}

}  // namespace mimic::avatar
