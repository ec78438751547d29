#include "avatar/retarget/emfacs_labels.h"

#include <algorithm>
#include <array>
#include <initializer_list>

namespace mimic::avatar {
namespace {

struct Prototype {
  const char* emotion;
  std::initializer_list<const char*> shapes;  // ARKit names without the Left/Right suffix
};

const std::array<Prototype, 6> kPrototypes = {{
    {"joy", {"cheekSquint", "mouthSmile"}},
    {"sadness", {"browInnerUp", "browDown", "mouthFrown"}},
    {"surprise", {"browInnerUp", "browOuterUp", "eyeWide", "jawOpen"}},
    {"fear", {"browInnerUp", "browOuterUp", "browDown", "eyeWide", "mouthStretch", "jawOpen"}},
    {"anger", {"browDown", "eyeWide", "eyeSquint", "mouthPress"}},
    {"disgust", {"noseSneer", "mouthFrown", "mouthLowerDown"}},
}};
static_assert(kPrototypes.size() == kEmfacsEmotions.size());

bool inPrototype(const Prototype& p, const std::string& arkit) {
  for (const char* s : p.shapes) {
    const std::string base(s);
    if (arkit == base || arkit == base + "Left" || arkit == base + "Right") return true;
  }
  return false;
}

}  // namespace

std::vector<EmotionScore> scoreEmotions(const AvatarModel& model, std::span<const float> weights) {
  std::vector<EmotionScore> out;
  for (const Prototype& p : kPrototypes) {
    double in = 0, outside = 0;
    int nIn = 0, nOut = 0;
    for (size_t c = 0; c < model.channels.size() && c < weights.size(); ++c) {
      const std::string& arkit = model.channels[c].arkit;
      if (arkit.empty()) continue;
      if (inPrototype(p, arkit)) in += weights[c], ++nIn;
      else outside += weights[c], ++nOut;
    }
    out.push_back({p.emotion, (nIn ? in / nIn : 0.0) - (nOut ? outside / nOut : 0.0)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const EmotionScore& a, const EmotionScore& b) { return a.score > b.score; });
  return out;
}

std::string emotionLabel(const AvatarModel& model, std::span<const float> weights, double minScore) {
  const std::vector<EmotionScore> s = scoreEmotions(model, weights);
  return !s.empty() && s.front().score >= minScore ? s.front().emotion : "";
}

}  // namespace mimic::avatar
