// VMC out (--vmc HOST[:PORT]): the avatar's pose sent over the Virtual Motion Capture protocol
// (OSC over UDP, https://protocol.vmc.info) to a "Marionette" such as VSeeFace, Warudo,
// VMagicMirror or VNyan, which then animates its own avatar with mimic's reading of the face.
//
// What is sent: ONE OSC bundle (time tag "immediately") per displayed frame, in this order:
//   /VMC/Ext/Blend/Val (s)name (f)value   x 52: the ARKit weights under their ARKit names
//                                         (avatar::kArkitNames, camelCase: "perfect sync")
//   /VMC/Ext/Blend/Val (s)name (f)value   x 11: the VRM 0.x presets Joy ... Blink_R
//                                         (vrm_presets.h: derived from those weights and the reading)
//   /VMC/Ext/Blend/Apply
//   /VMC/Ext/Bone/Pos (s)"Head" (f)px py pz qx qy qz qw: the head's local rotation in Unity's
//                                         frame (unityHeadQuaternion below); position 0 (mimic
//                                         tracks no head translation)
//   /VMC/Ext/OK (i)1                      (a model is loaded: the bones and blends are valid)
//   /VMC/Ext/T (f)seconds                 the frame's timestamp relative to the first frame sent
// 67 messages, 3,056 bytes (bundleBytes()): one datagram, well under UDP's 65,507-byte limit
// (on a 1500-byte MTU network it travels as 3 IP fragments).
//
// How: liblo builds and serialises the bundle once, in open(), with placeholder values; the sink
// keeps the bytes and the offset of every float in them, and write() stores the frame's values
// there (big-endian, OSC's byte order) and sends the datagram with one non-blocking send(2) on a
// connected UDP socket. So write() allocates nothing and never blocks: liblo's own lo_send_*
// allocate and serialise on every call, and its sockets are blocking.
// A receiver that is not there costs one failed send(2): the first failure (ECONNREFUSED when
// nothing listens on the port, ENETUNREACH, a full socket buffer, ...) is logged once with
// spdlog::warn, later ones are counted (undelivered()) and otherwise ignored.
// Not thread-safe: the main thread writes it (pose_sink.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "app/outputs/pose_sink.h"
#include "avatar/avatar_pose.h"
#include "core/error.h"

namespace mimic::app {

inline constexpr uint16_t kVmcDefaultPort = 39539;  // the protocol's Marionette port

struct VmcAddress {
  std::string host;
  uint16_t port = kVmcDefaultPort;
};

// "HOST:PORT", "HOST" (port 39539), "[IPv6]:PORT" or a bare IPv6 address. Fails naming --vmc
// and what is wrong: "--vmc ':39539': the host is empty (expected HOST:PORT or HOST)",
// "--vmc 'h:x': the port 'x' is not a number from 1 to 65535".
core::Result<VmcAddress> parseVmcAddress(std::string_view text);

// The head rotation as the VMC protocol carries a bone: Unity's quaternion (x, y, z, w) of the
// Head bone's local rotation, in Unity's left-handed frame (x right, y up, z forward) where a
// VRM avatar faces +z. mimic's angles (avatar_pose.h, analysis/fitting/head_pose.h) are in the
// renderer's right-handed frame where the avatar faces +z too but its own left is +x:
// R_mimic = Ry(yaw) Rx(pitch) Rz(roll). The same motion in Unity's frame is S R_mimic S with
// S = diag(-1, 1, 1) (the avatar's left is -x there); conjugating by the reflection S keeps the
// quaternion's x and negates y and z. So yaw > 0 (mimic: towards the avatar's own left) is a
// negative rotation about Unity's y, pitch > 0 (head down) a positive one about x (Unity's
// Euler(+x) pitches down), roll > 0 (counter-clockwise as the viewer sees it: the head tilts to
// the avatar's right shoulder) a negative one about z.
std::array<float, 4> unityHeadQuaternion(const avatar::HeadRotation& head);

class VmcSink final : public PoseSink {
 public:
  // Parses and resolves the address (getaddrinfo, once), opens the socket and builds the
  // bundle. Fails naming --vmc: a malformed address, a host that does not resolve, no socket.
  static core::Result<std::unique_ptr<VmcSink>> open(std::string_view address);
  ~VmcSink() override;
  VmcSink(const VmcSink&) = delete;
  VmcSink& operator=(const VmcSink&) = delete;

  const char* name() const override { return name_.c_str(); }
  // Sends the frame's bundle. Never fails: a receiver that is not there is not an error.
  core::Result<void> write(const SinkFrame& frame) override;

  size_t bundleBytes() const { return bundle_.size(); }
  int64_t sent() const { return sent_; }                // bundles handed to the kernel
  int64_t undelivered() const { return undelivered_; }  // bundles whose send failed

 private:
  VmcSink() = default;
  core::Result<void> build();
  void putFloat(size_t offset, float value);

  std::string name_;  // "VMC host:port"
  int fd_ = -1;
  std::vector<uint8_t> bundle_;          // the serialised bundle, rewritten in place per frame
  std::array<size_t, 63> blendOffset_{};  // 52 ARKit weights, then the 11 presets
  size_t boneOffset_ = 0;                 // px: 7 floats from there
  size_t timeOffset_ = 0;
  bool haveFirst_ = false;
  int64_t firstUs_ = 0;
  int64_t sent_ = 0, undelivered_ = 0;
  bool warned_ = false;
};

}  // namespace mimic::app
