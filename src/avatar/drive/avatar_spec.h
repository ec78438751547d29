// What the user asked of the avatar, parsed once by the CLI (app/run_modes.h) and turned into
// the avatar rig by buildAvatarRig (avatar_rig.h); nothing downstream parses avatar options again.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "avatar/avatar_pose.h"

namespace mimic::avatar {

struct AvatarSpec {
  std::string path;           // glTF/GLB; empty: the generated default head
  std::string landmarksPath;  // sidecar landmark file; empty: "<avatar>.landmarks.json" beside
                              // the avatar when it exists; "none": no landmarks at all
  std::string dynamicsPath;   // motion-model parameters; empty: the person model's, else the
                              // shipped config/dynamics_default.json
  uint64_t seed = 1;          // motion noise (the same seed replays the same motion)
  std::optional<DriveMode> drive;  // asked for (mimic or retarget); none: mimic with a person
                                   // model, else landmarks
  std::string reactPath;      // --react rules (react_rules.h); empty: the avatar copies the face
};

// "mimic" / "retarget" / "landmarks" -> the mode; nullopt for anything else.
std::optional<DriveMode> parseDriveMode(const std::string& name);

}  // namespace mimic::avatar
