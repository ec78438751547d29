// The project's own default avatar: a stylised human head built procedurally.
//
// The skin is a latitude/longitude grid deformed by smooth analytic feature fields (nose, brows,
// cheeks, lips, chin, hair). The eye and mouth openings are seams: grid rows whose vertices are
// duplicated for the upper and lower side, so lids and lips can part. Every ARKit blendshape is
// the rig evaluated with that one control at 1 minus the neutral rig, so all 52 targets are
// smooth, region-weighted displacement fields (with matching normal deltas). Further primitives:
// eyeballs (sclera, iris, pupil as vertex colours on rings around the gaze axis; eyeLook* rotate
// them), teeth (upper fixed, lower on the jaw) and the mouth interior with a tongue.
// Units: metres, +Y up, the face looks along +Z, "Left" = the head's own left = +X.
//
// Deterministic: the same data on every call. Thread safety: pure function.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avatar/model/avatar_model.h"

namespace mimic::avatar {

struct GeneratedPrimitive {
  std::string name;
  float roughness = 0.6f;
  std::vector<float> positions, normals;  // 3 per vertex
  std::vector<float> colors;              // 4 per vertex, linear RGBA
  std::vector<uint32_t> indices;
  // One entry per ARKit name (kArkitNames order): 3 floats per vertex each.
  std::vector<std::vector<float>> targetPositions, targetNormals;
};

struct DefaultHead {
  std::vector<GeneratedPrimitive> primitives;  // skin, eyes, teeth, mouth
  std::array<uint32_t, 68> landmarks{};        // iBUG 68 (0-based) as vertices of primitive 0
};

DefaultHead buildDefaultHead();

// The same head as an AvatarModel (what loading the written .glb gives, minus file details).
AvatarModel toAvatarModel(const DefaultHead& head);

}  // namespace mimic::avatar
