// The 52 ARKit blendshape names (Apple ARFaceAnchor.BlendShapeLocation) and the mapping of the
// spellings found in the wild onto them.
//
// Accepted spellings of e.g. eyeBlinkLeft: "eyeBlinkLeft", "EyeBlinkLeft", "eyeBlink_L",
// "eyeBlink_l", "eye_blink_left", "blendShape1.eyeBlink_L" (a "prefix." is dropped). Matching is
// case-insensitive and ignores '_' , '-' and ' '. Thread safety: pure functions.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace mimic::avatar {

inline constexpr std::array<std::string_view, 52> kArkitNames = {
    "browDownLeft",        "browDownRight",       "browInnerUp",         "browOuterUpLeft",
    "browOuterUpRight",    "cheekPuff",           "cheekSquintLeft",     "cheekSquintRight",
    "eyeBlinkLeft",        "eyeBlinkRight",       "eyeLookDownLeft",     "eyeLookDownRight",
    "eyeLookInLeft",       "eyeLookInRight",      "eyeLookOutLeft",      "eyeLookOutRight",
    "eyeLookUpLeft",       "eyeLookUpRight",      "eyeSquintLeft",       "eyeSquintRight",
    "eyeWideLeft",         "eyeWideRight",        "jawForward",          "jawLeft",
    "jawOpen",             "jawRight",            "mouthClose",          "mouthDimpleLeft",
    "mouthDimpleRight",    "mouthFrownLeft",      "mouthFrownRight",     "mouthFunnel",
    "mouthLeft",           "mouthLowerDownLeft",  "mouthLowerDownRight", "mouthPressLeft",
    "mouthPressRight",     "mouthPucker",         "mouthRight",          "mouthRollLower",
    "mouthRollUpper",      "mouthShrugLower",     "mouthShrugUpper",     "mouthSmileLeft",
    "mouthSmileRight",     "mouthStretchLeft",    "mouthStretchRight",   "mouthUpperUpLeft",
    "mouthUpperUpRight",   "noseSneerLeft",       "noseSneerRight",      "tongueOut",
};

// The index of a canonical ARKit name ("eyeBlinkLeft", as canonicalArkitName returns it) in
// kArkitNames, or -1. constexpr: a constant name is checked at compile time where it is used so.
constexpr int arkitIndex(std::string_view canonical) {
  for (size_t k = 0; k < kArkitNames.size(); ++k)
    if (kArkitNames[k] == canonical) return static_cast<int>(k);
  return -1;
}

// The canonical ARKit name for `name`, or nullopt when it is not an ARKit blendshape.
std::optional<std::string> canonicalArkitName(std::string_view name);

}  // namespace mimic::avatar
