// What the avatar shows at one display instant: the avatar stage's output, passed as a value.
//
// AvatarPose is what AvatarDriver::step returns (avatar/drive/avatar_driver.h) and what every
// consumer of the avatar stage receives: the renderer (render/gl/avatar_renderer.h) draws it, the
// trace writer records it, output sinks send it on. It is plain data, so none of them depends on
// the driver and none reaches into another stage for its state.
// Head rotation: degrees, in the renderer's convention, which is also FaceFit::headPose's (the
// signs are pinned by rendering the avatar at known rotations: avatar/head_follower_test); the
// renderer converts to radians where it builds its matrices.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace mimic::avatar {

// How the avatar imitates (DESIGN.md "two animation paths, both kept"; drive/*.h).
enum class DriveMode { kMimic, kRetarget, kLandmarks };
const char* toString(DriveMode mode);  // "mimic", "retarget", "landmarks"

struct HeadRotation {
  float yawDeg = 0, pitchDeg = 0, rollDeg = 0;
};

// The rotation as a quaternion (x, y, z, w) in the renderer's frame: Ry(yaw) Rx(pitch) Rz(roll)
// (avatar_pose.cpp). glTF's frame is the same (+Y up, the face along +Z): the exported head
// animation (model/gltf_animation.h) keys it; the VMC output (app/outputs/vmc_sink.h) reflects it
// into Unity's left-handed frame.
std::array<double, 4> headQuaternion(const HeadRotation& head);

struct AvatarPose {
  int64_t timestampUs = 0;     // the display instant the pose was stepped to (driver's clock)
  DriveMode drive = DriveMode::kLandmarks;  // the drive that produced it
  std::vector<float> weights;  // one per morph channel (AvatarModel::channels), in [0, 1]
  HeadRotation head;
  // --react (drive/reactor.h): `react` is on when the driver has a reactor; `reaction` is the
  // name of the rule the avatar is reacting by, empty when none (mirroring or neutral). It points
  // at the reactor's storage, valid while the driver lives (a copy stays cheap).
  bool react = false;
  std::string_view reaction;
};

}  // namespace mimic::avatar
