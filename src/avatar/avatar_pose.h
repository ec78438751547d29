// What the avatar shows at one display instant: its morph weights and its head rotation.
//
// AvatarPose is the output of a drive (avatar/drive/avatar_driver.h) and the input of the
// renderer (render/gl/avatar_renderer.h); it is plain data so neither depends on the other.
// Head rotation: radians, in the renderer's convention, which is also FaceFit::headPose's (the
// signs are pinned by rendering the avatar at known rotations: avatar_driver_test).
#pragma once

#include <vector>

namespace mimic::avatar {

struct HeadRotation {
  float yawRad = 0, pitchRad = 0, rollRad = 0;
};

struct AvatarPose {
  std::vector<float> weights;  // one per morph channel (AvatarModel::channels), in [0, 1]
  HeadRotation head;
};

}  // namespace mimic::avatar
