#include "avatar/drive/emotion_morphs.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace mimic::avatar {
namespace {

constexpr double kTau = 0.12;  // s

struct Synonyms {
  const char* label;
  std::array<const char*, 4> morphs;
};
constexpr std::array<Synonyms, 6> kSynonyms = {{
    {"joy", {"joy", "happy", "fun", "smile"}},
    {"sadness", {"sad", "sorrow", "sadness", nullptr}},
    {"anger", {"angry", "anger", nullptr, nullptr}},
    {"surprise", {"surprised", "surprise", nullptr, nullptr}},
    {"fear", {"fear", "afraid", "scared", nullptr}},
    {"disgust", {"disgust", "disgusted", nullptr, nullptr}},
}};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::optional<EmotionMorphs> EmotionMorphs::create(const AvatarModel& model,
                                                   const std::vector<std::string>& labels) {
  EmotionMorphs e;
  bool any = false;
  for (const std::string& label : labels) {
    int channel = -1;
    for (const Synonyms& s : kSynonyms) {
      if (lower(label) != s.label) continue;
      for (size_t c = 0; c < model.channels.size() && channel < 0; ++c)
        for (const char* m : s.morphs)
          if (m && lower(model.channels[c].name) == m) channel = static_cast<int>(c);
    }
    e.channel_.push_back(channel);
    any = any || channel >= 0;
  }
  if (!any) return std::nullopt;
  e.target_.assign(model.channels.size(), 0.0);
  e.value_ = e.velocity_ = e.target_;
  return e;
}

void EmotionMorphs::setTarget(int direction, float intensity) {
  std::fill(target_.begin(), target_.end(), 0.0);
  if (direction >= 0 && direction < static_cast<int>(channel_.size()) && channel_[direction] >= 0)
    target_[static_cast<size_t>(channel_[direction])] = std::clamp(intensity, 0.f, 1.f);
}

void EmotionMorphs::step(double dt, std::span<float> weights) {
  // Critically damped: x'' = (target - x) / tau^2 - 2 x' / tau, integrated exactly for a
  // constant target over the step (x - target = (a + b t) e^{-t / tau}).
  const double e = std::exp(-dt / kTau);
  for (size_t c = 0; c < value_.size(); ++c) {
    const double a = value_[c] - target_[c];
    const double b = velocity_[c] + a / kTau;
    value_[c] = target_[c] + (a + b * dt) * e;
    velocity_[c] = (b - (a + b * dt) / kTau) * e;
    weights[c] = static_cast<float>(std::clamp(value_[c], 0.0, 1.0));
  }
}

std::string EmotionMorphs::describe(const AvatarModel& model,
                                    const std::vector<std::string>& labels) const {
  std::string s;
  for (size_t d = 0; d < channel_.size(); ++d) {
    if (!s.empty()) s += ", ";
    s += (d < labels.size() && !labels[d].empty() ? labels[d] : "d" + std::to_string(d)) + " -> " +
         (channel_[d] >= 0 ? model.channels[static_cast<size_t>(channel_[d])].name : "(none)");
  }
  return s;
}

}  // namespace mimic::avatar
