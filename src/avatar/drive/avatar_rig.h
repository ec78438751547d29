// The avatar rig: an AvatarSpec turned into the model to draw and the driver that poses it, by
// one function. It says what it found (where the landmarks came from, which dynamics, which route
// expressions take, the map A's figures) as notes, in order, for the caller to log; it prints
// nothing.
//
// The steps: load the glTF (or build the default head); resolve its landmark vertices (the
// correspondence policy, avatar/retarget/correspondence.h, with a finder the caller provides:
// the GL one renders the avatar, render/gl/landmark_finder.h); choose the dynamics (dynamics_choice.h); create the AvatarDriver
// (its drives, solver, person map); apply the drive asked for.
// Thread safety: re-entrant; the landmark finder may make a GL context current on this thread.
#pragma once

#include <string>
#include <vector>

#include "analysis/person_model/expression_reader.h"
#include "avatar/drive/avatar_driver.h"
#include "avatar/drive/avatar_spec.h"
#include "avatar/model/avatar_model.h"
#include "avatar/retarget/correspondence.h"
#include "core/error.h"

namespace mimic::avatar {

struct RigNote {
  enum class Level { kInfo, kWarning } level = Level::kInfo;
  std::string text;
};

struct RigServices {
  // Finds an avatar's landmark vertices on a render, for the correspondence policy
  // (avatar/retarget/correspondence.h); empty: the file's own landmarks and sidecars only.
  LandmarkFinder finder;
  std::string shippedDynamicsPath;  // config/dynamics_default.json of this build
  std::string cacheDir;             // of found landmarks; empty: the user's (defaultCacheDir)
};

struct AvatarRig {
  AvatarModel model;
  AvatarDriver driver;
  std::vector<std::string> channelNames;  // one per weight of the driver's poses
  std::vector<RigNote> notes;
};

// Fails on an avatar or dynamics file that cannot be used, a bad landmark sidecar, or a drive
// asked for that this avatar and person model cannot give (the message says what is missing).
core::Result<AvatarRig> buildAvatarRig(const AvatarSpec& spec,
                                       const analysis::ExpressionReader* reader,
                                       const RigServices& services);

}  // namespace mimic::avatar
