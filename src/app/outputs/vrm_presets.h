// The VRM 0.x expression presets a VMC receiver knows without perfect sync (Joy, Angry, Sorrow,
// Fun, the visemes A I U E O, Blink_L, Blink_R), derived from a pose's 52 ARKit weights and the
// reading of the person's expression. The VMC sink (vmc_sink.h) sends them after the 52 ARKit
// weights, so an avatar without perfect-sync clips still shows the expression and the mouth.
//
// The formula (all inputs clamped to [0, 1] first; a non-finite weight counts as 0; X_LR is the
// mean of X's Left and Right weights):
//   Emotions: each preset is the larger of what the reading says and what the face shows,
//     preset = max(label term, face term).
//     Label term: the reading's intensity (its disk radius) when the label of its nearest
//     direction names the preset (case-insensitive, after mimic's labels: calibration's and
//     EMFACS's "joy", "anger", "sadness", and `mimic label` renames):
//       Joy     "joy", "happiness", "happy"      Angry  "anger", "angry"
//       Sorrow  "sadness", "sad", "sorrow"       Fun    "fun", "amusement", "amused"
//     else 0 (surprise, fear and disgust have no VRM 0.x preset; no person model: no label).
//     Face term, after the EMFACS prototypes mimic labels with (avatar/retarget/emfacs_labels.h):
//       Joy    = mouthSmile_LR (AU12; the cheeks, AU6, are not required: many ARKit sources,
//                mimic's default head among them, leave cheekSquint at 0 while laughing)
//       Sorrow = mean(browInnerUp, browDown_LR, mouthFrown_LR)              (AU1 + AU4 + AU15)
//       Angry  = mean(browDown_LR, eyeWide_LR, eyeSquint_LR, mouthPress_LR) (AU4 + AU5 + AU7 + AU23)
//       Fun    = 0 (no FACS signature apart from joy's: it comes from the label only)
//   Visemes, from how open (jawOpen), how round (max(mouthFunnel, mouthPucker)) and how spread
//   (mouthStretch_LR, AU20) the mouth is; open + closed and round + not round split the mouth,
//   so the five sum to at most 1 and a closed, relaxed mouth gives 0:
//       A = open (1 - round)(1 - spread)     E = open (1 - round) spread
//       I = (1 - open)(1 - round) spread     O = open round     U = (1 - open) round
//     (the smile is left out of the spread: a closed smile is Joy or Fun, not the vowel I).
//   Blinks: Blink_L = eyeBlinkLeft, Blink_R = eyeBlinkRight (the face's own sides, as mimic's
//     avatar takes them).
// Pure function; no allocation.
#pragma once

#include <array>
#include <span>
#include <string_view>

namespace mimic::app {

inline constexpr std::array<std::string_view, 11> kVrmPresetNames = {
    "Joy", "Angry", "Sorrow", "Fun", "A", "I", "U", "E", "O", "Blink_L", "Blink_R"};

// `arkit`: the 52 weights in avatar::kArkitNames order (must hold 52). `label`: the reading's
// nearest-direction label ("" without one); `intensity`: the reading's radius (0 when the face
// was not read). Returns the presets in kVrmPresetNames order, each in [0, 1].
std::array<float, 11> vrmPresets(std::span<const float> arkit, std::string_view label,
                                 float intensity);

}  // namespace mimic::app
