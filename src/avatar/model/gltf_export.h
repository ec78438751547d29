// `mimic export-gltf`'s whole job, without tinygltf in the interface (the app does not build
// against it): the avatar (a .glb/.gltf file, or the generated head when `avatarPath` is empty)
// with the track added as one animation (gltf_animation.h, which documents the mapping),
// written atomically as a .glb at `outPath`.
// Errors name the thing: the avatar file ("<path>: not a loadable glTF file: ..."), the track
// ("<avatar>: the animation's times are not strictly increasing ..."), the output ("<out>:
// cannot write (...)"). Thread safety: no shared state.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avatar/avatar_pose.h"
#include "core/error.h"

namespace mimic::avatar {

struct AnimationTrack {
  std::vector<int64_t> timesUs;       // strictly increasing; key i at (timesUs[i] - timesUs[0]) s
  std::vector<std::string> channels;  // the weights' names (the trace's avatar channel names)
  std::vector<float> weights;         // timesUs.size() x channels.size(), row-major
  std::vector<HeadRotation> head;     // one per time
};

struct AnimationSummary {
  int weightNodes = 0;     // nodes given a weights channel
  int targets = 0;         // morph targets of the animated meshes (each mesh once)
  int targetsByName = 0;   // matched a channel by its name
  int targetsByArkit = 0;  // matched by canonical ARKit name
  int targetsDefault = 0;  // no channel: kept at the mesh's default weight
  std::string headNode;    // the node whose rotation is animated
  bool headAdded = false;  // it is the new root "mimic_head"
  double durationS = 0;    // last key time
};

core::Result<AnimationSummary> exportGltfAnimation(const AnimationTrack& track,
                                                   const std::string& avatarPath,
                                                   const std::string& outPath);

}  // namespace mimic::avatar
