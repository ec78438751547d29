#include "render/gl/cpu_morph.h"

#include <algorithm>

namespace mimic::render {

PrimitiveMorpher::PrimitiveMorpher(const avatar::Primitive& p) {
  const size_t n = p.vertexCount();
  rest_.resize(6 * n);
  const bool hasNormals = p.normals.size() >= 3 * n;
  for (size_t v = 0; v < n; ++v) {
    std::copy_n(&p.positions[3 * v], 3, &rest_[6 * v]);
    if (hasNormals) std::copy_n(&p.normals[3 * v], 3, &rest_[6 * v + 3]);
    else rest_[6 * v + 5] = 1;  // the GPU path's fallback normal (0, 0, 1)
  }
  for (const avatar::MorphTarget& t : p.targets) {
    if (t.channel < 0 || t.positionDelta.size() < 3 * n) continue;
    const bool normals = t.normalDelta.size() >= 3 * n;
    Target out{t.channel, static_cast<uint32_t>(vertex_.size()), 0};
    for (size_t v = 0; v < n; ++v) {
      float d[6] = {t.positionDelta[3 * v], t.positionDelta[3 * v + 1], t.positionDelta[3 * v + 2],
                    0, 0, 0};
      if (normals) std::copy_n(&t.normalDelta[3 * v], 3, d + 3);
      if (std::all_of(d, d + 6, [](float x) { return x == 0; })) continue;
      vertex_.push_back(static_cast<uint32_t>(v));
      deltas_.insert(deltas_.end(), d, d + 6);
    }
    out.end = static_cast<uint32_t>(vertex_.size());
    targets_.push_back(out);  // kept even when empty so lastWeights_ lines up with targets_
  }
}

bool PrimitiveMorpher::blend(std::span<const float> weights, std::vector<float>& out) {
  auto weightOf = [&](const Target& t) {
    return static_cast<size_t>(t.channel) < weights.size() ? weights[t.channel] : 0.0f;
  };
  // `out` may be a scratch buffer shared by several primitives: only the weights decide.
  bool changed = lastWeights_.size() != targets_.size() || firstBlend_;
  for (size_t i = 0; i < targets_.size() && !changed; ++i)
    changed = weightOf(targets_[i]) != lastWeights_[i];
  if (!changed) return false;
  firstBlend_ = false;
  lastWeights_.resize(targets_.size());
  for (size_t i = 0; i < targets_.size(); ++i) lastWeights_[i] = weightOf(targets_[i]);

  out.resize(rest_.size());
  std::copy(rest_.begin(), rest_.end(), out.begin());
  for (size_t k = 0; k < targets_.size(); ++k) {
    const float w = lastWeights_[k];
    if (w == 0) continue;
    for (uint32_t i = targets_[k].begin; i < targets_[k].end; ++i) {
      float* o = &out[6 * size_t(vertex_[i])];
      const float* d = &deltas_[6 * size_t(i)];
      for (int c = 0; c < 6; ++c) o[c] += w * d[c];
    }
  }
  return true;
}

}  // namespace mimic::render
