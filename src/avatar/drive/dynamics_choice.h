// Which motion dynamics drive the avatar. First that applies: an explicit --dynamics file; the
// person model's own dynamics (written by `mimic calibrate`, adapted to the person); the shipped
// config/dynamics_default.json; the generic hand-set dynamics (with a warning) when that file is
// missing.
#pragma once

#include <string>

#include "analysis/person_model/person_model.h"
#include "avatar/motion/dynamics_params.h"
#include "core/error.h"

namespace mimic::avatar {

struct ChosenDynamics {
  DynamicsParams params;
  std::string source;  // for the log: the file, "person model (<video>)", or "generic"
};

// Errors name the file (or the person model) and what is wrong.
core::Result<ChosenDynamics> chooseDynamics(const std::string& explicitPath,
                                            const analysis::PersonModel* person,
                                            const std::string& shippedPath);

}  // namespace mimic::avatar
