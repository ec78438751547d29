// A pose's weights by ARKit name: the view every ARKit-speaking output takes of an AvatarPose.
//
// An avatar's morph channels are its own (AvatarModel::channels); those with an ARKit name
// (MorphChannel::arkit, avatar/model/arkit_names.h) map onto one of the 52 ARKit blendshapes.
// ArkitFrame is built once per run from the channel list and then fills a fixed array per pose
// (no allocation): an ARKit blendshape the avatar lacks stays 0, and missing() lists them once
// so the run can say so. Two channels with the same ARKit name: the first one counts.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avatar/avatar_pose.h"
#include "avatar/model/avatar_model.h"

namespace mimic::app {

class ArkitFrame {
 public:
  explicit ArkitFrame(const std::vector<avatar::MorphChannel>& channels);
  // The pose's 52 weights in avatar::kArkitNames order (valid until the next fill()).
  const std::array<float, 52>& fill(const avatar::AvatarPose& pose);
  const std::array<float, 52>& weights() const { return weights_; }
  // The ARKit names the avatar has no channel for (their weights are always 0).
  const std::vector<std::string>& missing() const { return missing_; }

 private:
  std::array<int, 52> channelOf_;  // channel index per ARKit name, -1 = none
  std::array<float, 52> weights_{};
  std::vector<std::string> missing_;
};

}  // namespace mimic::app
