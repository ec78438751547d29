// The default avatar (default_head.h) as a glTF 2.0 document, ready to write as a .glb.
//
// One mesh "DefaultHead" with four primitives (skin, eyes, teeth, mouth), each with the 52
// ARKit morph targets (POSITION and NORMAL deltas) in kArkitNames order, on one root node
// "Head". Mesh extras: "targetNames" (the three.js convention the loader reads), "mimic_ibug68"
// (68 vertex indices of primitive 0, iBUG order, 0-based) and "mimic_ibug68_primitive" = 0.
// Colours are COLOR_0. One buffer (the GLB's binary chunk).
//
// Used by tools/make_default_avatar (writes build/assets/default_head.glb) and by
// `mimic export-gltf` when no avatar file is given (gltf_animation.h). Deterministic: the same
// document for the same head. Thread safety: pure function.
#pragma once

#include <tiny_gltf.h>

#include "avatar/model/default_head.h"

namespace mimic::avatar {

// `generator` goes to asset.generator.
tinygltf::Model defaultHeadGltf(const DefaultHead& head,
                                const std::string& generator = "mimic make_default_avatar");

}  // namespace mimic::avatar
