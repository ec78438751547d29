#include "app/outputs/arkit_frame.h"

#include "avatar/model/arkit_names.h"

namespace mimic::app {

ArkitFrame::ArkitFrame(const std::vector<avatar::MorphChannel>& channels) {
  channelOf_.fill(-1);
  for (size_t c = 0; c < channels.size(); ++c) {
    const int k = avatar::arkitIndex(channels[c].arkit);  // -1 for "" (not an ARKit channel)
    if (k >= 0 && channelOf_[k] < 0) channelOf_[k] = static_cast<int>(c);
  }
  for (size_t k = 0; k < avatar::kArkitNames.size(); ++k)
    if (channelOf_[k] < 0) missing_.emplace_back(avatar::kArkitNames[k]);
}

const std::array<float, 52>& ArkitFrame::fill(const avatar::AvatarPose& pose) {
  for (size_t k = 0; k < channelOf_.size(); ++k) {
    const int c = channelOf_[k];
    weights_[k] = c >= 0 && static_cast<size_t>(c) < pose.weights.size() ? pose.weights[c] : 0.f;
  }
  return weights_;
}

}  // namespace mimic::app
