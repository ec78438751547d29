#include "avatar/model/morph_blend.h"

#include <algorithm>

namespace mimic::avatar {

MorphBlender::MorphBlender(const AvatarModel& model) {
  size_t base = 0;
  for (const Mesh& mesh : model.meshes)
    for (const Primitive& p : mesh.primitives) {
      rest_.insert(rest_.end(), p.positions.begin(), p.positions.end());
      const size_t n = p.vertexCount();
      for (const MorphTarget& t : p.targets) {
        if (t.channel < 0 || t.positionDelta.size() < 3 * n) continue;
        Target out{t.channel, vertex_.size(), 0};
        for (size_t v = 0; v < n; ++v) {
          const float* d = &t.positionDelta[3 * v];
          if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
          vertex_.push_back(static_cast<uint32_t>(base + v));
          offsets_.insert(offsets_.end(), d, d + 3);
        }
        out.end = vertex_.size();
        if (out.end > out.begin) targets_.push_back(out);
      }
      base += n;
    }
}

void MorphBlender::blend(std::span<const float> weights, std::span<float> out) const {
  std::copy(rest_.begin(), rest_.end(), out.begin());
  for (const Target& t : targets_) {
    const float w = static_cast<size_t>(t.channel) < weights.size() ? weights[t.channel] : 0.f;
    if (w == 0) continue;
    for (size_t i = t.begin; i < t.end; ++i) {
      float* o = &out[3 * size_t(vertex_[i])];
      const float* d = &offsets_[3 * i];
      o[0] += w * d[0];
      o[1] += w * d[1];
      o[2] += w * d[2];
    }
  }
}

}  // namespace mimic::avatar
