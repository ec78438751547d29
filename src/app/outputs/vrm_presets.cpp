#include "app/outputs/vrm_presets.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>

#include "avatar/model/arkit_names.h"

namespace mimic::app {
namespace {

// kArkitNames index of an ARKit name, at compile time (a misspelt name does not compile).
consteval size_t at(std::string_view name) {
  const int k = avatar::arkitIndex(name);
  if (k < 0) throw "not an ARKit name";
  return static_cast<size_t>(k);
}

float unit(float v) { return std::isfinite(v) ? std::clamp(v, 0.f, 1.f) : 0.f; }

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

enum Preset { kJoy, kAngry, kSorrow, kFun, kA, kI, kU, kE, kO, kBlinkL, kBlinkR };

// The emotion preset a label names, or -1.
int presetOfLabel(std::string_view label) {
  struct Synonym {
    std::string_view word;
    Preset preset;
  };
  static constexpr Synonym kSynonyms[] = {
      {"joy", kJoy},       {"happiness", kJoy}, {"happy", kJoy},    {"anger", kAngry},
      {"angry", kAngry},   {"sadness", kSorrow}, {"sad", kSorrow},  {"sorrow", kSorrow},
      {"fun", kFun},       {"amusement", kFun}, {"amused", kFun},
  };
  while (!label.empty() && std::isspace(static_cast<unsigned char>(label.front()))) label.remove_prefix(1);
  while (!label.empty() && std::isspace(static_cast<unsigned char>(label.back()))) label.remove_suffix(1);
  for (const Synonym& s : kSynonyms)
    if (equalsIgnoringCase(label, s.word)) return s.preset;
  return -1;
}

}  // namespace

std::array<float, 11> vrmPresets(std::span<const float> arkit, std::string_view label,
                                 float intensity) {
  assert(arkit.size() == avatar::kArkitNames.size());
  // at() is consteval: a misspelt name fails the build; here it is an index.
  const auto one = [&](size_t k) { return unit(arkit[k]); };
  const auto both = [&](size_t left, size_t right) { return 0.5f * (one(left) + one(right)); };
  const float smile = both(at("mouthSmileLeft"), at("mouthSmileRight"));
  const float browDown = both(at("browDownLeft"), at("browDownRight"));
  const float frown = both(at("mouthFrownLeft"), at("mouthFrownRight"));
  const float eyeWide = both(at("eyeWideLeft"), at("eyeWideRight"));
  const float eyeSquint = both(at("eyeSquintLeft"), at("eyeSquintRight"));
  const float press = both(at("mouthPressLeft"), at("mouthPressRight"));
  const float spread = both(at("mouthStretchLeft"), at("mouthStretchRight"));
  const float browInnerUp = one(at("browInnerUp"));
  const float open = one(at("jawOpen"));
  const float round = std::max(one(at("mouthFunnel")), one(at("mouthPucker")));

  std::array<float, 11> p{};
  p[kJoy] = smile;
  p[kSorrow] = (browInnerUp + browDown + frown) / 3.f;
  p[kAngry] = (browDown + eyeWide + eyeSquint + press) / 4.f;
  if (const int read = presetOfLabel(label); read >= 0)
    p[read] = std::max(p[read], unit(intensity));

  p[kA] = open * (1 - round) * (1 - spread);
  p[kE] = open * (1 - round) * spread;
  p[kI] = (1 - open) * (1 - round) * spread;
  p[kO] = open * round;
  p[kU] = (1 - open) * round;
  p[kBlinkL] = one(at("eyeBlinkLeft"));
  p[kBlinkR] = one(at("eyeBlinkRight"));
  for (float& v : p) v = std::clamp(v, 0.f, 1.f);  // rounding only: every term is in [0, 1]
  return p;
}

}  // namespace mimic::app
