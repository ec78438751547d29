// Morph-target blending on the CPU: every vertex of every primitive at given channel weights,
// positions = rest + sum_k w_k delta_k (glTF morph targets, positions only).
//
// The renderer blends on the GPU; this is the CPU path (thesis 4.2: the avatar was animated on
// the CPU at 20 ms a frame for a 56k-vertex mesh), for users without GL and for code that needs
// the deformed mesh itself (BM_Retarget56k measures it with the map A). Facial morph targets
// move a small part of a mesh each, so the targets are kept sparse: only vertices a target
// moves are stored (vertex index + offset), and a frame costs the moved vertices of the
// channels whose weight is not 0, not vertices x channels.
// Immutable after construction; blend() writes into a caller buffer, re-entrant, no allocation.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "avatar/model/avatar_model.h"

namespace mimic::avatar {

class MorphBlender {
 public:
  explicit MorphBlender(const AvatarModel& model);

  // Vertices of all primitives, in mesh then primitive order (3 floats each in blend()'s out).
  size_t vertexCount() const { return rest_.size() / 3; }
  // Stored (vertex, target) offsets after dropping zero ones.
  size_t storedOffsets() const { return offsets_.size() / 3; }
  // out.size() == 3 * vertexCount(); weights indexed like model.channels.
  void blend(std::span<const float> weights, std::span<float> out) const;

 private:
  struct Target {
    int channel;
    size_t begin, end;  // range in vertex_ / offsets_
  };
  std::vector<float> rest_;
  std::vector<Target> targets_;
  std::vector<uint32_t> vertex_;  // global vertex index of each stored offset
  std::vector<float> offsets_;    // 3 per stored offset
};

}  // namespace mimic::avatar
